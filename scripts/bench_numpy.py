# /// script
# requires-python = ">=3.10"
# dependencies = ["numpy>=1.26", "polars>=1.0", "pyarrow>=14"]
# ///
"""The performance workload in numpy, batched over cars, beside `sweep run`.

    python scripts/bench_numpy.py --sweep target/release/sweep [--threads 2] [--repeat 11] [--models ...] [--peers]

For each model it runs `sweep run sweeps/bench/<model>.yaml` (4096 cars, 10,000 steps of
1 ms on a sine road) `--repeat` times and reports the median whole-process rate (and the
range), then simulates the same cars with the
same physics in numpy (classic RK4, per-step control, same metric window), checks
that the RMS figures agree, and prints car-steps per second of both and their ratio.

With `--peers` it also runs, for `linear_passive` and `air_skyhook`, the two hand-written
peers of `scripts/peers/` on the same cars: a C kernel (gcc -O3 -march=native -ffast-math,
OpenMP) and a numba kernel (fastmath, prange), both over 32-car blocks with only the three
seed RMS sums, timed in-process (no start-up, no I/O); it checks that their RMS figures
agree with ours and prints each one's median rate and our ratio to it. The numba peer
needs `pip install -r scripts/requirements-peers.txt`; without numba (or gcc) that peer is
skipped with a note.

`simulate()` is also used by the tests on small workloads, as an independent
implementation of the equations of DESIGN.md section 1.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import polars as pl
import pyarrow.parquet as pq

ROOT = Path(__file__).resolve().parents[1]
SEED_MODELS = ["linear_passive", "linear_skyhook", "air_passive", "air_skyhook"]
DAMPERS = ["passive", "skyhook", "skyhook_onoff", "groundhook", "hybrid", "add", "sh_add", "lqr"]
MODELS = [f"{s}_{d}" for s in ("linear", "air", "air2") for d in DAMPERS]
DEFAULTS = dict(
    sprung_mass_kg=800.0, unsprung_mass_kg=50.0, spring_stiffness_n_per_m=23390.0,
    tire_stiffness_n_per_m=100000.0, damping_n_s_per_m=1200.0, p0_pa=0.7e6, pa_pa=0.1e6,
    v0_m3=0.095, polytropic_n=1.381, h0_m=0.252, zeta_sky=0.4, c_min_n_s_per_m=0.0,
    c_max_n_s_per_m=10000.0, zeta_gnd=0.4, hybrid_alpha=0.5, sh_add_crossover_hz=2.0,
    lqr_q_acc=1.0, lqr_q_travel=1.0e3, lqr_q_tire=1.0e4, lqr_r=0.0,
    orifice_diameter_m=0.01, discharge_coefficient=0.8, temperature_k=293.15,
)
GAMMA = 1.4


def phi(r):
    """The ISO 6358 flow function sqrt(r^(2/gamma) - r^((gamma+1)/gamma))."""
    with np.errstate(invalid="ignore"):
        return np.sqrt(r ** (2 / GAMMA) - r ** ((GAMMA + 1) / GAMMA))


R_STAR = (2 / (GAMMA + 1)) ** (GAMMA / (GAMMA - 1))
AE = [-531.0, -4.68, 10.6, -0.601, 0.00261, 0.0451]  # seed eq. 5, highest power first


def area(dh):
    out = np.zeros_like(dh) + AE[0]
    for c in AE[1:]:
        out = out * dh + c
    return out


def air_rest_stiffness(p: dict):
    """k_air(0) = dF/d(travel) at rest, differentiated by hand from seed eqs. 4-8: with
    V = V0 at rest and dV/d(dh) = A'(0) h0 - A(0), k = -n P0 / V0 (A'(0) h0 - A(0)) A(0)
    + (P0 - Pa) A'(0)."""
    a0, a1 = AE[-1], AE[-2]
    n, p0, v0 = p["polytropic_n"], p["p0_pa"], p["v0_m3"]
    return -n * p0 / v0 * (a1 * p["h0_m"] - a0) * a0 + (p0 - p["pa_pa"]) * a1


def lqr_gain(g: dict, k_spring) -> np.ndarray:
    """The clipped-LQR gain of each car, shape (cars, 4), from the stable invariant subspace
    of the Hamiltonian (numpy's eig, which balances first): the design of docs/design.md
    ("Damper laws", lqr), solved once per distinct design."""
    keys = np.stack([g["sprung_mass_kg"], g["unsprung_mass_kg"], np.broadcast_to(k_spring, g["sprung_mass_kg"].shape),
                     g["tire_stiffness_n_per_m"], g["lqr_q_acc"], g["lqr_q_travel"], g["lqr_q_tire"], g["lqr_r"]], axis=1)
    designs, inverse = np.unique(keys, axis=0, return_inverse=True)
    gains = np.empty((len(designs), 4))
    for i, (ms, mu, k, ku, qa, qt, qw, r) in enumerate(designs):
        a = np.array([[0, 1, 0, -1], [-k / ms, 0, 0, 0], [0, 0, 0, 1], [k / mu, 0, -ku / mu, 0]], float)
        b = np.array([0, 1 / ms, 0, -1 / mu])
        c0, d = -k / ms, 1 / ms
        q = np.diag([qa * c0 * c0 + qt, 0, qw, 0])
        n = np.array([qa * c0 * d, 0, 0, 0])
        rr = qa * d * d + r
        a_bar, q_bar = a - np.outer(b, n) / rr, q - np.outer(n, n) / rr
        h = np.block([[a_bar, -np.outer(b, b) / rr], [-q_bar, -a_bar.T]])
        vals, vecs = np.linalg.eig(h)
        u = vecs[:, vals.real < 0]
        x = np.real(np.linalg.solve(u[:4].T, u[4:].T).T)
        gains[i] = (b @ x + n) / rr
    return gains[inverse.reshape(-1)]


def simulate(model: str, p: dict, n_steps: int, dt: float, warmup_steps: int, amp: float, freq: float) -> dict:
    """RK4 of `len(cars)` quarter cars on z = amp sin(2 pi f t); returns RMS/peak metrics."""
    n_cars = len(next(iter(v for v in p.values() if isinstance(v, np.ndarray))))
    g = {k: np.broadcast_to(np.asarray(p.get(k, v), dtype=float), (n_cars,)) for k, v in DEFAULTS.items()}
    spring, damper = model.split("_", 1)
    inv_ms, inv_mu, ku = 1.0 / g["sprung_mass_kg"], 1.0 / g["unsprung_mass_kg"], g["tire_stiffness_n_per_m"]
    ae0 = AE[-1]
    reservoir = g["v0_m3"] - ae0 * g["h0_m"]
    static = (g["p0_pa"] - g["pa_pa"]) * ae0
    c_sky = 2.0 * g["zeta_sky"] * np.sqrt(g["spring_stiffness_n_per_m"] * g["sprung_mass_kg"])
    c_gnd = 2.0 * g["zeta_gnd"] * np.sqrt(g["tire_stiffness_n_per_m"] * g["unsprung_mass_kg"])
    c_min, c_max = g["c_min_n_s_per_m"], g["c_max_n_s_per_m"]
    omega2 = (2.0 * math.pi * g["sh_add_crossover_hz"]) ** 2  # (w2 is a stage variable below)
    if damper == "lqr":
        design_k = g["spring_stiffness_n_per_m"] if spring == "linear" else air_rest_stiffness(g)
        gain = lqr_gain(g, design_k).T

    # air2 (docs/design.md "air2"): bag and reservoir, each polytropic about rest, joined
    # by an ISO 6358 orifice, linear in the pressure difference above the ratio 0.995.
    rho0 = g["p0_pa"] / (287.05 * g["temperature_k"])
    total_mass = rho0 * g["v0_m3"]
    bag_mass0 = rho0 * ae0 * g["h0_m"]
    kflow = g["discharge_coefficient"] * math.pi / 4 * g["orifice_diameter_m"] ** 2 * math.sqrt(2 * GAMMA / (GAMMA - 1))
    phi_lin, phi_star = float(phi(0.995)), float(phi(R_STAR))

    def f_spring(travel, m):
        """The spring force, tension-positive, and d(m_b)/dt (0 without an orifice)."""
        if spring == "linear":
            return g["spring_stiffness_n_per_m"] * travel, 0.0
        dh = -travel
        a = area(dh)
        if spring == "air":
            vol = reservoir + a * (g["h0_m"] - dh)
            return static - (g["p0_pa"] * (g["v0_m3"] / vol) ** g["polytropic_n"] - g["pa_pa"]) * a, 0.0
        rho_b, rho_r = m / (a * (g["h0_m"] - dh)), (total_mass - m) / reservoir
        p_b = g["p0_pa"] * (rho_b / rho0) ** g["polytropic_n"]
        p_r = g["p0_pa"] * (rho_r / rho0) ** g["polytropic_n"]
        up = p_b >= p_r
        p_u, p_d, rho_u = np.where(up, p_b, p_r), np.where(up, p_r, p_b), np.where(up, rho_b, rho_r)
        r = p_d / p_u
        psi = np.where(r > 0.995, phi_lin * (1 - r) / 0.005, np.where(r >= R_STAR, phi(r), phi_star))
        mdot = kflow * np.sqrt(p_u * rho_u) * psi
        return static - (p_b - g["pa_pa"]) * a, np.where(up, -mdot, mdot)

    def coeff(xs, vs, xu, vu, m, z, c_prev):
        """The damper law (docs/design.md, "Damper laws"); `c_prev` is the coefficient in
        force since the last update, for the accelerometer of add and sh_add; `z` the road
        under the wheel, for lqr's tire deflection."""
        if damper == "passive":
            return g["damping_n_s_per_m"]
        rel = vs - vu
        if damper in ("add", "sh_add"):
            a_s = -(f_spring(xs - xu, m)[0] + c_prev * rel) * inv_ms
        sky, gnd = vs * rel > 0, -vu * rel > 0
        with np.errstate(divide="ignore", invalid="ignore"):
            if damper == "skyhook":
                on, cmd = sky, np.clip(c_sky * vs / rel, c_min, c_max)
            elif damper == "groundhook":
                on, cmd = gnd, np.clip(c_gnd * -vu / rel, c_min, c_max)
            elif damper == "hybrid":
                alpha = g["hybrid_alpha"]
                num = alpha * c_sky * np.where(sky, vs, 0.0) + (1 - alpha) * c_gnd * np.where(gnd, -vu, 0.0)
                on, cmd = ((alpha > 0) & sky) | ((alpha < 1) & gnd), np.clip(num / rel, c_min, c_max)
            elif damper == "skyhook_onoff":
                on, cmd = sky, c_max
            elif damper == "add":
                on, cmd = a_s * rel > 0, c_max
            elif damper == "sh_add":
                fast = a_s * a_s - omega2 * vs * vs > 0
                on, cmd = np.where(fast, a_s * rel > 0, sky), c_max
            elif damper == "lqr":
                minus_u = gain[0] * (xs - xu) + gain[1] * vs + gain[2] * (xu - z) + gain[3] * vu
                on, cmd = minus_u * rel > 0, np.clip(minus_u / rel, c_min, c_max)
            else:
                raise ValueError(f"unknown damper {damper!r}")
        return np.where(on, cmd, c_min)

    def acc(xs, vs, xu, vu, m, z, c):
        fsp, dm = f_spring(xs - xu, m)
        fd = c * (vs - vu)
        ft = ku * (xu - z)
        return (-fsp - fd) * inv_ms, (fsp + fd - ft) * inv_mu, ft, dm

    zh = amp * np.sin(2 * math.pi * freq * np.arange(2 * n_steps + 1) * (dt / 2))
    xs, vs, xu, vu = (np.zeros(n_cars) for _ in range(4))
    m = bag_mass0.copy()
    s_acc = np.zeros(n_cars); s_disp = np.zeros(n_cars); s_tire = np.zeros(n_cars); peak = np.zeros(n_cars)
    count = 0
    h = dt / 2
    c = c_min
    for k in range(n_steps + 1):
        c = coeff(xs, vs, xu, vu, m, zh[2 * k], c)
        a1, u1, ft, m1 = acc(xs, vs, xu, vu, m, zh[2 * k], c)
        if k >= warmup_steps:
            count += 1
            s_acc += a1 * a1; s_disp += xs * xs; s_tire += ft * ft
            peak = np.maximum(peak, np.abs(a1))
        if k == n_steps:
            break
        x2, v2, y2, w2 = xs + h * vs, vs + h * a1, xu + h * vu, vu + h * u1
        a2, u2, _, m2 = acc(x2, v2, y2, w2, m + h * m1, zh[2 * k + 1], c)
        x3, v3, y3, w3 = xs + h * v2, vs + h * a2, xu + h * w2, vu + h * u2
        a3, u3, _, m3 = acc(x3, v3, y3, w3, m + h * m2, zh[2 * k + 1], c)
        x4, v4, y4, w4 = xs + dt * v3, vs + dt * a3, xu + dt * w3, vu + dt * u3
        a4, u4, _, m4 = acc(x4, v4, y4, w4, m + dt * m3, zh[2 * k + 2], c)
        s = dt / 6
        m = m + s * (m1 + 2 * m2 + 2 * m3 + m4)
        xs, vs, xu, vu = (xs + s * (vs + 2 * v2 + 2 * v3 + v4), vs + s * (a1 + 2 * a2 + 2 * a3 + a4),
                          xu + s * (vu + 2 * w2 + 2 * w3 + w4), vu + s * (u1 + 2 * u2 + 2 * u3 + u4))
    return dict(rms_acc_m_s2=np.sqrt(s_acc / count), rms_disp_m=np.sqrt(s_disp / count),
                rms_tire_force_n=np.sqrt(s_tire / count), peak_acc_m_s2=peak)


def bench_spec(model: str) -> Path:
    """The workload of a law without a file in sweeps/bench: 4096 cars, a 64 x 64 grid of
    the spring (k_s or P0) x c_max, c_min 300, the same road and steps."""
    spring = model.split("_", 1)[0]
    axis = ("vehicle: {spring_stiffness_n_per_m: {start: 15000, stop: 35000, steps: 64}}"
            if spring == "linear" else "air_spring: {p0_pa: {start: 0.5e6, stop: 0.9e6, steps: 64}}")
    path = Path(tempfile.gettempdir()) / f"quarter_sweep_bench_{model}.yaml"
    path.write_text(
        f"name: bench_{model}\n"
        "simulation: {dt_s: 0.001, duration_s: 10.0, warmup_s: 1.0}\n"
        f"{axis}\n"
        "control: {c_min_n_s_per_m: 300, c_max_n_s_per_m: {start: 2000, stop: 6000, steps: 64}}\n"
        f"models: [{model}]\n"
        "roads:\n  - sine: {amplitude_m: 0.02, frequency_hz: 1.5}\n"
    )
    return path


def workload(model: str) -> tuple[Path, dict]:
    """A model's bench spec, sweeps/bench/MODEL.yaml or else [`bench_spec`]'s, and the spec
    values that are not swept (so not columns of the results)."""
    spec = ROOT / "sweeps" / "bench" / f"{model}.yaml"
    if spec.exists():
        return spec, {}
    return bench_spec(model), {"c_min_n_s_per_m": 300.0}


def params_from_results(df: pl.DataFrame) -> dict:
    """Per-car parameters from the swept columns of a results table."""
    return {k: df[k].to_numpy() for k in DEFAULTS if k in df.columns}


def compare(ours: pl.DataFrame, theirs: dict, rtol: float) -> float:
    worst = 0.0
    for metric, values in theirs.items():
        mine = ours[metric].to_numpy()
        worst = max(worst, float(np.max(np.abs(mine - values) / np.abs(values))))
    if worst > rtol:
        raise AssertionError(f"numpy and sweep disagree: max relative difference {worst:.3e} > {rtol:g}")
    return worst


PEER_PARAMS = {"linear_passive": ("damping_n_s_per_m", "spring_stiffness_n_per_m"),
               "air_skyhook": ("p0_pa", "zeta_sky")}
PEER_METRICS = ("rms_acc_m_s2", "rms_disp_m", "rms_tire_force_n")


def build_c_peer(exe: Path) -> bool:
    """Compiles scripts/peers/quarter_car.c to `exe`; False (with a note) where gcc fails."""
    cc = ["gcc", "-O3", "-march=native", "-ffast-math", "-fopenmp",
          str(ROOT / "scripts" / "peers" / "quarter_car.c"), "-o", str(exe), "-lm"]
    try:
        subprocess.run(cc, check=True)
    except (OSError, subprocess.CalledProcessError) as e:
        print(f"  (C peer skipped: {' '.join(cc)} failed: {e})")
        return False
    return True


def peer_rates(model: str, df: pl.DataFrame, threads: int, repeat: int, exe: Path | None) -> list[tuple[str, float, float]]:
    """(peer, median car-steps/s, max relative difference from `df`) of each peer that can
    run here, on the cars of `df`; `exe` is the built C peer (None: skip it)."""
    p1, p2 = (df[k].to_numpy().astype(np.float64) for k in PEER_PARAMS[model])
    ours = np.stack([df[m].to_numpy() for m in PEER_METRICS], axis=1)
    steps = df.height * 10_000
    out = []

    def worst(theirs):
        return float(np.max(np.abs(theirs - ours) / np.abs(ours)))

    if exe is not None:
        params, res = exe.parent / "params.f64", exe.parent / "out.f64"
        np.stack([p1, p2], axis=1).astype("<f8").tofile(params)
        walls = []
        for _ in range(repeat):
            run = subprocess.run([str(exe), model, str(params), str(res), str(threads)],
                                 check=True, capture_output=True, text=True)
            walls.append(float(run.stdout))
        theirs = np.fromfile(res, dtype="<f8").reshape(-1, 3)
        out.append(("C", steps / sorted(walls)[len(walls) // 2], worst(theirs)))
    try:
        sys.path.insert(0, str(ROOT / "scripts" / "peers"))
        import numba_blocks
    except ImportError as e:
        print(f"  (numba peer skipped: {e}; pip install -r scripts/requirements-peers.txt)")
    else:
        runs = [numba_blocks.run(model, p1, p2, threads) for _ in range(repeat)]
        walls = sorted(w for w, _ in runs)
        out.append(("numba", steps / walls[len(walls) // 2], worst(runs[-1][1])))
    return out


def host_cpu() -> str:
    """The CPU as /proc/cpuinfo names it (model name, family and model), and the cores."""
    fields: dict[str, str] = {}
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if not line.strip():
                    break
                key, _, value = line.partition(":")
                fields.setdefault(key.strip(), value.strip())
    except OSError:
        pass
    name = fields.get("model name", "unknown CPU")
    flags = fields.get("flags", "").split()
    isa = "AVX-512" if "avx512f" in flags else "AVX2 + FMA" if "avx2" in flags and "fma" in flags else "no AVX2"
    return (f"{name} (family {fields.get('cpu family', '?')} model {fields.get('model', '?')}), "
            f"{isa}, {os.cpu_count()} cores")


def kernel_of(results: str) -> str:
    """The back end a run used, from its results footer's summary ("?" if absent)."""
    meta = pq.read_metadata(results).metadata or {}
    summary = meta.get(b"quarter_sweep.summary")
    return json.loads(summary).get("backend", "?") if summary else "?"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sweep", default=str(ROOT / "target" / "release" / "sweep"), help="the sweep binary")
    ap.add_argument("--threads", default="0", help="threads for sweep (0 = all cores)")
    ap.add_argument("--models", nargs="*", default=SEED_MODELS, help=f"any of {' '.join(MODELS)}")
    ap.add_argument("--numpy-cars", type=int, default=4096, help="cars for the numpy run (a prefix of the grid)")
    ap.add_argument("--repeat", type=int, default=11, help="sweep runs per model; the median is reported")
    ap.add_argument("--peers", action="store_true",
                    help="also run the C and numba peers (scripts/peers/) for linear_passive and air_skyhook")
    ap.add_argument("--peer-repeat", type=int, default=5, help="runs of each peer; the median is reported")
    args = ap.parse_args()
    peer_threads = int(args.threads) or os.cpu_count() or 1
    peer_dir = tempfile.TemporaryDirectory()
    c_peer = Path(peer_dir.name) / "quarter_car"
    c_peer = c_peer if args.peers and build_c_peer(c_peer) else None
    print(f"host: {host_cpu()}; sweep threads: {args.threads} (0 = all cores)")
    print(f"{'model':<16}{'sweep car-steps/s':>20}{'(min-max)':>22}{'numpy car-steps/s':>20}{'ratio':>8}{'max rel diff':>14}  kernel")
    for model in args.models:
        spec, fixed = workload(model)
        walls = []
        for _ in range(max(1, args.repeat)):
            with tempfile.TemporaryDirectory() as tmp:
                out = os.path.join(tmp, "out")
                t0 = time.perf_counter()
                subprocess.run([args.sweep, "run", str(spec), "--out", out, "--threads", args.threads, "--quiet"], check=True)
                walls.append(time.perf_counter() - t0)
                df = pl.read_parquet(os.path.join(out, "results.parquet"))
                kernel = kernel_of(os.path.join(out, "results.parquet"))
        n_steps, dt, warm = 10_000, 1e-3, 1000
        rates = sorted(df.height * n_steps / w for w in walls)
        ours = rates[len(rates) // 2]
        spread = f"({rates[0]:.2e}-{rates[-1]:.2e})"
        sub = df.head(args.numpy_cars)
        t0 = time.perf_counter()
        theirs = simulate(model, {**fixed, **params_from_results(sub)}, n_steps, dt, warm, 0.02, 1.5)
        np_wall = time.perf_counter() - t0
        worst = compare(sub, theirs, 1e-9)
        numpy_rate = sub.height * n_steps / np_wall
        print(f"{model:<16}{ours:>20.3e}{spread:>22}{numpy_rate:>20.3e}{ours / numpy_rate:>8.1f}{worst:>14.1e}  {kernel}")
        if args.peers and model in PEER_PARAMS:
            for peer, rate, diff in peer_rates(model, df, peer_threads, max(1, args.peer_repeat), c_peer):
                if diff > 1e-9:
                    raise AssertionError(f"the {peer} peer and sweep disagree on {model}: {diff:.3e}")
                print(f"  {peer + ' peer, ' + str(peer_threads) + ' threads':<24}{rate:>12.3e} car-steps/s;"
                      f" sweep / {peer} = {ours / rate:.2f} (max rel diff {diff:.1e})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
