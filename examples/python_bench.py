"""The Python module's overhead: ``compute(...)`` plus ``.nodes()`` from
Python against the engine's own time in the same process, and against the
command line's whole process writing nodes.parquet (Examples 1 and 2 at
their 200×200 grids, median of 7 runs after a warm-up).

    pip install ./crates/python && cargo build --release
    python3 examples/python_bench.py
"""

import os
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

import pyarrow  # noqa: F401  (imported before timing)

import hyrecro

ROOT = Path(__file__).resolve().parents[1]
BIN = os.environ.get("HYRECRO_BIN", str(ROOT / "target" / "release" / "hyrecro"))
RUNS = 7


def median_of(f):
    f()
    return statistics.median(f() for _ in range(RUNS))


def main():
    robot = hyrecro.Robot.default()
    print(f"machine: {os.cpu_count()} logical CPUs; median of {RUNS} runs")
    print()
    print("| scene | engine (s) | compute (s) | compute + nodes() (s) | overhead over the engine | CLI whole process (s) |")
    print("|---|---|---|---|---|---|")
    for n in (1, 2):
        scene = hyrecro.Scene.example(n)
        engine, call, total = [], [], []
        for _ in range(RUNS + 1):
            t0 = time.perf_counter()
            ws = hyrecro.compute(robot, scene)
            t1 = time.perf_counter()
            table = ws.nodes()
            t2 = time.perf_counter()
            assert table.num_rows > 0
            engine.append(ws.engine_seconds)
            call.append(t1 - t0)
            total.append(t2 - t0)
        e, c, t = (statistics.median(v[1:]) for v in (engine, call, total))
        with tempfile.TemporaryDirectory() as out:
            def cli():
                t0 = time.perf_counter()
                subprocess.run([BIN, "workspace", "--example", str(n), "--quiet", "--out", out], check=True)
                return time.perf_counter() - t0
            whole = median_of(cli)
        print(f"| Example {n} | {e:.4f} | {c:.4f} | {t:.4f} | {100 * (t / e - 1):+.1f} % | {whole:.4f} |")


if __name__ == "__main__":
    main()
