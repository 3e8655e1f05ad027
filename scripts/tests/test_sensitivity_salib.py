"""`sweep sensitivity` against SALib: the same first-order and total indices (SALib's
`analyze.sobol`, no second order) on the same output column ordered by sample_id, and
the design's rows in the block layout SALib's `sample.sobol` writes (A, AB_1..AB_d, B)."""
from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
import polars as pl
from SALib.analyze import sobol

from test_load_results import sweep_binary

PARAMETERS = {
    "air_spring.p0_pa": ("p0_pa", 0.5e6, 0.9e6, "linear"),
    "air_spring.v0_m3": ("v0_m3", 0.05, 0.15, "log"),
    "control.zeta_sky": ("zeta_sky", 0.1, 1.0, "linear"),
}
N = 256


def spec_text() -> str:
    params = "\n".join(
        f"    {key}: {{min: {lo}, max: {hi}, scale: {scale}}}"
        for key, (_, lo, hi, scale) in PARAMETERS.items()
    )
    return f"""name: salib
simulation: {{dt_s: 0.001, duration_s: 3.0, warmup_s: 0.5}}
models: [air_skyhook]
roads:
  - iso8608: {{class: C, speed_mps: 20}}
design:
  kind: saltelli
  samples: {N}
  seed: 11
  parameters:
{params}
"""


def test_indices_equal_salib_and_rows_follow_its_layout(tmp_path: Path) -> None:
    sweep = sweep_binary()
    spec = tmp_path / "salib.yaml"
    spec.write_text(spec_text())
    out = tmp_path / "out"
    subprocess.run([sweep, "run", str(spec), "--out", str(out), "--quiet"], check=True)
    metrics = ["rms_acc_m_s2", "rms_tire_force_n"]
    args = [sweep, "sensitivity", str(out), "--bootstrap", "100"]
    for m in metrics:
        args += ["--metric", m]
    subprocess.run(args, check=True, capture_output=True)

    df = pl.read_parquet(out / "results.parquet").sort("sample_id")
    d = len(PARAMETERS)
    assert df.height == N * (d + 2)
    assert df["sample_id"].to_list() == list(range(df.height))
    assert (df["status"] == "ok").all()

    # The layout: in each block, AB_j is A with column j taken from B.
    cols = [c for c, *_ in PARAMETERS.values()]
    x = df.select(cols).to_numpy().reshape(N, d + 2, d)
    a, b = x[:, 0, :], x[:, d + 1, :]
    for j in range(d):
        want = a.copy()
        want[:, j] = b[:, j]
        assert np.array_equal(x[:, j + 1, :], want)
    for j, (_, lo, hi, _) in enumerate(PARAMETERS.values()):
        assert (x[:, :, j] >= lo).all() and (x[:, :, j] <= hi).all()

    ours = pl.read_parquet(tmp_path / "out.sensitivity.parquet")
    assert ours.columns[-7:] == ["parameter", "s1", "s1_conf", "st", "st_conf", "metric",
                                 "base_points"]
    assert (ours["base_points"] == N).all()
    problem = {
        "num_vars": d,
        "names": cols,
        "bounds": [[lo, hi] for _, lo, hi, _ in PARAMETERS.values()],
    }
    for m in metrics:
        y = df[m].to_numpy()
        salib = sobol.analyze(problem, y, calc_second_order=False, num_resamples=100,
                              print_to_console=False, seed=1)
        got = ours.filter(pl.col("metric") == m)
        assert got["parameter"].to_list() == cols
        np.testing.assert_allclose(got["s1"].to_numpy(), salib["S1"], rtol=0, atol=1e-9)
        np.testing.assert_allclose(got["st"].to_numpy(), salib["ST"], rtol=0, atol=1e-9)
        # The intervals come from other resamples than SALib's: the same size, not bits.
        ratio = got["st_conf"].to_numpy() / salib["ST_conf"]
        assert ((ratio > 0.5) & (ratio < 2.0)).all(), ratio
