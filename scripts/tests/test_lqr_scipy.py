"""The clipped-LQR gain that `sweep check` prints against scipy's Riccati solver
(`scipy.linalg.solve_continuous_are`, a Schur-vector method that shares nothing with the
Newton-Kleinman iteration in crates/model/src/linalg.rs), to 1e-9 relative."""
from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.linalg import solve_continuous_are

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))

import bench_numpy  # noqa: E402
from test_load_results import sweep_binary  # noqa: E402

# Each case overrides the seed car's defaults (bench_numpy.DEFAULTS, the registry's).
CASES = [
    {},
    {"sprung_mass_kg": 1500.0, "tire_stiffness_n_per_m": 300000.0},
    {"unsprung_mass_kg": 90.0, "lqr_q_travel": 5.0e4, "lqr_q_tire": 0.0},
    {"lqr_q_acc": 3.0, "lqr_r": 2.0e-7, "lqr_q_tire": 1.0e6},
    {"p0_pa": 0.5e6, "v0_m3": 0.12, "spring_stiffness_n_per_m": 30000.0},
]
SECTION = {
    "sprung_mass_kg": "vehicle", "unsprung_mass_kg": "vehicle", "tire_stiffness_n_per_m": "vehicle",
    "spring_stiffness_n_per_m": "vehicle", "p0_pa": "air_spring", "v0_m3": "air_spring",
}


def scipy_gain(p: dict, k: float) -> np.ndarray:
    """DESIGN's LQR problem: the undamped car, u on the body and -u on the wheel."""
    ms, mu, ku = p["sprung_mass_kg"], p["unsprung_mass_kg"], p["tire_stiffness_n_per_m"]
    a = np.array([[0, 1, 0, -1], [-k / ms, 0, 0, 0], [0, 0, 0, 1], [k / mu, 0, -ku / mu, 0]], float)
    b = np.array([[0], [1 / ms], [0], [-1 / mu]])
    c = np.array([[-k / ms, 0, 0, 0]])  # a_s = c x + d u
    d = 1 / ms
    q = p["lqr_q_acc"] * c.T @ c + np.diag([p["lqr_q_travel"], 0, p["lqr_q_tire"], 0])
    n = p["lqr_q_acc"] * c.T * d
    r = np.array([[p["lqr_q_acc"] * d * d + p["lqr_r"]]])
    x = solve_continuous_are(a, b, q, r, s=n)
    return (np.linalg.solve(r, b.T @ x + n.T))[0]


@pytest.mark.parametrize("case", range(len(CASES)))
def test_sweep_check_gain_matches_scipy(case, tmp_path):
    over = CASES[case]
    sections: dict[str, list[str]] = {}
    for key, value in over.items():
        sections.setdefault(SECTION.get(key, "control"), []).append(f"{key}: {value!r}")
    body = "".join(f"{s}: {{{', '.join(v)}}}\n" for s, v in sections.items())
    spec = tmp_path / "lqr.yaml"
    spec.write_text(
        "name: lqr\nsimulation: {dt_s: 0.001, duration_s: 4.0, warmup_s: 1.0}\n" + body
        + "models: [linear_lqr, air_lqr]\nroads:\n  - sine: {amplitude_m: 0.02, frequency_hz: 1.5}\n"
    )
    out = subprocess.run([sweep_binary(), "check", str(spec)], check=True, capture_output=True, text=True).stdout
    params = {**bench_numpy.DEFAULTS, **over}
    num = r"([-+0-9.e]+)"
    for model in ("linear_lqr", "air_lqr"):
        m = re.search(rf"^\s+{model}\s+\[{num}, {num}, {num}, {num}\] \(design stiffness {num} N/m\)", out, re.M)
        assert m, out
        ours = np.array([float(m.group(i)) for i in range(1, 5)])
        k = float(m.group(5))
        # The design stiffness: k_s, or the air spring's k_air(0) from bench_numpy's formula.
        expected_k = params["spring_stiffness_n_per_m"] if model == "linear_lqr" else bench_numpy.air_rest_stiffness(params)
        assert abs(k - expected_k) <= 1e-9 * expected_k, (model, k, expected_k)
        theirs = scipy_gain(params, expected_k)
        rel = np.max(np.abs(ours - theirs)) / np.max(np.abs(theirs))
        assert rel < 1e-9, (model, over, ours, theirs, rel)
