"""The micro-slip wear kernel: one wheel passage over a rail profile (numba).

:func:`deposit_passage` adds the wear depth of one wheel passage to an array of rail
cells. It evaluates the contact mechanics of :mod:`evolve.contact2d` (memo section 3) at
each wheel step and deposits the wear density conservatively: the density is integrated
analytically over each cell's overlap with the slip zone, so the sum of the deposits times
the cell size equals the integral of the density over the slip zone and the path, and the
result does not depend on how the step size compares with the cell size.

Grid and stencils
-----------------
* Cell ``j`` covers ``[x0 + j dx, x0 + (j+1) dx]``; ``r[j]`` is the profile (m, positive
  downwards) at its centre and ``out[j]`` the mean wear depth (m) over the cell.
* Rail curvature ``1/R_r = d2r/dX2``: the 3-point second difference at the cell centres,
  linearly interpolated to the contact point (a patch-averaged profile may be passed
  instead of the raw profile). ``periodic=True`` wraps the stencil and the deposition;
  otherwise the stencil is clamped to the first/last interior centre and wear falling
  outside the grid is dropped.
* Path: contact points ``xw[k]`` at a uniform step ``dl``; ``dF/dl`` and ``d(1/R)/dl`` by
  central differences (one-sided at the ends of an open path, wrapped on a periodic one).

Wear density
------------
Per unit wheel travel, at patch point ``x`` of the slip zone ``[-a, x_b]``:
``(K/rho) mu p |s| / V = (K/rho) mu/(pi a b) |f(x)|`` with
``f = xi F sqrt(1 - x^2/a^2) + A0 + A1 x + A2 x^2``,
``A0 = sigma c0 F F'``, ``A1 = -c0 g F kappa``, ``A2 = -sigma c0 (g/2)(F' kappa + F kappa')``,
``c0 = 8 mu/(pi^2 b E')``, ``g = pi b E'/4``, ``kappa = 1/R``, ``sigma = +1`` (``memo``
transient slip) or ``-1`` (``kinematic``); see :func:`evolve.contact2d.slip_velocity`.
``V`` cancels: the quasi-static wear per unit travel does not depend on the speed.
If ``f`` changes sign inside the slip zone (reversed slip, possible with a large transient
term) its roots are located (16 samples, then bisection) and ``|f|`` is integrated piece by
piece; the step is counted in ``COUNT_SLIP_REVERSAL``.

Edge regimes (each counted per wheel step, never NaN)
-----------------------------------------------------
* ``F <= 0`` (loss of contact): no wear (``COUNT_CONTACT_LOSS``).
* ``1/R <= 0`` (the rail dip is more concave than the wheel: the wheel bridges it, no
  Hertzian patch): no wear at the step (``COUNT_NEGATIVE_CURVATURE``).
* Patch longer than the local wavelength allows: the rail curvature at the patch ends
  ``X_w +- a`` differs by more than ``1/R`` (the profile is not parabolic over the patch):
  counted in ``COUNT_LONG_PATCH``, computed with the contact-point curvature.
* ``Q >= mu F`` (transient full sliding): the whole patch slides (``x_b = a`` for every
  slip-boundary variant), ``a' = 0`` and the creep is Carter's value at the onset of full
  sliding, ``xi = mu a/R`` (continuous with eq. 11); ``COUNT_FULL_SLIDING``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

#: Indices of the counts array filled by :func:`deposit_passage`.
COUNT_STEPS = 0
COUNT_FULL_SLIDING = 1
COUNT_CONTACT_LOSS = 2
COUNT_NEGATIVE_CURVATURE = 3
COUNT_LONG_PATCH = 4
COUNT_SLIP_REVERSAL = 5
N_COUNTS = 6

_N_SAMPLES = 16      # sign samples of f over the slip zone (reversed-slip detection)
_N_BISECT = 52       # bisection steps for a root of f (to round-off)


@njit(cache=True)
def profile_curvature(r, x0, dx, periodic, x):
    """``d2r/dX2`` (1/m) at ``x``: centre second differences, linearly interpolated."""
    n = r.shape[0]
    u = (x - x0) / dx - 0.5
    j = math.floor(u)
    t = u - j
    if periodic:
        j0 = j % n
        j1 = (j + 1) % n
        c0 = (r[(j0 - 1) % n] - 2.0 * r[j0] + r[(j0 + 1) % n])
        c1 = (r[(j1 - 1) % n] - 2.0 * r[j1] + r[(j1 + 1) % n])
    else:
        if j < 1:
            j, t = 1, 0.0
        elif j > n - 2:
            j, t = n - 2, 0.0
        c0 = r[j - 1] - 2.0 * r[j] + r[j + 1]
        if j + 1 <= n - 2:
            c1 = r[j] - 2.0 * r[j + 1] + r[j + 2]
        else:
            c1 = c0
    return ((1.0 - t) * c0 + t * c1) / (dx * dx)


@njit(cache=True, inline="always")
def _f(x, a, xif, a0, a1, a2):
    """``f(x) = xi F sqrt(1 - x^2/a^2) + A0 + A1 x + A2 x^2`` (N), ``|x| <= a``."""
    q = 1.0 - (x / a) ** 2
    if q < 0.0:
        q = 0.0
    return xif * math.sqrt(q) + a0 + x * (a1 + x * a2)


@njit(cache=True, inline="always")
def _antiderivative(x, a, xif, a0, a1, a2):
    """``int_0^x f`` (N m) with ``int sqrt(1 - s^2/a^2) ds = (x sqrt(..) + a asin(x/a))/2``."""
    t = x / a
    if t > 1.0:
        t = 1.0
    elif t < -1.0:
        t = -1.0
    ell = 0.5 * a * (t * math.sqrt(1.0 - t * t) + math.asin(t))
    return xif * ell + x * (a0 + x * (0.5 * a1 + x * (a2 / 3.0)))


@njit(cache=True)
def _deposit_interval(lo, hi, sign, xw, a, xif, a0, a1, a2, scale, x0, dx, periodic, out):
    """Add ``sign * scale * int f`` over patch interval [lo, hi] to the cells it overlaps."""
    n = out.shape[0]
    if hi <= lo:
        return
    j = math.floor((xw + lo - x0) / dx)
    p_prev = _antiderivative(lo, a, xif, a0, a1, a2)
    while True:
        edge = x0 + (j + 1) * dx - xw      # right edge of cell j in patch coordinates
        last = edge >= hi
        xr = hi if last else edge
        p_next = _antiderivative(xr, a, xif, a0, a1, a2)
        if periodic:
            out[j % n] += sign * scale * (p_next - p_prev)
        elif 0 <= j < n:
            out[j] += sign * scale * (p_next - p_prev)
        p_prev = p_next
        if last:
            break
        j += 1


@njit(cache=True)
def _step_wear(xw, force, dforce, kappa, dkappa, kr_lead, kr_trail, dl, traction, friction,
               e_prime, half_width, wear_factor, slip_code, transient_code,
               x0, dx, periodic, out, counts):
    """One wheel step: contact state, edge regimes, deposition of ``dl * density``."""
    counts[COUNT_STEPS] += 1
    if not force > 0.0:
        counts[COUNT_CONTACT_LOSS] += 1
        return
    if not kappa > 0.0:
        counts[COUNT_NEGATIVE_CURVATURE] += 1
        return
    g = 0.25 * math.pi * half_width * e_prime
    a = math.sqrt(force / (g * kappa))                    # eq. 7
    if abs(kr_lead - kr_trail) > kappa:
        counts[COUNT_LONG_PATCH] += 1
    if traction >= friction * force:                      # transient full sliding
        counts[COUNT_FULL_SLIDING] += 1
        ratio = 0.0
        xb = a
    else:
        ratio = math.sqrt(1.0 - traction / (friction * force))   # a'/a (Carter)
        if slip_code == 0:
            xb = -a * ratio                               # eq. 17 as printed
        elif slip_code == 1:
            xb = a * (1.0 - 2.0 * ratio)                  # Carter
        else:
            c2 = (0.5 * math.pi * (1.0 - ratio)) ** 2     # elastic foundation
            xb = a * (c2 - 1.0) / (c2 + 1.0)
    xi = friction * a * kappa * (1.0 - ratio)             # eq. 11
    lo = -a
    hi = xb
    if not hi > lo:
        return
    sigma = 1.0 if transient_code == 0 else -1.0
    c0 = 8.0 * friction / (math.pi * math.pi * half_width * e_prime)
    xif = xi * force
    a0 = sigma * c0 * force * dforce
    a1 = -c0 * g * force * kappa
    a2 = -sigma * c0 * 0.5 * g * (dforce * kappa + force * dkappa)
    # depth per cell = dl/dx * (K/rho) mu/(pi a b) * int |f| dx
    scale = wear_factor * friction / (math.pi * a * half_width) * dl / dx
    # sign pieces of f over [lo, hi]
    h = (hi - lo) / _N_SAMPLES
    start = lo
    f_prev = _f(lo, a, xif, a0, a1, a2)
    sgn = 1.0 if f_prev >= 0.0 else -1.0
    reversed_slip = False
    for i in range(1, _N_SAMPLES + 1):
        xr = hi if i == _N_SAMPLES else lo + i * h
        f_r = _f(xr, a, xif, a0, a1, a2)
        s_r = 1.0 if f_r >= 0.0 else -1.0
        if s_r != sgn:
            # bisection for the root in [xl, xr]
            xl = lo + (i - 1) * h
            fl = f_prev
            xh = xr
            for _ in range(_N_BISECT):
                xm = 0.5 * (xl + xh)
                fm = _f(xm, a, xif, a0, a1, a2)
                if (fm >= 0.0) == (fl >= 0.0):
                    xl, fl = xm, fm
                else:
                    xh = xm
            root = 0.5 * (xl + xh)
            _deposit_interval(start, root, sgn, xw, a, xif, a0, a1, a2, scale, x0, dx,
                              periodic, out)
            start = root
            sgn = s_r
            reversed_slip = True
        f_prev = f_r
    _deposit_interval(start, hi, sgn, xw, a, xif, a0, a1, a2, scale, x0, dx, periodic, out)
    if reversed_slip:
        counts[COUNT_SLIP_REVERSAL] += 1


@njit(cache=True)
def deposit_passage(r, x0, dx, periodic, xw, force, dl, traction, friction, e_prime,
                    half_width, wheel_radius, wear_factor, slip_code, transient_code,
                    out, counts):
    """Add the wear depth of one wheel passage to ``out`` (allocation-free).

    Parameters
    ----------
    r : float64[n]
        Rail profile at the cell centres (m, positive downwards), cell ``j`` spanning
        ``[x0 + j dx, x0 + (j+1) dx]``.
    x0, dx : float
        Grid origin and cell size (m).
    periodic : bool
        Wrap the profile stencil, the path differences and the deposition (the path must
        then cover exactly one period ``n dx`` in ``len(xw)`` steps).
    xw : float64[m]
        Contact points (m) at the uniform step ``dl`` (m), increasing.
    force : float64[m]
        Normal force F (N) at the contact points.
    traction, friction : float
        Q (N) and mu (1).
    e_prime, half_width, wheel_radius : float
        E' (Pa), b (m), R_w (m).
    wear_factor : float
        K / rho (m^3 kg^-1 kg/(N m) = m^2/N).
    slip_code, transient_code : int
        Index in :data:`evolve.contact2d.SLIP_BOUNDARIES` / ``TRANSIENT_SLIPS``.
    out : float64[n]
        Wear depth (m) per cell, incremented in place.
    counts : int64[N_COUNTS]
        Step counters, incremented in place (``COUNT_*`` indices).
    """
    m = xw.shape[0]
    kw = 1.0 / wheel_radius
    kr_prev = profile_curvature(r, x0, dx, periodic, xw[0] - dl)
    kr = profile_curvature(r, x0, dx, periodic, xw[0])
    for k in range(m):
        if k + 1 < m:
            kr_next = profile_curvature(r, x0, dx, periodic, xw[k + 1])
        else:
            kr_next = profile_curvature(r, x0, dx, periodic, xw[k] + dl)
        if periodic:
            f_lo = force[(k - 1) % m]
            f_hi = force[(k + 1) % m]
            dforce = (f_hi - f_lo) / (2.0 * dl)
            dkappa = (kr_next - kr_prev) / (2.0 * dl)
        elif m < 2:
            dforce = 0.0
            dkappa = 0.0
        elif k == 0:
            dforce = (force[1] - force[0]) / dl
            dkappa = (kr_next - kr) / dl
        elif k == m - 1:
            dforce = (force[m - 1] - force[m - 2]) / dl
            dkappa = (kr - kr_prev) / dl
        else:
            dforce = (force[k + 1] - force[k - 1]) / (2.0 * dl)
            dkappa = (kr_next - kr_prev) / (2.0 * dl)
        kappa = kw + kr
        f = force[k]
        if f > 0.0 and kappa > 0.0:
            a = math.sqrt(f / (0.25 * math.pi * half_width * e_prime * kappa))
            kr_lead = profile_curvature(r, x0, dx, periodic, xw[k] + a)
            kr_trail = profile_curvature(r, x0, dx, periodic, xw[k] - a)
        else:
            kr_lead = 0.0
            kr_trail = 0.0
        _step_wear(xw[k], f, dforce, kappa, dkappa, kr_lead, kr_trail, dl, traction,
                   friction, e_prime, half_width, wear_factor, slip_code, transient_code,
                   x0, dx, periodic, out, counts)
        kr_prev = kr
        kr = kr_next
