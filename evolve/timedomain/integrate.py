"""Time stepping of the wheels on the modal track (numba).

Per step ``t_k -> t_{k+1} = t_k + dt``:

* Track, exact in each complex mode for a generalised force ``g(t) = phi_m(x_w(t)) F(t)``
  that is linear over the step (first-order hold, :func:`.model.first_order_hold`):
  ``eta_{k+1} = E eta_k + Gamma0 g_k + Gamma1 g_{k+1}``; no stability limit.
* Wheels: rigid masses with a constant downward static load ``P``; exact for a force linear
  over the step: ``v_{k+1} = v_k + dt (2P - F_k - F_{k+1}) / (2m)``,
  ``u_{k+1} = u_k + dt v_k + dt^2 (3P - 2F_k - F_{k+1}) / (6m)``.
* Contact: ``delta_i = u_W,i - u_R(x_i) - r_i`` is affine in the unknown forces
  ``F_{k+1}``: ``delta = d - A F`` with ``A = diag(dt^2/(6m)) + G``, ``G_ij = sum_m w_m
  Re(phi_m(x_i) Gamma1_m phi_m(x_j)) + residual(x_i) delta_ij``. The Hertz law
  ``F_i = C_H max(delta_i, 0)^1.5`` is solved per step: Gauss-Seidel over the wheels
  (the coupling ``G_ij``, ``i != j``, is tiny over one step), each wheel by Newton on
  ``h(delta) = delta + a C_H delta^1.5 - d'``, convex and increasing, so Newton converges
  from any start; ``d' <= 0`` gives ``F = 0`` exactly (loss of contact, counted).

The residual flexibility between different wheels (truncated rail modes, >= 3 m apart) is
neglected; :mod:`.checks` verifies it is small.

Mode shapes come from :class:`.model.ModalGrid` by 4-point (cubic Lagrange) interpolation.

``fastmath=True`` (the interpolation and the time loop, not the contact solve): it lets
LLVM reassociate the sums over modes, which then vectorise (the inner loops of pass 1 and
2 are such sums over hundreds of modes); the results differ from strict IEEE order by
round-off only, and are still bit-identical between runs on one machine, which the
resume guarantee needs. Its other assumptions (no NaN or infinity) are safe here because
the caller checks every output for finiteness after the loop (a non-finite value is a
NumericsError), and the contact solve, whose convergence tests must see exact
comparisons, is compiled without it.
"""

from __future__ import annotations

import numba as nb
import numpy as np


@nb.njit(cache=True, fastmath=True)
def _lagrange4(x, x0, h, n):
    """Index of the first of 4 grid points around *x* and the 4 weights."""
    s = (x - x0) / h
    j = int(np.floor(s)) - 1
    if j < 0:
        j = 0
    if j > n - 4:
        j = n - 4
    t = s - (j + 1)          # position relative to the 2nd point, 0 <= t <= 1 inside
    w0 = -t * (t - 1.0) * (t - 2.0) / 6.0
    w1 = (t + 1.0) * (t - 1.0) * (t - 2.0) / 2.0
    w2 = -(t + 1.0) * t * (t - 2.0) / 2.0
    w3 = (t + 1.0) * t * (t - 1.0) / 6.0
    return j, w0, w1, w2, w3


#: Gauss-Seidel sweeps over the wheels before a step's contact solve counts as failed
MAX_CONTACT_SWEEPS = 60


#: Newton iterations of one wheel's contact solve before it counts as not converged
MAX_NEWTON = 100


@nb.njit(cache=True)
def _solve_contact(d, A, chz, F, delta, nw, newton_fail):
    """Solve ``F_i = chz_i max(d_i - sum_j A_ij F_j, 0)^1.5`` in place; returns sweeps used
    (``MAX_CONTACT_SWEEPS`` when it did not converge). ``newton_fail[i]`` counts the
    Newton solves of wheel i that used all ``MAX_NEWTON`` iterations (the last iterate
    is kept)."""
    for sweep in range(1, MAX_CONTACT_SWEEPS):
        change = 0.0
        scale = 0.0
        for i in range(nw):
            dp = d[i]
            for j in range(nw):
                if j != i:
                    dp -= A[i, j] * F[j]
            a = A[i, i]
            c = chz[i]
            if dp <= 0.0:
                fi = 0.0
                delta[i] = dp
            else:
                x = delta[i]
                if not x > 0.0 or x > dp:
                    x = dp
                converged = False
                for it in range(MAX_NEWTON):
                    sq = np.sqrt(x)
                    hv = x + a * c * x * sq - dp
                    dx = hv / (1.0 + 1.5 * a * c * sq)
                    xn = x - dx
                    if xn <= 0.0:
                        xn = 0.5 * x
                    if abs(xn - x) <= 1e-15 + 1e-13 * xn:
                        x = xn
                        converged = True
                        break
                    x = xn
                if not converged:
                    newton_fail[i] += 1
                delta[i] = x
                fi = c * x * np.sqrt(x)
            change = max(change, abs(fi - F[i]))
            scale = max(scale, abs(fi))
            F[i] = fi
        if change <= 1e-12 * scale + 1e-9:
            return sweep
    return MAX_CONTACT_SWEEPS


@nb.njit(cache=True, fastmath=True)
def run(E_re, E_im, G1_re, G1_im, H_re, H_im,
        grid_re, grid_im, grid_res, grid_x0, grid_h,
        wheel_x0, speed, dt, n_steps, rough, mass, load, chz,
        eta_re, eta_im, u_w, v_w, force,
        out_force, out_uw, out_ur, out_delta, loss_steps, newton_fail):
    """Integrate steps 1..*n_steps*; the state arrays are updated in place.

    The modal state carried is the *predictor* ``eta^_{k+1} = E eta_k + Gamma0 g_k`` (the
    next state before the next forces are known), scaled by the mode weights ``w_m``
    (``eta~ = w eta``, so that ``u = Re sum phi_m eta~_m``). On entry it is ``eta^_1``;
    each step then adds ``Gamma1 g_{k+1}`` and propagates:
    ``eta^_{k+2} = E eta^_{k+1} + H g_{k+1}``, ``H = E Gamma1 + Gamma0``. *G1* and *H* must be
    passed multiplied by ``w_m``. Wheel i sits at ``wheel_x0[i] + speed * t`` (local model
    coordinate, m); ``rough[i, k]`` is the (filtered) roughness under it at step k (m).
    Outputs at steps 1..n_steps (column 0 is the caller's): contact force (N), wheel and
    rail displacement at the contact (m), compression (m); ``loss_steps[i]`` counts steps
    with ``F_i = 0``, ``newton_fail[i]`` the non-converged Newton solves of wheel i.
    Returns the largest number of Gauss-Seidel sweeps of the contact solve.
    """
    nm = E_re.size
    nw = wheel_x0.size
    ng = grid_re.shape[0]
    ph_re = np.zeros((nw, nm))
    ph_im = np.zeros((nw, nm))
    ps_re = np.zeros((nw, nm))
    ps_im = np.zeros((nw, nm))
    A = np.zeros((nw, nw))
    d = np.zeros(nw)
    upred = np.zeros(nw)
    delta = np.zeros(nw)
    fnew = np.zeros(nw)
    res = np.zeros(nw)
    max_sweeps = 0
    for i in range(nw):
        delta[i] = max(out_delta[i, 0], 0.0)

    for k in range(n_steps):
        t1 = (k + 1) * dt
        # pass 1, per wheel: shapes at the new position, predicted rail displacement,
        # one-step flexibility G (loops over modes innermost so that they vectorise)
        for i in range(nw):
            j, w0, w1, w2, w3 = _lagrange4(wheel_x0[i] + speed * t1, grid_x0, grid_h, ng)
            res[i] = (w0 * grid_res[j] + w1 * grid_res[j + 1] + w2 * grid_res[j + 2]
                      + w3 * grid_res[j + 3])
            acc = 0.0
            for m in range(nm):
                pr = (w0 * grid_re[j, m] + w1 * grid_re[j + 1, m]
                      + w2 * grid_re[j + 2, m] + w3 * grid_re[j + 3, m])
                pi = (w0 * grid_im[j, m] + w1 * grid_im[j + 1, m]
                      + w2 * grid_im[j + 2, m] + w3 * grid_im[j + 3, m])
                ph_re[i, m] = pr
                ph_im[i, m] = pi
                acc += pr * eta_re[m] - pi * eta_im[m]
                ps_re[i, m] = G1_re[m] * pr - G1_im[m] * pi
                ps_im[i, m] = G1_re[m] * pi + G1_im[m] * pr
            upred[i] = acc
            for jj in range(i + 1):
                acc = 0.0
                for m in range(nm):
                    acc += ph_re[jj, m] * ps_re[i, m] - ph_im[jj, m] * ps_im[i, m]
                A[i, jj] = acc
        for i in range(nw):
            for jj in range(i):
                A[jj, i] = A[i, jj]
            A[i, i] += res[i]
            a_w = dt * dt / (6.0 * mass[i])
            uw_pred = u_w[i] + dt * v_w[i] + dt * dt * (3.0 * load[i] - 2.0 * force[i]) / (6.0 * mass[i])
            d[i] = uw_pred - upred[i] - rough[i, k + 1]
            A[i, i] += a_w
            fnew[i] = force[i]
        sw = _solve_contact(d, A, chz, fnew, delta, nw, newton_fail)
        if sw > max_sweeps:
            max_sweeps = sw
        # pass 2: generalised force of the new forces; propagate the predictor one step
        for m in range(nm):
            gr = 0.0
            gi = 0.0
            for i in range(nw):
                gr += ph_re[i, m] * fnew[i]
                gi += ph_im[i, m] * fnew[i]
            er = eta_re[m]
            ei = eta_im[m]
            eta_re[m] = E_re[m] * er - E_im[m] * ei + H_re[m] * gr - H_im[m] * gi
            eta_im[m] = E_re[m] * ei + E_im[m] * er + H_re[m] * gi + H_im[m] * gr
        for i in range(nw):
            ur = upred[i]
            for jj in range(nw):
                ur += (A[i, jj] - (dt * dt / (6.0 * mass[i]) if jj == i else 0.0)) * fnew[jj]
            u_w[i] += dt * v_w[i] + dt * dt * (3.0 * load[i] - 2.0 * force[i] - fnew[i]) / (6.0 * mass[i])
            v_w[i] += dt * (2.0 * load[i] - force[i] - fnew[i]) / (2.0 * mass[i])
            force[i] = fnew[i]
            out_force[i, k + 1] = fnew[i]
            out_uw[i, k + 1] = u_w[i]
            out_ur[i, k + 1] = ur
            out_delta[i, k + 1] = u_w[i] - ur - rough[i, k + 1]
            if fnew[i] <= 0.0:
                loss_steps[i] += 1
    return max_sweeps
