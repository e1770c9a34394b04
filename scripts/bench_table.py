"""Turns `cargo bench -- --output-format bencher` lines into ns per element.

    cargo bench --bench sequences -- --output-format bencher | python3 scripts/bench_table.py ELEMENTS_PER_ITER_BY_NAME
Elements per iteration are parsed from the benchmark name's trailing /D (dimensions) times POINTS.
"""
import re, sys
points = int(sys.argv[1]) if len(sys.argv) > 1 else 4096
for line in sys.stdin:
    m = re.match(r"test (\S+) \.\.\. bench:\s+([\d,]+) ns/iter", line)
    if not m:
        continue
    name, ns = m.group(1), int(m.group(2).replace(",", ""))
    dims = int(name.rsplit("/", 1)[1])
    print(f"{name:60s} {ns/1e3:10.1f} us  {ns/(points*dims):7.2f} ns/coord")
