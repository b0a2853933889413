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


# --- the committed programme in flight ---------------------------------------------------------
#: where the test holds the programme to zero lift: the zero-lift turn (from BLEND_END_S) where
#: the dynamic pressure is above half its maximum (19 kPa): the trim demand there is what the
#: TVC authority requirement (GNC-2) is about
Q_LEVEL_PA = 10.0e3
#: bound on the flown air-relative path against the command, smoothed over the design's window:
#: the design converged to 0.019 deg in its noise-free flight (the file's header); the seed-0
#: sensor noise of `python -m sim nominal` moves it by less than 0.005 deg; 0.03 deg leaves 0.01
#: deg, so a programme off the fixed point by more than that fails (the design's earlier
#: iterations: 0.04 deg one flight before the last, 0.6 two before; the hand-placed programme 2.8)
ZERO_LIFT_BOUND_DEG = 0.03


def test_committed_programme_flies_at_zero_lift_where_the_dynamic_pressure_is():
    """The nominal of `python -m sim nominal` (seed-0 sensor noise) with the committed programme,
    the load relief off as in the design (it steers toward the tables' f_ref, which the design
    chain sets from the flight of the committed programme): the pitch command is the flown
    air-relative flight path, so the angle of attack in the pitch plane is the attitude error."""
    from models.fcs import layout as F
    from sim.mission import load_mission
    from sim.outputs import time_series
    from sim.pack import draw_noise, pack
    from sim.run import run
    from sim.vehicle import load_flight_vehicle

    vehicle, mission = load_flight_vehicle(), P.without_load_relief(load_mission())
    inputs = pack(vehicle, mission)
    result = run(inputs, *draw_noise(inputs, np.random.default_rng(0)))
    assert result.status_name == "ok"
    cols = time_series(result, vehicle, mission)
    gamma, _, _, _ = P.pitch_plane(mission, result)
    n = int(round(P.SMOOTH_S / float(cols["t_s"][1] - cols["t_s"][0])))
    flown_deg = np.degrees(P._running_mean(gamma, n))
    sel = ((cols["t_s"] - mission.release_time_s >= P.BLEND_END_S) & (cols["qbar_Pa"] > Q_LEVEL_PA)
           & (cols["phase"] == F.PHASE_ASCENT))
    assert sel.sum() > 5000                            # 50 s of the ascent, max q among them
    assert np.argmax(cols["qbar_Pa"]) in np.nonzero(sel)[0]
    assert np.max(np.abs(cols["pitch_cmd_deg"][sel] - flown_deg[sel])) < ZERO_LIFT_BOUND_DEG
    # the angle of attack is then the attitude error and the path's 1-20 Hz ripple: a tenth of
    # the hand-placed programme's 1.6-2.8 deg (nominal on main), bounded by the same identity
    alpha = cols["alpha_pitch_deg"][sel]
    ripple = np.max(np.abs(np.degrees(gamma[sel]) - flown_deg[sel]))
    lag = np.max(np.abs(cols["pitch_deg"][sel] - cols["pitch_cmd_deg"][sel]))
    assert np.max(np.abs(alpha)) < ZERO_LIFT_BOUND_DEG + ripple + lag
    assert np.max(np.abs(alpha)) < 0.2
