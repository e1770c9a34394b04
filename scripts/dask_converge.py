#!/usr/bin/env python3
"""`ir converge` as a Dask task graph: the cached references once, then the N parts, then
the merge, each a task that runs `ir`.

    python3 scripts/dask_converge.py --parts 4 --out out/converge -- --study cornell

runs on a `dask.distributed.LocalCluster` (one worker process per part up to --workers);
`--scheduler tcp://HOST:8786` uses an existing cluster instead, whose workers must see `ir`
and the output directory.
"""

import argparse
import subprocess
import sys
from pathlib import Path

from dask.distributed import Client, LocalCluster


def run_ir(ir, args, *_after):
    """Runs `ir ARGS`; `_after` are the results of the tasks this one waits for."""
    done = subprocess.run([ir, *args], capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"ir {' '.join(args)}: {done.stderr.strip()}")
    return done.stdout


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--parts", type=int, required=True, help="N, the number of parts")
    p.add_argument("--out", type=Path, required=True, help="output root")
    p.add_argument("--ir", default="ir", help="the ir binary")
    p.add_argument("--workers", type=int, default=2, help="LocalCluster workers")
    p.add_argument("--scheduler", help="address of an existing Dask scheduler")
    p.add_argument("study", nargs=argparse.REMAINDER, help="-- then ir converge's options")
    a = p.parse_args()
    study = [s for s in a.study if s != "--"]
    if a.parts < 1:
        sys.exit("dask_converge: --parts must be at least 1")
    refs = str(a.out / "refs")
    if a.scheduler:
        client = Client(a.scheduler)
    else:
        client = Client(LocalCluster(n_workers=a.workers, threads_per_worker=1))
    with client:
        ref = client.submit(
            run_ir, a.ir, ["converge", *study, "--reference-only", "--reference-cache", refs],
            pure=False,
        )
        parts = [
            client.submit(
                run_ir, a.ir,
                ["converge", *study, "--threads", "1", "--reference-cache", refs,
                 "--shard", f"{k}/{a.parts}", "-o", str(a.out / f"part-{k}")],
                ref, pure=False,
            )
            for k in range(1, a.parts + 1)
        ]
        merged = client.submit(
            run_ir, a.ir,
            ["converge", "merge", *[str(a.out / f"part-{k}") for k in range(1, a.parts + 1)],
             "-o", str(a.out / "merged")],
            *parts, pure=False,
        )
        print(merged.result(), end="")


if __name__ == "__main__":
    main()
