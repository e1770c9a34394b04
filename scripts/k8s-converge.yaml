# The parts of `ir converge` as a Kubernetes Indexed Job: pod i runs part i+1 of PARTS
# (JOB_COMPLETION_INDEX counts from 0, --shard from 1). The pods share the volume `data`:
# compute the references there once before (`ir converge --reference-only --study cornell
# --reference-cache /data/refs`), and merge after the Job completes
# (`ir converge merge /data/part-* -o /data/merged`).
# Keep `completions` and PARTS equal.
apiVersion: batch/v1
kind: Job
metadata:
  name: ir-converge
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  backoffLimit: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: ir
          image: ir:latest
          env:
            - name: PARTS
              value: "4"
            - name: OUT
              value: /data
            - name: IR_CONVERGE_ARGS
              value: --study cornell
          command: ["/bin/sh", "-c"]
          args:
            - ir converge $IR_CONVERGE_ARGS --reference-cache "$OUT/refs" --shard "$((JOB_COMPLETION_INDEX + 1))/$PARTS" -o "$OUT/part-$((JOB_COMPLETION_INDEX + 1))"
          resources:
            requests:
              cpu: "8"
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: ir-converge-data
