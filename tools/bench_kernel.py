"""Benchmark of the wear kernel and of the sinusoid growth rate G.

Baseline, run in the same process: a plain-numpy implementation of the same passage
(contact mechanics from :mod:`evolve.contact2d`, per step vectorised over the slip zone,
wear density integrated over each cell by 8-point Gauss-Legendre quadrature in the
cell overlap and over the step by the midpoint rule, deposited with ``np.add.at``). Its
total wear is compared with the kernel's, to show the two compute the same passage.

Reported: kernel ns per wheel step (open 3 m section, dx = dl = 0.25 mm, as in the
evolution engine) and us per G (sinusoid driver, one call and batched over many
(lambda, F_d, phi_d)), with the ratio to the baseline, and the estimated cost of the linear
model's G evaluations per case (2000 frequencies x 4 wheels x 4 positions x 2 speeds).

Usage: ``python tools/bench_kernel.py``
"""

from __future__ import annotations

import os
import platform
import time
from pathlib import Path

import numba
import numpy as np

from evolve import contact2d as c2
from evolve.case import load_case
from evolve.wear import growth_rates, kernel, passage_wear, sinusoid_passage

ROOT = Path(__file__).resolve().parents[1]
GL_X, GL_W = np.polynomial.legendre.leggauss(8)


def numpy_passage(contact, wheel_radius, r, x0, dx, xw, force, periodic=False):
    """Plain-numpy wear of one passage (baseline; memo/memo variant only)."""
    n = r.size
    dl = xw[1] - xw[0]
    centres = x0 + (np.arange(n) + 0.5) * dx
    if periodic:
        curv = (np.roll(r, 1) - 2 * r + np.roll(r, -1)) / dx ** 2
        kr = np.interp(xw, np.r_[centres, centres[-1] + dx],
                       np.r_[curv, curv[0]], period=n * dx)
    else:
        curv = (r[:-2] - 2 * r[1:-1] + r[2:]) / dx ** 2
        kr = np.interp(xw, centres[1:-1], curv)
    kappa = 1 / wheel_radius + kr
    if periodic:
        df = (np.roll(force, -1) - np.roll(force, 1)) / (2 * dl)
        dk = (np.roll(kappa, -1) - np.roll(kappa, 1)) / (2 * dl)
    else:
        df = np.gradient(force, dl, edge_order=1)
        dk = np.gradient(kappa, dl, edge_order=1)
    ep = contact.plane_strain_modulus
    out = np.zeros(n)
    for k in range(xw.size):
        f = force[k]
        a = c2.half_length(f, kappa[k], contact.half_width, ep)
        xb = c2.slip_boundary(a, c2.stick_half_width(f, contact.traction, contact.friction),
                              "memo")
        j0 = int(np.floor((xw[k] - a - x0) / dx))
        j1 = int(np.floor((xw[k] + xb - x0) / dx))
        js = np.arange(j0, j1 + 1)
        lo = np.maximum(x0 + js * dx - xw[k], -a)
        hi = np.minimum(x0 + (js + 1) * dx - xw[k], xb)
        x = 0.5 * (lo + hi)[:, None] + 0.5 * (hi - lo)[:, None] * GL_X[None, :]
        d = c2.wear_density(x, 1.0, f, df[k], kappa[k], dk[k], contact.traction,
                            contact.friction, contact.half_width, ep,
                            contact.wear_coefficient, contact.rail_density, "memo", "memo")
        dep = dl / dx * 0.5 * (hi - lo) * (d @ GL_W)
        idx = js % n if periodic else js
        ok = slice(None) if periodic else (idx >= 0) & (idx < n)
        np.add.at(out, idx[ok], dep[ok])
    return out


def best(fn, repeat=5):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def main() -> int:
    case = load_case(ROOT / "cases" / "class87-medium.toml")
    c, rw = case.contact, case.vehicle.wheel_radius
    print(f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, "
          f"os.cpu_count() = {os.cpu_count()}, numba {numba.__version__} "
          f"({numba.get_num_threads()} threads), numpy {np.__version__}")

    # -- open passage: 3 m section, dx = dl = 0.25 mm -----------------------------------
    rng = np.random.default_rng(1)
    dx = 0.25e-3
    n = int(3.0 / dx)
    x = (np.arange(n) + 0.5) * dx
    r = sum(rng.uniform(1, 5) * 1e-6 * np.sin(2 * np.pi * x / lam + rng.uniform(0, 6))
            for lam in (0.03, 0.045, 0.07, 0.11))
    xw = np.arange(0.02, 2.98, dx)
    force = 1e5 + 2e4 * np.sin(2 * np.pi * xw / 0.04)
    passage_wear(c, rw, r, 0.0, dx, xw[:10], force[:10])             # compile
    out = np.zeros(n)
    counts = np.zeros(kernel.N_COUNTS, dtype=np.int64)
    args = (r, 0.0, dx, False, xw, force, dx, c.traction, c.friction,
            c.plane_strain_modulus, c.half_width, rw, c.wear_coefficient / c.rail_density,
            0, 0, out, counts)
    t_kernel = best(lambda: kernel.deposit_passage(*args))
    sub = slice(0, 2000)
    t_numpy = best(lambda: numpy_passage(c, rw, r, 0.0, dx, xw[sub], force[sub]), repeat=2)
    ns_kernel = t_kernel / xw.size * 1e9
    ns_numpy = t_numpy / 2000 * 1e9
    w_kernel = passage_wear(c, rw, r, 0.0, dx, xw[sub], force[sub]).wear
    w_numpy = numpy_passage(c, rw, r, 0.0, dx, xw[sub], force[sub])
    print(f"open passage, {xw.size} steps, {n} cells (dx = dl = 0.25 mm), one thread:")
    print(f"  kernel        {ns_kernel:9.0f} ns/step  ({t_kernel * 1e3:.2f} ms per wheel passage)")
    print(f"  numpy baseline{ns_numpy:9.0f} ns/step  -> kernel is {ns_numpy / ns_kernel:.0f}x faster")
    print(f"  total wear kernel / baseline - 1 = {w_kernel.sum() / w_numpy.sum() - 1:+.1e}")

    # -- sinusoid G --------------------------------------------------------------------
    ph = np.radians(135)
    sinusoid_passage(c, rw, 0.04, 1e-5, 1e5, 4e4, ph)
    t_single = best(lambda: sinusoid_passage(c, rw, 0.04, 1e-5, 1e5, 4e4, ph), repeat=20)
    s = sinusoid_passage(c, rw, 0.04, 1e-5, 1e5, 4e4, ph)
    lam = 0.04
    xc = (np.arange(s.cells_per_wavelength) + 0.5) * lam / s.cells_per_wavelength
    dl = lam / s.steps_per_wavelength
    xs = (np.arange(s.steps_per_wavelength) + 0.5) * dl
    fs = 1e5 + 4e4 * np.sin(2 * np.pi * xs / lam - ph)
    rs = 1e-5 * np.sin(2 * np.pi * xc / lam)
    t_np_g = best(lambda: numpy_passage(c, rw, rs, 0.0, lam / s.cells_per_wavelength, xs, fs,
                                        periodic=True), repeat=3)
    print(f"sinusoid G (lambda 40 mm, {s.steps_per_wavelength} steps, "
          f"{s.cells_per_wavelength} cells per wavelength):")
    print(f"  sinusoid_passage  {t_single * 1e6:8.1f} us per G (one call, Python wrapper)")
    print(f"  numpy baseline    {t_np_g * 1e6:8.1f} us per passage -> "
          f"{t_np_g / t_single:.0f}x")
    m = 20000
    wl = rng.uniform(0.0167, 0.5, m)        # 100-2000 Hz at 120-180 km/h
    fd = rng.uniform(0, 45e3, m)
    phi = rng.uniform(0, np.pi, m)
    growth_rates(c, rw, wl[:50], 1e-5, 1e5, fd[:50], phi[:50])
    t_batch = best(lambda: growth_rates(c, rw, wl, 1e-5, 1e5, fd, phi), repeat=3)
    per = t_batch / m
    n_case = 2000 * 4 * 4 * 2
    print(f"  growth_rates      {per * 1e6:8.1f} us per G (batch of {m}, "
          f"{numba.get_num_threads()} threads) -> {t_single / per:.1f}x the single call")
    print(f"  linear model per case ({n_case} G): {per * n_case:.2f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
