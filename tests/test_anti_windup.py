"""Anti-windup of the attitude-error integrators (models/fcs/fsw.py).

The flight software's own tick, fed a constant attitude error for 20 s of ticks: the integral
saturates at min(integrator_limit, delta_limit / K_i), so the integral path alone never commands
more than the gimbal range (K_i x 10 deg s would be 8.3 deg at the largest K_i of the schedule);
where K_i is small, the mission's bound holds unchanged.
"""
import math

import numpy as np
import pytest

from models.attitude import quat_multiply
from models.fcs import layout as F
from models.fcs.fsw import commanded_attitude, fsw_tick
from models import layout as L
from sim.mission import GAIN_COLUMNS, load_mission
from sim.pack import pack
from sim.vehicle import load_flight_vehicle

ERROR_RAD = 0.05          # constant pitch attitude error fed to the law


@pytest.fixture(scope="module")
def inputs():
    return pack(load_flight_vehicle(), load_mission())


def _integrate(inputs, v_ng_m_s, ticks=2000):
    fp, ftab = inputs.fp, inputs.ftab
    fs = inputs.fs0.copy()
    fs[F.S_PHASE] = F.PHASE_ASCENT
    fs[F.S_VNG] = v_ng_m_s
    t = 10.0
    fs[F.S_T_PHASE] = t
    work = np.zeros(64)
    u = inputs.u0.copy()
    fo = np.zeros(F.N_FO)
    meas = np.zeros(L.N_MEAS)
    meas[L.M_R:L.M_R + 3] = inputs.x0[L.X_R:L.X_R + 3]          # on the pad: no apogee cut-off
    meas[L.M_PROP] = inputs.x0[L.X_M] - inputs.p[L.P_MASS_DRY]     # full tanks: no propellant cut-off
    period = fp[F.F_PERIOD]
    for k in range(ticks):
        tk = t + k * period
        theta = float(np.interp(tk - fp[F.F_T_RELEASE], ftab.pitch_program[:, 0], ftab.pitch_program[:, 1]))
        q_cmd = np.zeros(4)
        commanded_attitude(theta, fp, q_cmd, np.zeros(64))
        q_err = np.array([math.cos(ERROR_RAD / 2), 0.0, math.sin(ERROR_RAD / 2), 0.0])
        q = np.zeros(4)
        quat_multiply(q_cmd, q_err, q)
        meas[L.M_Q:L.M_Q + 4] = q
        meas[L.M_T] = tk
        fsw_tick(tk, meas, fs, fp, ftab, u, fo, work)
    k_i = float(np.interp(fs[F.S_VNG], ftab.gains[:, 0], ftab.gains[:, GAIN_COLUMNS.index("K_i")]))
    return fs[F.S_INT], k_i


def test_the_integral_never_commands_more_than_the_gimbal_range(inputs):
    mission = load_mission()
    k_i_max = mission.gains[:, GAIN_COLUMNS.index("K_i")].max()
    assert k_i_max * mission.integrator_limit_rad_s > mission.tvc_command_limit_rad   # the case fixed
    v_ng = float(mission.gains[np.argmax(mission.gains[:, GAIN_COLUMNS.index("K_i")]), 0])
    integral, k_i = _integrate(inputs, v_ng)
    limit = inputs.fp[F.F_DELTA_LIMIT]
    assert integral > 0.0
    assert k_i * integral == pytest.approx(limit, rel=1e-9)       # saturated at the gimbal range


def test_a_small_gain_keeps_the_missions_bound(inputs):
    mission = load_mission()
    v_ng = float(mission.gains[0, 0])                             # lift-off: K_i = 0.057 1/s
    integral, k_i = _integrate(inputs, v_ng)
    assert k_i * mission.integrator_limit_rad_s < inputs.fp[F.F_DELTA_LIMIT]
    assert integral == pytest.approx(inputs.fp[F.F_INTEGRATOR_LIMIT], rel=1e-12)
