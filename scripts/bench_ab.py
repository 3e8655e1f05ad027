# /// script
# requires-python = ">=3.10"
# dependencies = ["numpy>=1.26", "polars>=1.0", "pyarrow>=14"]
# ///
"""Paired whole-process timing of two `sweep` binaries: the README's "paired wall ratios".

    python scripts/bench_ab.py NEW OLD [--models M ...] [--threads 1 2] [--pairs 11]
    python scripts/bench_ab.py BIN BIN --models air2_passive --b-model air_passive

For each model and thread count it runs `A run sweeps/bench/MODEL.yaml --quiet --threads
T` and the same with B, one after the other, `--pairs` times, alternating which of the two
goes first, each into a fresh temporary directory, and prints the median, min and max of
the pairs' ratios of wall time A / B (below 1: A is faster). The two runs of a pair are
seconds apart, so the slow drifts of a shared VM (20 % within an hour here) cancel in each
ratio, where they would not between the medians of two separate series. On a noisy host
take 21 pairs or more: a ratio's spread there is often +-20 %.

Before timing, the first pair's results tables are compared, every column (the footer's
wall time aside): "identical" or the columns that differ. A change meant to keep every
result bit is checked on the way. With `--b-model`, B runs that model's workload instead
(one binary, two models: the ratio is the wall time per result row; every bench workload
has 10,000 steps), and the tables are not compared.

`--spec FILE` times any spec instead of the bench workloads. A workload for a model
without a file in sweeps/bench is written as `bench_numpy.py` does (its `bench_spec`).
"""
from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import polars as pl

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))
from bench_numpy import host_cpu, workload  # noqa: E402  (the bench spec of a model)

SEED_MODELS = ["linear_passive", "linear_skyhook", "air_passive", "air_skyhook", "air2_passive"]


def timed_run(binary: str, spec: Path, threads: str, out: Path) -> float:
    """Wall seconds of one whole `sweep run` process."""
    t0 = time.perf_counter()
    subprocess.run(
        [binary, "run", str(spec), "--out", str(out), "--threads", threads, "--quiet"],
        check=True,
    )
    return time.perf_counter() - t0


def same_bits(ca: pl.Series, cb: pl.Series) -> bool:
    """Whether two columns hold the same values, floats bit for bit (-0.0 and 0.0
    differ, NaN equals NaN), nulls in the same rows."""
    if ca.dtype.is_float() and cb.dtype.is_float():
        if not ca.is_null().equals(cb.is_null()):
            return False
        bits = [c.drop_nulls().cast(pl.Float64).to_numpy().view(np.uint64) for c in (ca, cb)]
        return bool(np.array_equal(bits[0], bits[1]))
    return ca.equals(cb, check_dtypes=False, check_names=False, null_equal=True)


def differing_columns(a: Path, b: Path) -> list[str]:
    """The columns in which two results tables differ; a column in only one of them, or
    a different row count, counts as a difference."""
    ta, tb = pl.read_parquet(a), pl.read_parquet(b)
    if ta.height != tb.height:
        return [f"(rows: {ta.height} against {tb.height})"]
    names = list(dict.fromkeys(ta.columns + tb.columns))
    return [n for n in names if n not in ta.columns or n not in tb.columns or not same_bits(ta[n], tb[n])]


def pairs(a: str, b: str, spec_a: Path, spec_b: Path, threads: str, n: int, compare: bool):
    """`n` wall ratios A / B (per result row), and the first pair's differing columns
    (None when not compared)."""
    ratios, differ, rows_per_b_row = [], None, None
    for i in range(n):
        with tempfile.TemporaryDirectory() as tmp:
            out_a, out_b = Path(tmp) / "a", Path(tmp) / "b"
            order = [(a, spec_a, out_a), (b, spec_b, out_b)]
            walls = {}
            for binary, spec, out in order if i % 2 == 0 else order[::-1]:
                walls[out] = timed_run(binary, spec, threads, out)
            if i == 0:
                # The same specs give the same rows every time: counted and compared once.
                rows = [pl.scan_parquet(o / "results.parquet").select(pl.len()).collect().item()
                        for o in (out_a, out_b)]
                rows_per_b_row = rows[0] / rows[1]
                if compare:
                    differ = differing_columns(out_a / "results.parquet", out_b / "results.parquet")
            ratios.append(walls[out_a] / walls[out_b] / rows_per_b_row)
    return ratios, differ


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("a", help="binary A (the new build)")
    ap.add_argument("b", help="binary B (the old build)")
    ap.add_argument("--models", nargs="*", default=SEED_MODELS, help="bench workloads (default: the five of sweeps/bench)")
    ap.add_argument("--b-model", help="B runs this model's workload instead (one binary, two models)")
    ap.add_argument("--spec", type=Path, help="time this spec instead of the bench workloads")
    ap.add_argument("--threads", nargs="*", default=["1", "2"], help="thread counts (default: 1 2)")
    ap.add_argument("--pairs", type=int, default=11, help="pairs per model and thread count (default 11)")
    args = ap.parse_args(argv)
    if args.pairs < 1:
        ap.error(f"--pairs must be at least 1, got {args.pairs}")
    for binary in (args.a, args.b):
        if not os.access(binary, os.X_OK):
            ap.error(f"{binary}: not an executable file")
    jobs = [(str(args.spec), args.spec, args.spec)] if args.spec else [
        (m if not args.b_model else f"{m} / {args.b_model}", workload(m)[0], workload(args.b_model or m)[0])
        for m in args.models
    ]
    backend = os.environ.get("QUARTER_SWEEP_BACKEND") or "auto"
    print(f"host: {host_cpu()}; QUARTER_SWEEP_BACKEND={backend}")
    print(f"{'workload':<32}{'threads':>8}{'pairs':>6}{'A/B median':>12}{'min':>8}{'max':>8}  results")
    for name, spec_a, spec_b in jobs:
        for threads in args.threads:
            try:
                ratios, differ = pairs(args.a, args.b, spec_a, spec_b, threads, args.pairs, spec_a == spec_b)
            except subprocess.CalledProcessError as e:
                # The sweep has printed its own error above.
                print(f"bench_ab.py: `{' '.join(e.cmd)}` failed (exit status {e.returncode})", file=sys.stderr)
                return 1
            same = "not compared" if differ is None else "identical" if not differ else "differ: " + ", ".join(differ)
            print(f"{name:<32}{threads:>8}{len(ratios):>6}{statistics.median(ratios):>12.3f}"
                  f"{min(ratios):>8.3f}{max(ratios):>8.3f}  {same}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
