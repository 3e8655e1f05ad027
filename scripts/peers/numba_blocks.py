"""The performance workload as a numba kernel: the peer a notebook user would write
(scripts/bench_numpy.py --peers runs it; needs `pip install -r scripts/requirements-peers.txt`).

The same physics and reductions as scripts/peers/quarter_car.c: cars in blocks of 32,
`prange` over blocks (fastmath, one thread per core), classic RK4, dt = 1 ms, 10,000
steps on z = 0.02 sin(2 pi 1.5 t), skyhook clipped and held for the step, the tire force
capped at the static load, and only the three seed RMS sums over t >= 1 s. Timed
in-process after a compiling call, so neither the JIT nor file I/O is counted.
"""
from __future__ import annotations

import math
import time

import numba
import numpy as np

BLOCK = 32
N_STEPS, WARMUP, DT, AMP, FREQ = 10_000, 1000, 1e-3, 0.02, 1.5
MS, MU, KU, G = 800.0, 50.0, 100000.0, 9.81
PA, V0, POLY_N, H0 = 0.1e6, 0.095, 1.381, 0.252
C_MIN, C_MAX, K_SKY_DESIGN = 0.0, 10000.0, 23390.0
A5, A4, A3, A2, A1, A0 = -531.0, -4.68, 10.6, -0.601, 0.00261, 0.0451  # seed eq. 5


def _make_kernel(air: bool):
    """The kernel of one spring, `air` a compile-time constant (a closure variable), so
    that the inner loop over a block's cars has no branch and LLVM vectorises it."""

    @numba.njit(inline="always", fastmath=True)
    def spring(k, p0, travel):
        if not air:
            return k * travel
        dh = -travel
        a = ((((A5 * dh + A4) * dh + A3) * dh + A2) * dh + A1) * dh + A0
        vol = (V0 - A0 * H0) + a * (H0 - dh)
        return (p0 - PA) * A0 - (p0 * (V0 / vol) ** POLY_N - PA) * a

    @numba.njit(inline="always", fastmath=True)
    def accel(c, k, p0, x, v, y, w, z):
        fsp = spring(k, p0, x - y)
        fd = c * (v - w)
        ft = min(KU * (y - z), (MS + MU) * G)
        return (-fsp - fd) * (1.0 / MS), (fsp + fd - ft) * (1.0 / MU), ft

    @numba.njit(inline="always", fastmath=True)
    def coefficient(c, sky, v, w):
        if not air:
            return c
        rel = v - w
        cmd = min(max(sky * v / rel, C_MIN), C_MAX)
        return cmd if v * rel > 0.0 else C_MIN

    @numba.njit(parallel=True, fastmath=True)
    def kernel(p1, p2, zh, out):
        n = p1.shape[0]
        blocks = (n + BLOCK - 1) // BLOCK
        h, s6 = 0.5 * DT, DT / 6.0
        for b in numba.prange(blocks):
            xs = np.zeros(BLOCK); vs = np.zeros(BLOCK); xu = np.zeros(BLOCK); vu = np.zeros(BLOCK)
            sa = np.zeros(BLOCK); sd = np.zeros(BLOCK); st = np.zeros(BLOCK)
            cc = np.empty(BLOCK); kk = np.empty(BLOCK); pp = np.empty(BLOCK); sky = np.empty(BLOCK)
            for i in range(BLOCK):
                j = min(b * BLOCK + i, n - 1)
                if air:
                    pp[i], sky[i], kk[i], cc[i] = p1[j], 2.0 * p2[j] * math.sqrt(K_SKY_DESIGN * MS), 0.0, C_MIN
                else:
                    cc[i], kk[i], pp[i], sky[i] = p1[j], p2[j], 0.0, 0.0
            for step in range(N_STEPS):
                z0, zm, z1 = zh[2 * step], zh[2 * step + 1], zh[2 * step + 2]
                weight = 1.0 if step >= WARMUP else 0.0
                for i in range(BLOCK):
                    x1, v1, y1, w1 = xs[i], vs[i], xu[i], vu[i]
                    c = coefficient(cc[i], sky[i], v1, w1)
                    a1, u1, ft = accel(c, kk[i], pp[i], x1, v1, y1, w1, z0)
                    sa[i] += weight * (a1 * a1)
                    sd[i] += weight * (x1 * x1)
                    st[i] += weight * (ft * ft)
                    x2, v2, y2, w2 = x1 + h * v1, v1 + h * a1, y1 + h * w1, w1 + h * u1
                    a2, u2, _ = accel(c, kk[i], pp[i], x2, v2, y2, w2, zm)
                    x3, v3, y3, w3 = x1 + h * v2, v1 + h * a2, y1 + h * w2, w1 + h * u2
                    a3, u3, _ = accel(c, kk[i], pp[i], x3, v3, y3, w3, zm)
                    x4, v4, y4, w4 = x1 + DT * v3, v1 + DT * a3, y1 + DT * w3, w1 + DT * u3
                    a4, u4, _ = accel(c, kk[i], pp[i], x4, v4, y4, w4, z1)
                    xs[i] = x1 + s6 * (v1 + 2.0 * v2 + 2.0 * v3 + v4)
                    xu[i] = y1 + s6 * (w1 + 2.0 * w2 + 2.0 * w3 + w4)
                    vs[i] = v1 + s6 * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
                    vu[i] = w1 + s6 * (u1 + 2.0 * u2 + 2.0 * u3 + u4)
            z0 = zh[2 * N_STEPS]
            m = N_STEPS + 1 - WARMUP
            for i in range(min(BLOCK, n - b * BLOCK)):
                c = coefficient(cc[i], sky[i], vs[i], vu[i])
                a1, _, ft = accel(c, kk[i], pp[i], xs[i], vs[i], xu[i], vu[i], z0)
                j = b * BLOCK + i
                out[j, 0] = math.sqrt((sa[i] + a1 * a1) / m)
                out[j, 1] = math.sqrt((sd[i] + xs[i] * xs[i]) / m)
                out[j, 2] = math.sqrt((st[i] + ft * ft) / m)

    return kernel


_KERNELS: dict[bool, object] = {}


def run(model: str, p1: np.ndarray, p2: np.ndarray, threads: int) -> tuple[float, np.ndarray]:
    """(wall seconds, RMS per car) of `model` ("linear_passive": p1 = damping, p2 = spring
    stiffness; "air_skyhook": p1 = P0, p2 = zeta_sky) on `threads` threads."""
    air = {"linear_passive": False, "air_skyhook": True}[model]
    zh = AMP * np.sin(2 * math.pi * FREQ * np.arange(2 * N_STEPS + 1) * (DT / 2))
    numba.set_num_threads(threads)
    if air not in _KERNELS:
        _KERNELS[air] = _make_kernel(air)
    kernel = _KERNELS[air]
    out = np.empty((len(p1), 3))
    kernel(p1[:1].copy(), p2[:1].copy(), zh, out[:1])  # compile
    t0 = time.perf_counter()
    kernel(np.ascontiguousarray(p1), np.ascontiguousarray(p2), zh, out)
    return time.perf_counter() - t0, out
