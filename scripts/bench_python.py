"""The Python package's `run` against the CLI on the same spec.

    python scripts/bench_python.py [SPEC] [--repeats N] [--threads T] [--sweep-bin PATH]

Times `quarter_sweep.run(SPEC)` inside this process (the call, from the spec to the
Polars DataFrame) and the CLI's whole process (`sweep run SPEC --out TMP --quiet`, which
also writes Parquet), alternating the two N times, and prints min and median of each and
their ratio. The default spec is sweeps/bench/air_skyhook.yaml (4,096 cars x 10,000
steps). Needs the package installed (`pip install ./crates/python`).
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

import quarter_sweep as qs

REPO = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("spec", nargs="?", default=str(REPO / "sweeps/bench/air_skyhook.yaml"))
    ap.add_argument("--repeats", type=int, default=9)
    ap.add_argument("--threads", type=int, default=None)
    ap.add_argument("--sweep-bin", default=str(REPO / "target/release/sweep"))
    args = ap.parse_args()

    threads = ["--threads", str(args.threads)] if args.threads else []
    py, cli = [], []
    rows = 0
    qs.run(args.spec, threads=args.threads)  # warm: the package and polars loaded
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        rows = qs.run(args.spec, threads=args.threads).height
        py.append(time.perf_counter() - t0)
        out = Path(tempfile.mkdtemp(prefix="qs-bench-"))
        t0 = time.perf_counter()
        subprocess.run([args.sweep_bin, "run", args.spec, "--out", str(out / "o"), "--quiet", *threads], check=True)
        cli.append(time.perf_counter() - t0)
        shutil.rmtree(out)
    steps = qs.check(args.spec)["car_steps"]
    for name, t in (("python run()", py), ("CLI process", cli)):
        print(
            f"{name:<13} min {min(t):.3f} s  median {statistics.median(t):.3f} s  "
            f"({steps / min(t):.3e} car-steps/s at the min)"
        )
    print(
        f"{rows} rows; python/CLI: min {min(py) / min(cli):.3f}, "
        f"median {statistics.median(py) / statistics.median(cli):.3f}"
    )


if __name__ == "__main__":
    main()
