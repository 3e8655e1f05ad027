"""The numpy re-implementation of the equations agrees with the sweep binary."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import polars as pl
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))

import bench_numpy  # noqa: E402
from test_load_results import sweep_binary  # noqa: E402

SPEC = """
simulation: {dt_s: 0.001, duration_s: 2.0, warmup_s: 0.5}
vehicle: {damping_n_s_per_m: [900, 2500], spring_stiffness_n_per_m: [18000, 30000]}
air_spring: {p0_pa: [0.5e6, 0.9e6]}
skyhook: {zeta_sky: [0.2, 1.0], c_min_n_s_per_m: 300, c_max_n_s_per_m: 3000}
models: [MODEL]
roads:
  - sine: {amplitude_m: 0.02, frequency_hz: 1.5}
"""


@pytest.mark.parametrize("model", bench_numpy.MODELS)
def test_numpy_and_sweep_agree(model, tmp_path):
    spec = tmp_path / "s.yaml"
    spec.write_text(SPEC.replace("MODEL", model))
    out = tmp_path / "out"
    subprocess.run([sweep_binary(), "run", str(spec), "--out", str(out), "--quiet"], check=True)
    df = pl.read_parquet(out / "results.parquet")
    # Axes that apply: damping x k_s, k_s x zeta, damping x p0, k_s (via c_sky) x p0 x zeta;
    # the laws without c_sky: k_s (linear) or p0 (air) only.
    spring, damper = model.split("_", 1)
    expected = {
        "passive": 4,
        "skyhook": 4 if spring == "linear" else 8,
        "hybrid": 4 if spring == "linear" else 8,
    }.get(damper, 2)
    assert df.height == expected and (df["status"] == "ok").all()
    fixed = {"c_min_n_s_per_m": 300.0, "c_max_n_s_per_m": 3000.0}  # in SPEC, not swept
    params = {**fixed, **bench_numpy.params_from_results(df)}
    theirs = bench_numpy.simulate(model, params, 2000, 1e-3, 500, 0.02, 1.5)
    assert bench_numpy.compare(df, theirs, 1e-9) < 1e-9
