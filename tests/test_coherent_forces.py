"""Coherent multi-wheel forces over one sinusoid (beyond the memo's active force)."""

from pathlib import Path

import numpy as np

from evolve.case import load_case
from evolve.interaction import active_forces, coherent_forces, wheel_positions
from evolve.track.periodic import PeriodicTrack

CASES = Path(__file__).resolve().parents[1] / "cases"


def test_one_wheel_coherent_equals_active():
    case = load_case(CASES / "class87-soft.toml", ["vehicle.wheel_positions=[0.0]"])
    f = np.array([300.0, 916.0, 1500.0])
    np.testing.assert_allclose(coherent_forces(case, f).transfer, active_forces(case, f).transfer,
                               rtol=1e-12)


def test_coherent_is_superposition_of_single_roughness_responses():
    """F_j = sum_i P_ji r_i: each wheel's roughness alone, superposed with its phase."""
    case = load_case(CASES / "class87-medium.toml")
    f = np.array([500.0, 1100.0])
    x1 = 0.3
    coh = coherent_forces(case, f, [x1]).transfer[0]                      # (n_w, n_f)
    xs = wheel_positions(case, x1)
    alpha = PeriodicTrack(case.rail, case.supports).receptance_matrix(2 * np.pi * f, xs)
    m = np.asarray(case.vehicle.wheel_mass)
    k_h = np.array([case.hertz.stiffness(q) for q in case.vehicle.static_load])
    for n, fn in enumerate(f):
        w = 2 * np.pi * fn
        total = alpha[n] + np.diag(-1 / (m * w ** 2) + 1 / k_h)
        r = np.exp(1j * w / case.operation.speed * (xs - xs[0]))
        forces = sum(-np.linalg.solve(total, np.eye(len(xs))[:, i]) * r[i] for i in range(len(xs)))
        np.testing.assert_allclose(coh[:, n], forces / r, rtol=1e-10)
    # and the passive forces matter: coherent differs from active at the soft-pad peaks
    soft = load_case(CASES / "class87-soft.toml")
    a = np.abs(active_forces(soft, [916.0], [0.0]).transfer)
    c = np.abs(coherent_forces(soft, [916.0], [0.0]).transfer)
    assert np.max(np.abs(20 * np.log10(c / a))) > 1.0
