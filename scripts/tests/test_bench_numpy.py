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


# The peers of `bench_numpy.py --peers` (scripts/peers/): their physics is the sweep's, so
# on the same cars their RMS figures agree with numpy's independent implementation.
PEER_CARS = {
    "linear_passive": ([900.0, 2500.0, 1200.0], [18000.0, 30000.0, 23390.0]),
    "air_skyhook": ([0.5e6, 0.9e6, 0.7e6], [0.2, 1.0, 0.4]),
}


def numpy_reference(model, p1, p2):
    import numpy as np

    keys = bench_numpy.PEER_PARAMS[model]
    params = {keys[0]: np.array(p1), keys[1]: np.array(p2)}
    ref = bench_numpy.simulate(model, params, 10_000, 1e-3, 1000, 0.02, 1.5)
    return np.stack([ref[m] for m in bench_numpy.PEER_METRICS], axis=1)


@pytest.mark.parametrize("model", sorted(PEER_CARS))
def test_c_peer_agrees_with_numpy(model, tmp_path):
    import shutil

    import numpy as np

    if shutil.which("gcc") is None:
        pytest.skip("no gcc")
    exe = tmp_path / "quarter_car"
    assert bench_numpy.build_c_peer(exe)
    p1, p2 = PEER_CARS[model]
    params, out = tmp_path / "p.f64", tmp_path / "o.f64"
    np.stack([p1, p2], axis=1).astype("<f8").tofile(params)
    run = subprocess.run([str(exe), model, str(params), str(out), "2"], check=True, capture_output=True, text=True)
    assert float(run.stdout) > 0.0
    theirs = np.fromfile(out, dtype="<f8").reshape(-1, 3)
    ref = numpy_reference(model, p1, p2)
    assert np.max(np.abs(theirs - ref) / np.abs(ref)) < 1e-9


@pytest.mark.parametrize("model", sorted(PEER_CARS))
def test_numba_peer_agrees_with_numpy(model):
    import numpy as np

    pytest.importorskip("numba", reason="pip install -r scripts/requirements-peers.txt")
    sys.path.insert(0, str(ROOT / "scripts" / "peers"))
    import numba_blocks

    p1, p2 = (np.array(v) for v in PEER_CARS[model])
    wall, theirs = numba_blocks.run(model, p1, p2, 2)
    assert wall > 0.0
    ref = numpy_reference(model, p1, p2)
    assert np.max(np.abs(theirs - ref) / np.abs(ref)) < 1e-9
