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

Per step, one pass over the modes (:func:`_modal_pass4` for up to 4 wheels,
:func:`_modal_pass` for more): it propagates the modal state with the step's new forces
and, in the same pass, interpolates the next step's shapes and accumulates that step's
predicted rail displacements and one-step flexibilities ``G_ij`` (each wheel pair once),
so that the 4 table rows per wheel and the modal vectors are read once per step. Against
the floor of this work on one core (counted flops and bytes, measured FMA rate and table
bandwidth, and a micro-kernel streaming the same arrays): ``tools/bench_modal_floor.py``.

``fastmath=True`` (the interpolation and the time loop, not the contact solve): it lets
LLVM reassociate the sums over modes, which then vectorise (the loops of the modal pass
are such sums over hundreds of modes); the results differ from strict IEEE order by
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


#: modes per block of the modal pass: the table rows a block reads are still in L1 when
#: the block's second loop reads them again (4 wheels: 16 rows, 32 kB at 128 modes)
BLOCK = 128


@nb.njit(cache=True, fastmath=True)
def _modal_pass(propagate, shapes, E_re, E_im, G1_re, G1_im, H_re, H_im, grid_re, grid_im,
                rows, wts, fnew, eta_re, eta_im, ph_re, ph_im, ps_re, ps_im, g_re, g_im,
                upred, G):
    """One pass over the modes in blocks of :data:`BLOCK`.

    *propagate*: ``eta <- E eta + H g``, ``g = sum_i ph_i fnew_i`` with the shapes *ph* of
    the current step. *shapes*: then the shapes of the next step (wheel i: grid rows
    ``rows[i] .. rows[i] + 3`` with weights ``wts[i]``) overwrite *ph*, and the next step's
    ``upred_i = Re sum_m ph_im eta_m`` and lower triangle ``G_ij = Re sum_m ph_im G1_m ph_jm``
    (``j <= i``) are accumulated (both zeroed first). Fusing the halves of consecutive
    steps reads the modal vectors and shapes once per step instead of twice, and keeps a
    block's intermediates in L1. *ps*, *g* are scratch of ``nm`` modes.

    Mode indices are unsigned: with a signed index from ``range(m0, m1)`` numba keeps the
    negative-index wraparound in the loop, which stops LLVM from vectorising it.
    """
    nm = E_re.size
    nw = rows.size
    if shapes:
        for i in range(nw):
            upred[i] = 0.0
            for jj in range(nw):
                G[i, jj] = 0.0
    for m0 in range(0, nm, BLOCK):
        m1 = min(m0 + BLOCK, nm)
        if propagate:
            for mm in range(m0, m1):
                m = nb.uint64(mm)
                g_re[m] = 0.0
                g_im[m] = 0.0
            for i in range(nw):
                f = fnew[i]
                for mm in range(m0, m1):
                    m = nb.uint64(mm)
                    g_re[m] += ph_re[i, m] * f
                    g_im[m] += ph_im[i, m] * f
            for mm in range(m0, m1):
                m = nb.uint64(mm)
                er = eta_re[m]
                ei = eta_im[m]
                gr = g_re[m]
                gi = g_im[m]
                eta_re[m] = E_re[m] * er - E_im[m] * ei + H_re[m] * gr - H_im[m] * gi
                eta_im[m] = E_re[m] * ei + E_im[m] * er + H_re[m] * gi + H_im[m] * gr
        if shapes:
            for i in range(nw):
                j = rows[i]
                w0 = wts[i, 0]
                w1 = wts[i, 1]
                w2 = wts[i, 2]
                w3 = wts[i, 3]
                acc = 0.0
                for mm in range(m0, m1):
                    m = nb.uint64(mm)
                    pr = (w0 * grid_re[j, m] + w1 * grid_re[j + 1, m]
                          + w2 * grid_re[j + 2, m] + w3 * grid_re[j + 3, m])
                    pi = (w0 * grid_im[j, m] + w1 * grid_im[j + 1, m]
                          + w2 * grid_im[j + 2, m] + w3 * grid_im[j + 3, m])
                    ph_re[i, m] = pr
                    ph_im[i, m] = pi
                    acc += pr * eta_re[m] - pi * eta_im[m]
                    ps_re[i, m] = G1_re[m] * pr - G1_im[m] * pi
                    ps_im[i, m] = G1_re[m] * pi + G1_im[m] * pr
                upred[i] += acc
                for jj in range(i + 1):
                    acc = 0.0
                    for mm in range(m0, m1):
                        m = nb.uint64(mm)
                        acc += ph_re[jj, m] * ps_re[i, m] - ph_im[jj, m] * ps_im[i, m]
                    G[i, jj] += acc


@nb.njit(cache=True, fastmath=True)
def _modal_pass4(propagate, E_re, E_im, G1_re, G1_im, H_re, H_im, grid_re, grid_im, rows,
                 wts, rows_g, cof_g, eta_re, eta_im, upred, G):
    """:func:`_modal_pass` with shapes, for up to 4 wheels.

    Wheels padded to 4 (*rows*, *wts*, *rows_g*, *cof_g*, *upred*, *G* sized 4; a padded
    wheel has weights 0, so its terms are 0). *propagate*: ``eta <- E eta + H g`` with
    ``g = sum_i sum_q cof_g[i, q] grid[rows_g[i] + q]``, ``cof_g[i, q] = F_i w_iq`` the new
    forces times the current step's weights: the current shapes are interpolated again
    from their rows instead of being stored and reloaded: LLVM vectorised neither a loop
    that stored the shapes (rows of one 2-D array) nor the propagation and the shapes in
    one loop ("too many memory checks needed" for the state's stores against both row
    sets), so they are two loops per block, the second reading the rows from L1. With the
    wheel count fixed, the shapes loop holds all a mode contributes in registers: the 4
    shapes, the 10 flexibility pairs ``G_ij`` (``j <= i``) and the 4 displacements; it
    stores nothing.
    """
    nm = E_re.size
    j0 = rows[0]
    j1 = rows[1]
    j2 = rows[2]
    j3 = rows[3]
    a0, a1, a2, a3 = wts[0, 0], wts[0, 1], wts[0, 2], wts[0, 3]
    b0, b1, b2, b3 = wts[1, 0], wts[1, 1], wts[1, 2], wts[1, 3]
    c0, c1, c2, c3 = wts[2, 0], wts[2, 1], wts[2, 2], wts[2, 3]
    d0, d1, d2, d3 = wts[3, 0], wts[3, 1], wts[3, 2], wts[3, 3]
    k0 = rows_g[0]
    k1 = rows_g[1]
    k2 = rows_g[2]
    k3 = rows_g[3]
    e0, e1, e2, e3 = cof_g[0, 0], cof_g[0, 1], cof_g[0, 2], cof_g[0, 3]
    f0, f1, f2, f3 = cof_g[1, 0], cof_g[1, 1], cof_g[1, 2], cof_g[1, 3]
    g0, g1, g2, g3 = cof_g[2, 0], cof_g[2, 1], cof_g[2, 2], cof_g[2, 3]
    h0, h1, h2, h3 = cof_g[3, 0], cof_g[3, 1], cof_g[3, 2], cof_g[3, 3]
    u0 = 0.0
    u1 = 0.0
    u2 = 0.0
    u3 = 0.0
    q00 = 0.0
    q10 = 0.0
    q11 = 0.0
    q20 = 0.0
    q21 = 0.0
    q22 = 0.0
    q30 = 0.0
    q31 = 0.0
    q32 = 0.0
    q33 = 0.0
    for m0 in range(0, nm, BLOCK):
        m1 = min(m0 + BLOCK, nm)
        if propagate:
            for mm in range(m0, m1):
                m = nb.uint64(mm)
                er = eta_re[m]
                ei = eta_im[m]
                gr = (e0 * grid_re[k0, m] + e1 * grid_re[k0 + 1, m] + e2 * grid_re[k0 + 2, m]
                      + e3 * grid_re[k0 + 3, m] + f0 * grid_re[k1, m] + f1 * grid_re[k1 + 1, m]
                      + f2 * grid_re[k1 + 2, m] + f3 * grid_re[k1 + 3, m] + g0 * grid_re[k2, m]
                      + g1 * grid_re[k2 + 1, m] + g2 * grid_re[k2 + 2, m]
                      + g3 * grid_re[k2 + 3, m] + h0 * grid_re[k3, m] + h1 * grid_re[k3 + 1, m]
                      + h2 * grid_re[k3 + 2, m] + h3 * grid_re[k3 + 3, m])
                gi = (e0 * grid_im[k0, m] + e1 * grid_im[k0 + 1, m] + e2 * grid_im[k0 + 2, m]
                      + e3 * grid_im[k0 + 3, m] + f0 * grid_im[k1, m] + f1 * grid_im[k1 + 1, m]
                      + f2 * grid_im[k1 + 2, m] + f3 * grid_im[k1 + 3, m] + g0 * grid_im[k2, m]
                      + g1 * grid_im[k2 + 1, m] + g2 * grid_im[k2 + 2, m]
                      + g3 * grid_im[k2 + 3, m] + h0 * grid_im[k3, m] + h1 * grid_im[k3 + 1, m]
                      + h2 * grid_im[k3 + 2, m] + h3 * grid_im[k3 + 3, m])
                eta_re[m] = E_re[m] * er - E_im[m] * ei + H_re[m] * gr - H_im[m] * gi
                eta_im[m] = E_re[m] * ei + E_im[m] * er + H_re[m] * gi + H_im[m] * gr
        for mm in range(m0, m1):
            m = nb.uint64(mm)
            er = eta_re[m]
            ei = eta_im[m]
            p0r = a0 * grid_re[j0, m] + a1 * grid_re[j0 + 1, m] + a2 * grid_re[j0 + 2, m] + a3 * grid_re[j0 + 3, m]
            p0i = a0 * grid_im[j0, m] + a1 * grid_im[j0 + 1, m] + a2 * grid_im[j0 + 2, m] + a3 * grid_im[j0 + 3, m]
            p1r = b0 * grid_re[j1, m] + b1 * grid_re[j1 + 1, m] + b2 * grid_re[j1 + 2, m] + b3 * grid_re[j1 + 3, m]
            p1i = b0 * grid_im[j1, m] + b1 * grid_im[j1 + 1, m] + b2 * grid_im[j1 + 2, m] + b3 * grid_im[j1 + 3, m]
            p2r = c0 * grid_re[j2, m] + c1 * grid_re[j2 + 1, m] + c2 * grid_re[j2 + 2, m] + c3 * grid_re[j2 + 3, m]
            p2i = c0 * grid_im[j2, m] + c1 * grid_im[j2 + 1, m] + c2 * grid_im[j2 + 2, m] + c3 * grid_im[j2 + 3, m]
            p3r = d0 * grid_re[j3, m] + d1 * grid_re[j3 + 1, m] + d2 * grid_re[j3 + 2, m] + d3 * grid_re[j3 + 3, m]
            p3i = d0 * grid_im[j3, m] + d1 * grid_im[j3 + 1, m] + d2 * grid_im[j3 + 2, m] + d3 * grid_im[j3 + 3, m]
            u0 += p0r * er - p0i * ei
            u1 += p1r * er - p1i * ei
            u2 += p2r * er - p2i * ei
            u3 += p3r * er - p3i * ei
            gr = G1_re[m]
            gi = G1_im[m]
            s0r = gr * p0r - gi * p0i
            s0i = gr * p0i + gi * p0r
            s1r = gr * p1r - gi * p1i
            s1i = gr * p1i + gi * p1r
            s2r = gr * p2r - gi * p2i
            s2i = gr * p2i + gi * p2r
            s3r = gr * p3r - gi * p3i
            s3i = gr * p3i + gi * p3r
            q00 += p0r * s0r - p0i * s0i
            q10 += p0r * s1r - p0i * s1i
            q11 += p1r * s1r - p1i * s1i
            q20 += p0r * s2r - p0i * s2i
            q21 += p1r * s2r - p1i * s2i
            q22 += p2r * s2r - p2i * s2i
            q30 += p0r * s3r - p0i * s3i
            q31 += p1r * s3r - p1i * s3i
            q32 += p2r * s3r - p2i * s3i
            q33 += p3r * s3r - p3i * s3i
    upred[0] = u0
    upred[1] = u1
    upred[2] = u2
    upred[3] = u3
    G[0, 0] = q00
    G[1, 0] = q10
    G[1, 1] = q11
    G[2, 0] = q20
    G[2, 1] = q21
    G[2, 2] = q22
    G[3, 0] = q30
    G[3, 1] = q31
    G[3, 2] = q32
    G[3, 3] = q33


@nb.njit(cache=True, fastmath=True)
def _step_rows(wheel_x0, x_shift, grid_x0, grid_h, ng, grid_res, rows, wts, res):
    """Grid rows, interpolation weights and residual flexibility of the wheels at
    ``wheel_x0 + x_shift`` (m)."""
    for i in range(wheel_x0.size):
        j, w0, w1, w2, w3 = _lagrange4(wheel_x0[i] + x_shift, grid_x0, grid_h, ng)
        rows[i] = j
        wts[i, 0] = w0
        wts[i, 1] = w1
        wts[i, 2] = w2
        wts[i, 3] = w3
        res[i] = (w0 * grid_res[j] + w1 * grid_res[j + 1] + w2 * grid_res[j + 2]
                  + w3 * grid_res[j + 3])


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

    One pass over the modes per step (:func:`_modal_pass4`, or :func:`_modal_pass` for
    more than 4 wheels) propagates the state with the step's new forces and, in the same
    pass, interpolates the next step's shapes and accumulates its predicted rail
    displacements and flexibility. The first step's come from a pass before the loop;
    after the last step the next step's are computed and not used (4 wheels) or the pass
    only propagates.
    """
    nm = E_re.size
    nw = wheel_x0.size
    ng = grid_re.shape[0]
    # up to 4 wheels: padded to 4 for _modal_pass4 (padded entries stay 0); the stored
    # shapes and scratch only for _modal_pass
    nwp = 4 if nw <= 4 else nw
    nms = nm if nwp > 4 else 0
    ph_re = np.zeros((nwp, nms))
    ph_im = np.zeros((nwp, nms))
    ps_re = np.zeros((nwp, nms))
    ps_im = np.zeros((nwp, nms))
    g_re = np.zeros(nms)
    g_im = np.zeros(nms)
    rows = np.zeros(nwp, dtype=np.int64)
    wts = np.zeros((nwp, 4))
    rows_g = np.zeros(nwp, dtype=np.int64)
    cof_g = np.zeros((nwp, 4))
    G = np.zeros((nwp, nwp))
    upred = np.zeros(nwp)
    fnew = np.zeros(nwp)
    A = np.zeros((nw, nw))
    d = np.zeros(nw)
    delta = np.zeros(nw)
    res = np.zeros(nw)
    a_w = np.zeros(nw)
    max_sweeps = 0
    for i in range(nw):
        delta[i] = max(out_delta[i, 0], 0.0)
        a_w[i] = dt * dt / (6.0 * mass[i])
    if n_steps < 1:
        return max_sweeps
    _step_rows(wheel_x0, speed * dt, grid_x0, grid_h, ng, grid_res, rows, wts, res)
    if nwp == 4:
        _modal_pass4(False, E_re, E_im, G1_re, G1_im, H_re, H_im, grid_re, grid_im, rows,
                     wts, rows_g, cof_g, eta_re, eta_im, upred, G)
    else:
        _modal_pass(False, True, E_re, E_im, G1_re, G1_im, H_re, H_im, grid_re, grid_im,
                    rows, wts, fnew, eta_re, eta_im, ph_re, ph_im, ps_re, ps_im, g_re,
                    g_im, upred, G)

    for k in range(n_steps):
        # contact at step k + 1: A = G + diag(residual + dt^2/(6m)), G from the pass
        for i in range(nw):
            for jj in range(i):
                A[i, jj] = G[i, jj]
                A[jj, i] = G[i, jj]
            A[i, i] = G[i, i] + res[i] + a_w[i]
            uw_pred = u_w[i] + dt * v_w[i] + a_w[i] * (3.0 * load[i] - 2.0 * force[i])
            d[i] = uw_pred - upred[i] - rough[i, k + 1]
            fnew[i] = force[i]
        sw = _solve_contact(d, A, chz, fnew, delta, nw, newton_fail)
        if sw > max_sweeps:
            max_sweeps = sw
        for i in range(nw):
            ur = upred[i] + res[i] * fnew[i]
            for jj in range(nw):
                ur += (G[i, jj] if jj <= i else G[jj, i]) * fnew[jj]
            u_w[i] += dt * v_w[i] + a_w[i] * (3.0 * load[i] - 2.0 * force[i] - fnew[i])
            v_w[i] += dt * (2.0 * load[i] - force[i] - fnew[i]) / (2.0 * mass[i])
            force[i] = fnew[i]
            out_force[i, k + 1] = fnew[i]
            out_uw[i, k + 1] = u_w[i]
            out_ur[i, k + 1] = ur
            out_delta[i, k + 1] = u_w[i] - ur - rough[i, k + 1]
            if fnew[i] <= 0.0:
                loss_steps[i] += 1
        # the new forces into the modal state, fused with step k + 2's shapes
        if nwp == 4:
            # the shapes of step k + 1 enter g again through their rows and weights; after
            # the last step the next shapes are computed and not used
            for i in range(nwp):
                rows_g[i] = rows[i]
                for q in range(4):
                    cof_g[i, q] = fnew[i] * wts[i, q]
            _step_rows(wheel_x0, speed * ((k + 2) * dt), grid_x0, grid_h, ng, grid_res,
                       rows, wts, res)
            _modal_pass4(True, E_re, E_im, G1_re, G1_im, H_re, H_im, grid_re, grid_im,
                         rows, wts, rows_g, cof_g, eta_re, eta_im, upred, G)
        elif k + 1 < n_steps:
            _step_rows(wheel_x0, speed * ((k + 2) * dt), grid_x0, grid_h, ng, grid_res,
                       rows, wts, res)
            _modal_pass(True, True, E_re, E_im, G1_re, G1_im, H_re, H_im, grid_re,
                        grid_im, rows, wts, fnew, eta_re, eta_im, ph_re, ph_im, ps_re,
                        ps_im, g_re, g_im, upred, G)
        else:
            _modal_pass(True, False, E_re, E_im, G1_re, G1_im, H_re, H_im, grid_re, grid_im,
                        rows, wts, fnew, eta_re, eta_im, ph_re, ph_im, ps_re, ps_im, g_re,
                        g_im, upred, G)
    return max_sweeps
