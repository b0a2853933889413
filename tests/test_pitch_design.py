"""The pitch-programme design's pieces against closed forms (no flight): sim/pitch_design.py."""
import math
import subprocess
import sys

import numpy as np
import pytest

from models.attitude import dcm_from_euler321
from sim import pitch_design as P


def _c_bl(yaw, pitch, roll):
    c = np.zeros((3, 3))
    dcm_from_euler321(yaw, pitch, roll, c)         # the flight software's commanded-attitude DCM
    return c


def test_air_flight_path_is_pitch_less_angle_of_attack():
    # body attitude (azimuth, theta, 0), air velocity at angle of attack a in the pitch plane:
    # the flight path is theta - a (the vehicle at pitch theta - a would fly it at zero alpha)
    az, theta, a, v = math.radians(60.0), math.radians(80.0), math.radians(3.0), 300.0
    c = _c_bl(az, theta, 0.0)[None]
    v_b = np.array([[v * math.cos(a), 0.0, v * math.sin(a)]])
    assert P.air_flight_path_rad(c, v_b, az)[0] == pytest.approx(theta - a, abs=1e-12)
    # the same attitude with the alpha of the time series (atan2(w, u)): zero at that pitch
    c0 = _c_bl(az, theta - a, 0.0)[None]
    v_b0 = c0[0] @ (c[0].T @ v_b[0])
    assert math.atan2(v_b0[2], v_b0[0]) == pytest.approx(0.0, abs=1e-12)


def test_air_flight_path_does_not_depend_on_the_attitude():
    # a launch-frame air velocity seen from any attitude: atan2(up, along the azimuth)
    rng = np.random.default_rng(1)
    az = math.radians(60.0)
    v_l = np.array([120.0 * math.cos(az) + 7.0 * -math.sin(az), 120.0 * math.sin(az) + 7.0 * math.cos(az),
                    -400.0])                         # 7 m/s across the plane changes nothing
    for _ in range(5):
        c = _c_bl(*rng.uniform(-math.pi, math.pi, 3))
        got = P.air_flight_path_rad(c[None], (c @ v_l)[None], az)[0]
        assert got == pytest.approx(math.atan2(400.0, 120.0), abs=1e-12)


def test_normal_component_of_gravity_is_minus_g_cos_gamma():
    gamma = np.radians([90.0, 75.0, 30.0])
    g = np.tile([0.0, 0.0, 9.8], (3, 1))                # NED: down
    assert P.normal(g, gamma, math.radians(60.0)) == pytest.approx(-9.8 * np.cos(gamma), abs=1e-12)


def test_zero_lift_path_is_the_gravity_turn():
    # a flight that held its path with a normal force cancelling gravity (s = 0: no wind, flat
    # Earth): without it the path turns as V z' = -g cos z, solved here by scipy (two
    # representations of the same gravity turn)
    from scipy.integrate import solve_ivp
    t = np.arange(0.0, 60.0, 0.01)
    v = 60.0 + 12.0 * t
    g = np.tile([0.0, 0.0, 9.8], (t.size, 1))
    flown = np.full(t.size, math.radians(88.0))
    f_n = 9.8 * np.cos(flown)
    z = P.zero_lift_path(t, flown, v, f_n, g, 0.3, 0, math.radians(88.0))
    ref = solve_ivp(lambda tt, y: [-9.8 * math.cos(y[0]) / (60.0 + 12.0 * tt)], (0.0, t[-1]),
                    [math.radians(88.0)], t_eval=t, rtol=1e-10, atol=1e-12).y[0]
    # explicit Euler at 0.01 s: first order, error ~ dt/2 * max|z''| * T ~ 1e-4 rad
    assert np.max(np.abs(z - ref)) < 2e-4
    assert z[-1] < math.radians(80.0)                # the turn happened


def test_command_vertical_kick_turn():
    t = np.array([0.0, 20.0, 30.0, P.BLEND_END_S, P.BLEND_END_S + 20.0])
    zl = np.radians([0.0, 0.0, 85.0, 87.0, 70.0])       # only the turn's values count
    cmd = np.degrees(P.command(t, 20.0, zl))
    assert cmd == pytest.approx([90.0, 90.0, 90.0 - 3.0 * (10.0 / (P.BLEND_END_S - 20.0)), 87.0, 70.0])


def test_bad_vehicle_gives_one_line_and_writes_nothing(tmp_path):
    out = tmp_path / "p.csv"
    r = subprocess.run([sys.executable, "-m", "sim", "pitch-program", "--vehicle",
                        str(tmp_path / "missing.toml"), "--out", str(out)], capture_output=True, text=True)
    assert r.returncode == 2
    assert len(r.stderr.strip().splitlines()) == 1 and r.stderr.startswith("error: ")
    assert not out.exists()
