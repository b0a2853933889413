"""Linear models: two representations, the simulator's own linearisation, conventions, channels."""
import math

import control
import numpy as np
import pytest

from sim.linear import numerical, plant
from sim.linear.points import design_points, fly, max_qbar_point


@pytest.fixture(scope="module")
def flight():
    return fly()


@pytest.fixture(scope="module")
def points(flight):
    pts = design_points(flight, 5)
    return [pts[0], max_qbar_point(flight), pts[-1]]


def _fresp(sys, omega):
    return np.asarray(sys.frequency_response(omega).frdata)


@pytest.mark.parametrize("plane", plant.PLANES)
def test_modal_and_generalised_coordinates_give_the_same_transfer_functions(flight, points, plane):
    """Every output/input pair, on a grid through the rigid, actuator and bending ranges.

    To 1e-5 of the response (1e-7 of the channel's peak near its zeros): the round-off of two
    differently conditioned state spaces (the generalised one inverts a mass matrix).
    """
    omega = np.logspace(-1, 3.2, 400)
    for pt in points:
        d = plant.plane_data(pt, flight.vehicle, plane)
        m, g = plant.modal_model(d), plant.generalised_model(d)
        assert m.nstates == g.nstates == 6 + 2 * d.n_modes
        hm, hg = _fresp(m, omega), _fresp(g, omega)            # (outputs, inputs, w)
        peak = np.max(np.abs(hm), axis=2, keepdims=True)
        real = peak[..., 0] > 1e-10                              # delta/wind is structurally zero
        tol = 1e-5 * np.abs(hm) + 1e-7 * peak
        assert np.all((np.abs(hm - hg) <= tol)[real])
        pm = np.sort_complex(np.linalg.eigvals(m.A))
        pg = np.sort_complex(np.linalg.eigvals(g.A))
        assert np.max(np.abs(pm - pg) / np.maximum(np.abs(pm), 1.0)) < 1e-9
        # and the classic channels, as python-control transfer functions, agree too
        cm, cg = plant.channels(d, "modal"), plant.channels(d, "generalised")
        for name in plant.CHANNEL_NAMES[plane]:
            assert isinstance(cm[name], control.TransferFunction)
            a, b = _fresp(cm[name], omega), _fresp(cg[name], omega)
            assert np.max(np.abs(a - b) / np.maximum(np.abs(a), 1e-12)) < 1e-5


@pytest.mark.parametrize("plane", plant.PLANES)
def test_analytic_poles_equal_the_numerical_linearisation_of_the_simulator(flight, points, plane):
    """Same vehicle: rigid/actuator poles within 5e-3, bending poles within 1e-5 (relative)."""
    for pt in points:
        d = plant.plane_data(pt, flight.vehicle, plane)
        A, B = numerical.linearise(flight.inputs, pt, plane)
        m = plant.modal_model(d)
        ref, mat, err = numerical.pole_errors(np.linalg.eigvals(m.A), np.linalg.eigvals(A))
        flexible = np.abs(ref.imag) > 50.0
        assert flexible.sum() == 2 * d.n_modes
        assert np.max(err[~flexible]) < numerical.RIGID_TOL
        assert np.max(err[flexible]) < numerical.FLEX_TOL
        # the input column (actuator command: actuator, nozzle reaction, modal forcing)
        b = np.asarray(m.B)[:, 0]
        assert np.allclose(B[:, 0], b, rtol=1e-6, atol=1e-9 * np.max(np.abs(b)))


def test_numerical_linearisation_sees_a_changed_coupling(flight, points):
    """The comparison can fail: without the thrust-rotation coupling (Eqs. 34-35) the poles move."""
    pt = points[1]
    d = plant.plane_data(pt, flight.vehicle, "pitch")
    A, _ = numerical.linearise(flight.inputs, pt, "pitch")
    # the coupling term's effect on the first mode: drop theta_g from the thrust direction only
    m = plant.modal_model(d)
    Am = np.asarray(m.A).copy()
    n = d.n_modes
    eta = slice(6, 6 + n)
    for i in range(n):
        Am[6 + n + i, eta] -= d.phi_g[i] * d.thrust_N * d.theta_g          # -s phi_g (-s T theta_g)
    Am[1, eta] -= (d.x_gimbal_m - d.x_cg_m) * (-d.thrust_N * d.theta_g) / d.inertia_kg_m2
    Am[2, eta] -= -d.thrust_N * d.theta_g / d.mass_kg
    ref, _, err = numerical.pole_errors(np.linalg.eigvals(Am), np.linalg.eigvals(A))
    flexible = np.abs(ref.imag) > 50.0
    # the bending poles move by 2e-5 of their modulus: twice the tolerance
    assert np.max(err[flexible]) > 1.5 * numerical.FLEX_TOL


@pytest.mark.parametrize("plane", plant.PLANES)
def test_sign_conventions(flight, points, plane):
    """Positive deflection, positive control moment; HNS sees -s theta_h eta; unstable ascent."""
    pt = points[1]
    d = plant.plane_data(pt, flight.vehicle, plane)
    m = plant.modal_model(d)
    A, B, C = np.asarray(m.A), np.asarray(m.B), np.asarray(m.C)
    # steady deflection (delta_cmd = delta, delta'' = 0): the nozzle-reaction terms cancel
    mu_c = A[1, 4] + B[1, 0]
    assert mu_c == pytest.approx(d.thrust_N * (d.x_cg_m - d.x_gimbal_m) / d.inertia_kg_m2, rel=1e-12)
    assert mu_c > 0.0
    s = 1.0 if plane == "pitch" else -1.0
    assert np.allclose(C[0, 6:6 + d.n_modes], -s * d.theta_h)
    # the centre of pressure ahead of the centre of mass at max q: one unstable real pole near
    # sqrt(mu_alpha) (Greensite's rigid-body approximation)
    poles = plant.rigid_poles(d)
    unstable = poles[poles.real > 0.5]
    assert unstable.size == 1 and abs(unstable[0].imag) < 1e-9
    assert unstable[0].real == pytest.approx(math.sqrt(d.mu_alpha_1_s2), rel=0.15)
    # a TVC deflection pushes the vehicle toward -n (the thrust's lateral force)
    assert A[2, 4] + B[2, 0] == pytest.approx(-d.thrust_N / d.mass_kg, rel=1e-12)


def test_channels_are_python_control_objects_with_the_expected_dc_sign(flight, points):
    d = plant.plane_data(points[0], flight.vehicle, "pitch")     # lift-off: no aerodynamics
    ch = plant.channels(d)
    tf = ch["theta/delta_y"]
    # near lift-off theta/delta ~ mu_c / s^2 (theta'' = mu_c delta): -mu_c / w^2, 40 dB/decade
    w = np.array([0.5, 1.0])
    h = _fresp(tf, w).ravel()
    assert np.all(h.real < 0.0) and np.all(np.abs(h.imag) < 0.2 * np.abs(h.real))
    assert abs(h[1]) == pytest.approx(d.mu_c_1_s2, rel=0.1)
    assert 20 * np.log10(abs(h[0]) / abs(h[1])) == pytest.approx(12.0, abs=1.0)
    assert set(plant.channels(plant.plane_data(points[0], flight.vehicle, "yaw"))) == {"psi/delta_z", "y/delta_z"}


@pytest.mark.parametrize("plane", plant.PLANES)
def test_hns_outputs_equal_the_linearised_navigation_unit(flight, points, plane):
    """Eqs. 12-19: the analytic sensor rows (attitude error, rate, drift rate, with the section
    rotation and translation of the modes at the HNS and its lever arm) against central
    differences of models.sensors.hns_measure and the flight software's definitions."""
    for pt in points:
        d = plant.plane_data(pt, flight.vehicle, plane)
        C = np.asarray(plant.modal_model(d).C)[:3]
        Cn = numerical.linearise_outputs(flight.inputs, pt, plane)
        # to 1e-6 of each entry (1e-7 of the row's largest): round-off of the differences (the
        # outputs are linear in these states but for the quaternion's, which central
        # differences cancel at second order)
        row = np.abs(C).max(axis=1, keepdims=True)
        assert np.all(np.abs(Cn - C) <= 1e-6 * np.abs(C) + 1e-7 * row), np.abs(Cn - C).max()
        # and a wrong sign of the bending pick-up would be seen
        assert np.abs(Cn[0, 6] + C[0, 6]) > 1.0 * abs(C[0, 6])


@pytest.mark.parametrize("plane", plant.PLANES)
def test_specific_force_output_equals_the_linearised_simulator(flight, points, plane):
    """The load relief's output: the analytic lateral specific force at the HNS (rigid, lever-arm
    and elastic pick-up, direct feedthrough from the TVC command through the nozzle's inertial
    reaction) against central differences of sim.rhs + models.sensors.hns_measure, to 1e-5 of
    the row's largest entry (observed 3e-7); a wrong sign of the elastic pick-up is seen."""
    for pt in points:
        d = plant.plane_data(pt, flight.vehicle, plane)
        m = plant.modal_model(d)
        c, dd = np.asarray(m.C)[plant.F_N], float(np.asarray(m.D)[plant.F_N, 0])
        cn, dn = numerical.linearise_specific_force(flight.inputs, pt, plane)
        scale = max(np.abs(c).max(), abs(dd))
        assert np.abs(cn - c).max() <= 1e-5 * scale, np.abs(cn - c).max() / scale
        assert abs(dn - dd) <= 1e-5 * scale
        assert dd != 0.0                    # the feedthrough is there and seen
        n = d.n_modes
        eta_dd = slice(6 + n, 6 + 2 * n)
        wrong = c - 2.0 * (-d.sign * d.phi_h @ np.asarray(m.A)[eta_dd])     # elastic sign flipped
        assert np.abs(cn - wrong).max() > 0.1 * scale


def test_pole_errors_compare_a_near_double_pole_by_its_cluster():
    """A nearly defective pair (0.39 +- 0.0134j, the pitch plane's rigid pair at 19 s) splits into
    two real poles under a perturbation of ~3e-4 of the product of its roots: the roots move by
    ~0.016 (three times the rigid tolerance), the cluster's polynomial by 3e-4; a pair whose mean
    moves is still seen; separate poles keep their own distances."""
    def pair(mean, bc):
        return np.linalg.eigvals(np.array([[mean, 1.0], [bc, mean]]))
    far = np.array([-3.0, 5.0 + 2.0j, 5.0 - 2.0j])
    a = np.concatenate([pair(0.39, -0.0134 ** 2), far])
    split = np.concatenate([pair(0.39, 0.0095 ** 2), far * (1 + 1e-4)])
    ref, mat, raw = numerical.pole_errors(a, split, cluster_radius=0.0)
    assert np.max(raw) > 3 * numerical.RIGID_TOL                      # one by one: a miss
    ref, mat, err = numerical.pole_errors(a, split)
    assert np.max(err) < 1e-3                                          # the cluster: 2.7e-4
    assert np.isclose(np.max(err[np.abs(ref) > 1.0]), 1e-4, rtol=1e-3)   # the others as before
    moved = np.concatenate([pair(0.40, -0.0134 ** 2), far])
    _, _, err = numerical.pole_errors(a, moved)
    assert np.max(err) > 3 * numerical.RIGID_TOL                      # the sum moved by 0.02
