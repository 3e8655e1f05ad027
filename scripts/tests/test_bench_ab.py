"""`bench_ab.py`: paired timing of two sweep binaries, and its check of the result bits."""
from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import polars as pl

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))

import bench_ab  # noqa: E402
from test_load_results import sweep_binary  # noqa: E402

SPEC = """
simulation: {dt_s: 0.001, duration_s: 1.0, warmup_s: 0.2}
air_spring: {p0_pa: [0.5e6, 0.7e6, 0.9e6]}
models: [linear_passive, air_passive]
roads:
  - sine: {amplitude_m: 0.02, frequency_hz: 1.5}
"""


def test_a_binary_against_itself_gives_identical_results_and_a_ratio_near_one(tmp_path, capsys):
    spec = tmp_path / "s.yaml"
    spec.write_text(SPEC)
    sweep = sweep_binary()
    assert bench_ab.main([sweep, sweep, "--spec", str(spec), "--threads", "1", "--pairs", "3"]) == 0
    lines = capsys.readouterr().out.splitlines()
    # The host line names the CPU (every figure names its machine), then the table.
    assert lines[0].startswith("host: ") and "cores" in lines[0] and "QUARTER_SWEEP_BACKEND=" in lines[0]
    assert lines[1].startswith("workload") and len(lines) == 3
    fields = lines[2].split()
    # workload, threads, pairs, median, min, max, "identical"
    assert fields[1:3] == ["1", "3"] and fields[-1] == "identical"
    median, lo, hi = map(float, fields[3:6])
    assert lo <= median <= hi
    # The same work twice: far from a factor of 3 even on a loaded host.
    assert 1 / 3 < median < 3


def write(path: Path, **columns) -> Path:
    pl.DataFrame(columns).write_parquet(path)
    return path


def test_the_results_check_compares_bits(tmp_path):
    nan = math.nan
    a = write(tmp_path / "a.parquet", x=[1.0, nan, None, 0.0], s=["ok", "ok", "diverged", "ok"])
    same = write(tmp_path / "same.parquet", x=[1.0, nan, None, 0.0], s=["ok", "ok", "diverged", "ok"])
    assert bench_ab.differing_columns(a, same) == []
    ulp = write(tmp_path / "ulp.parquet", x=[float(np.nextafter(1.0, 2.0)), nan, None, 0.0],
                s=["ok", "ok", "diverged", "ok"])
    assert bench_ab.differing_columns(a, ulp) == ["x"]
    signed_zero = write(tmp_path / "z.parquet", x=[1.0, nan, None, -0.0], s=["ok", "ok", "diverged", "ok"])
    assert bench_ab.differing_columns(a, signed_zero) == ["x"]
    moved_null = write(tmp_path / "n.parquet", x=[1.0, None, nan, 0.0], s=["ok", "ok", "diverged", "ok"])
    assert bench_ab.differing_columns(a, moved_null) == ["x"]
    status = write(tmp_path / "st.parquet", x=[1.0, nan, None, 0.0], s=["ok", "ok", "ok", "ok"])
    assert bench_ab.differing_columns(a, status) == ["s"]
    extra = write(tmp_path / "e.parquet", x=[1.0, nan, None, 0.0], s=["ok", "ok", "diverged", "ok"],
                  y=[0.0, 0.0, 0.0, 0.0])
    assert bench_ab.differing_columns(a, extra) == ["y"]
    short = write(tmp_path / "short.parquet", x=[1.0], s=["ok"])
    assert bench_ab.differing_columns(a, short) == ["(rows: 4 against 1)"]


def test_a_bench_workload_runs_by_its_model_name(capsys):
    # sweeps/bench/linear_passive.yaml, the shortest of the five (about 0.5 s a run).
    sweep = sweep_binary()
    assert bench_ab.main([sweep, sweep, "--models", "linear_passive", "--threads", "2", "--pairs", "1"]) == 0
    fields = capsys.readouterr().out.splitlines()[2].split()
    assert fields[0] == "linear_passive" and fields[-1] == "identical"
