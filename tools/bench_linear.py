"""Benchmark: a full linear growth-rate run (``evolve linear``) for one case.

100-2000 Hz at 1 Hz, four wheel-1 positions x four wheels (30 400 growth rates). Times
:func:`evolve.linear.compute_linear_growth` (vectorised forces + the batched numba sinusoid
driver) against a baseline in the same process: the same growth rates one at a time through
:func:`evolve.wear.sinusoid.sinusoid_passage`, on every K-th item (``--baseline-stride``) and
scaled up; the two results are compared on those items.

Usage: ``python tools/bench_linear.py [CASE] [--repeat N] [--baseline-stride K]``
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from pathlib import Path

import numpy as np

from evolve.case import load_case
from evolve.linear import compute_linear_growth
from evolve.wear.sinusoid import sinusoid_passage

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("case", nargs="?", default=str(ROOT / "cases" / "class87-soft.toml"))
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--baseline-stride", type=int, default=50)
    args = ap.parse_args()
    case = load_case(args.case)
    compute_linear_growth(case)  # numba compile / cache load, not timed
    times = []
    for _ in range(args.repeat):
        t = time.perf_counter()
        res = compute_linear_growth(case)
        times.append(time.perf_counter() - t)
    best = min(times)
    n = res.growth.size
    flat = [a.ravel() for a in (np.broadcast_to(res.wavelength, res.growth.shape),
                                res.force_amplitude, np.deg2rad(res.phase_lag_deg),
                                np.broadcast_to(np.asarray(case.vehicle.static_load)[None, :, None],
                                                res.growth.shape))]
    idx = np.arange(0, n, args.baseline_stride)
    t = time.perf_counter()
    base = np.array([sinusoid_passage(case.contact, case.vehicle.wheel_radius, flat[0][i],
                                      case.analysis.roughness_amplitude, flat[3][i], flat[1][i],
                                      flat[2][i]).growth_rate for i in idx])
    t_base = (time.perf_counter() - t) * n / idx.size
    err = np.max(np.abs(base - res.growth.ravel()[idx]))
    print(f"machine: {platform.system()} {platform.machine()}, {platform.processor() or '?'}, "
          f"os.cpu_count()={os.cpu_count()}, NUMBA_NUM_THREADS={os.environ.get('NUMBA_NUM_THREADS', 'default')}")
    print(f"case {case.name}: {n} growth rates ({res.frequency.size} frequencies x "
          f"{res.growth.shape[0]} positions x {res.growth.shape[1]} wheels)")
    print(f"compute_linear_growth: best {best:.2f} s of {args.repeat} (target < 5 s)")
    print(f"baseline (one sinusoid_passage per item, every {args.baseline_stride}th, scaled): "
          f"{t_base:.1f} s -> speed-up x{t_base / best:.1f}; max |dG| {err:.1e}")


if __name__ == "__main__":
    main()
