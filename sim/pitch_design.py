"""``python -m sim pitch-program``: the ascent pitch programme, a zero-lift turn in the mean wind.

The programme (``data/control/pitch_program.csv``: pitch of the commanded 3-2-1 launch-frame
attitude against the time since the hold-down release) has three parts:

1. vertical flight to the kick time ``t_kick`` (at least ``RISE_END_S``: clears the pad);
2. a linear pitch-over to the zero-lift turn's start at ``BLEND_END_S``;
3. from ``BLEND_END_S`` to the cut-off, the pitch of the air-relative velocity in the pitch plane
   (:func:`air_flight_path_rad`) in the mission's mean wind: zero angle of attack in the pitch
   plane, no trim demand from the mean wind where the dynamic pressure is.

Part 3 is a fixed point found by flying the nominal (deterministic, no sensor noise:
``sim.linear.points.fly``, the design chain's flight; the load relief off,
:func:`without_load_relief`). Each flight gives the airspeed, gravity and the turn rate that
neither gravity nor the normal force explains (wind shear, Earth rotation); on them the zero-lift
turn whose cut-off flight-path angle is ``--cutoff-gamma`` is found (:func:`zero_lift_path`,
:func:`shoot`; default: today's, so the cut-off state the return-to-launch-site plan was sized
for, and the horizontal speed the boost-back cancels, stay; the apogee is the cut-off
guidance's); the kick time is corrected (secant) so that the flown air-relative path at
``BLEND_END_S`` is the turn's start; the command is set to the turn and flown again. Setting the
command to the flown path itself (plain Picard iteration) diverges: a zero-lift turn from a
state amplifies any error of it (tried: the second flight lost attitude). The iteration stops
when the command's change (the residual), the start error and the cut-off error are below
their tolerances, or after ``--iterations`` flights; exit status 1 if not converged.

The table is written every ``NODE_STEP_S`` s along the turn (linear interpolation within
``MAX_NODE_ERROR_DEG`` of the 100 Hz command, checked), with a header stating how it was made.
"""
from __future__ import annotations

import dataclasses
import math
import time
from pathlib import Path

import numpy as np

from models import layout as L
from models.earth import ned_from_ecef_matrix

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_OUT = ROOT / "data" / "control" / "pitch_program.csv"

RISE_END_S = 6.0        # shortest vertical rise (time since release): the hand-placed programme's
BLEND_END_S = 40.0      # zero lift from here (q is ~9 kPa at 40 s, half the max q); before it the
                        # low-altitude headwind of the trade winds turns the air-relative path
                        # downrange faster than a zero-lift turn that ends at the cut-off target
NODE_STEP_S = 0.5       # spacing of the written nodes
MAX_NODE_ERROR_DEG = 0.05   # largest error of the written (linear) table against the 100 Hz command
SMOOTH_S = 1.0          # running mean of the flown flight path (sensor-free, but the bending
                        # and the control's limit cycles move the attitude at 1-20 Hz)
#: cut-off flight-path angle of the hand-placed programme, deg (its nominal on main at 9e3c4e8:
#: 74.07 with and without sensor noise): the state the boost-back and the landing were sized for
CUTOFF_GAMMA_DEG = 74.07
RESIDUAL_TOL_DEG = 0.02
GAMMA_TOL_DEG = 0.05
START_TOL_DEG = 0.02    # flown air-relative path at BLEND_END_S against the zero-lift path's start
KICK_START_S = 16.0     # first guess of the end of the vertical flight
#: d(air-relative path at BLEND_END_S)/d(t_kick) before two flights give the secant, deg/s
#: (assumption: a few hundredths, from a first trial; the secant takes over)
KICK_SLOPE_START = 0.03


def air_flight_path_rad(c_bl: np.ndarray, v_air_b: np.ndarray, azimuth_rad: float) -> np.ndarray:
    """Flight-path angle of the air-relative velocity in the pitch plane (vertical plane of the
    azimuth) of the launch frame: the pitch that flies it at zero angle of attack in that plane.

    ``c_bl`` (n, 3, 3): C_BL (launch frame NED to body), ``v_air_b`` (n, 3): air-relative velocity
    in body axes. ``atan2(up, along the azimuth)`` of ``C_BL^T v_air_B``.
    """
    v_l = np.einsum("nji,nj->ni", c_bl, v_air_b)
    along = v_l[:, 0] * math.cos(azimuth_rad) + v_l[:, 1] * math.sin(azimuth_rad)
    return np.arctan2(-v_l[:, 2], along)


def pitch_plane(mission, result):
    """The flight in the launch frame's pitch plane, row by row: ``(gamma_air rad, V_air m/s,
    f_n m/s^2, g_L (n, 3) m/s^2)``: the air-relative flight path, the airspeed, the
    non-gravitational specific force normal to the air-relative velocity in the plane (toward
    increasing flight path), gravity in the launch frame."""
    c_li = ned_from_ecef_matrix(mission.latitude_rad, mission.longitude_rad)
    aux = result.aux
    c_bl = aux[:, L.A_C_BI:L.A_C_BI + 9].reshape(-1, 3, 3) @ c_li.T
    v_air_b = aux[:, L.A_V_AIR_B:L.A_V_AIR_B + 3]
    gamma = air_flight_path_rad(c_bl, v_air_b, mission.azimuth_rad)
    f_l = np.einsum("nji,nj->ni", c_bl, aux[:, L.A_F_B:L.A_F_B + 3] / result.x[:, L.X_M:L.X_M + 1])
    return gamma, np.linalg.norm(v_air_b, axis=1), normal(f_l, gamma, mission.azimuth_rad), \
        aux[:, L.A_G_I:L.A_G_I + 3] @ c_li.T


def normal(vec_l: np.ndarray, angle: np.ndarray, azimuth_rad: float) -> np.ndarray:
    """Component of launch-frame vectors along the pitch-plane normal of a flight path ``angle``:
    ``-sin(angle) (horizontal along the azimuth) + cos(angle) up``."""
    along = vec_l[:, 0] * math.cos(azimuth_rad) + vec_l[:, 1] * math.sin(azimuth_rad)
    return -np.sin(angle) * along - np.cos(angle) * vec_l[:, 2]


def zero_lift_path(t: np.ndarray, gamma: np.ndarray, v_air: np.ndarray, f_n: np.ndarray,
                   g_l: np.ndarray, azimuth_rad: float, i0: int, z0: float) -> np.ndarray:
    """The air-relative flight path from ``z0`` at row ``i0`` with no normal force, in the flight's
    speed, gravity and wind.

    The flight's own turn rate is ``V gamma' = f_n + g_n(gamma) + s``: ``s`` is what neither the
    normal force nor gravity explains (the wind's shear along the climb, the Earth's rotation),
    taken from the flight. With ``f_n = 0`` the path obeys ``V z' = g_n(z) + s``, integrated
    (explicit Euler at the output rate) as ``z' = gamma' + (g_n(z) - g_n(gamma) - f_n) / V``,
    ``g_n(x) = g . (-sin x along + cos x up)``. Before ``i0`` the flown path shifted by
    ``z0 - gamma[i0]`` is returned.
    """
    ca, sa = math.cos(azimuth_rad), math.sin(azimuth_rad)
    g_along = g_l[:, 0] * ca + g_l[:, 1] * sa
    g_up = -g_l[:, 2]
    z = gamma + (z0 - gamma[i0])
    dt = np.diff(t)
    zi = z0
    for i in range(i0, t.size - 1):
        gi = gamma[i]
        extra = (g_up[i] * (math.cos(zi) - math.cos(gi)) - g_along[i] * (math.sin(zi) - math.sin(gi))
                 - f_n[i]) / v_air[i]
        zi = zi + (gamma[i + 1] - gi) + dt[i] * extra
        z[i + 1] = zi
    return z


def shoot(t, gamma, v_air, f_n, g_l, azimuth_rad, i0, target_rad, lo=math.radians(60.0),
          hi=math.radians(90.0)) -> float:
    """The ``z0`` whose zero-lift path (:func:`zero_lift_path`) ends at ``target_rad`` (bisection:
    the end flight path grows with z0)."""
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        if zero_lift_path(t, gamma, v_air, f_n, g_l, azimuth_rad, i0, mid)[-1] < target_rad:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def command(t_prog: np.ndarray, t_kick_s: float, zero_lift_rad: np.ndarray) -> np.ndarray:
    """The programme at ``t_prog`` (s since release): 90 deg to ``t_kick_s``, linear to the
    zero-lift path's start at ``BLEND_END_S``, then the zero-lift path ``zero_lift_rad`` (given at
    ``t_prog``)."""
    z0 = float(np.interp(BLEND_END_S, t_prog, zero_lift_rad))
    early = np.interp(t_prog, [0.0, t_kick_s, BLEND_END_S], [math.pi / 2, math.pi / 2, z0])
    return np.where(t_prog < BLEND_END_S, early, zero_lift_rad)


def _running_mean(x: np.ndarray, n: int) -> np.ndarray:
    if n <= 1:
        return x
    pad = np.concatenate((np.full(n // 2, x[0]), x, np.full(n - 1 - n // 2, x[-1])))
    return np.convolve(pad, np.ones(n) / n, mode="valid")


def nodes(t_kick_s: float, t_end_s: float) -> np.ndarray:
    """Node times: 0, the kick, then every NODE_STEP_S s from ``BLEND_END_S`` to ``t_end_s``."""
    grid = np.arange(BLEND_END_S, t_end_s + 0.5 * NODE_STEP_S, NODE_STEP_S)
    return np.concatenate(([0.0, t_kick_s], grid))


@dataclasses.dataclass
class Iteration:
    t_kick_s: float              # end of the vertical flight, s since release
    residual_deg: float          # largest change of the command this flight asks for (inf: first)
    start_error_deg: float       # flown air-relative path at BLEND_END_S less the zero-lift start
    tracking_deg: float          # largest |command - flown air-relative flight path| after the blend
    cutoff_gamma_deg: float
    summary: dict
    node_error_deg: float = math.nan   # of the table flown: its nodes against the 100 Hz command


def without_load_relief(mission):
    """The mission with the load relief's gain at zero (the rest of the law as tabulated).

    The load relief steers the lateral specific force toward the nominal flight's (the tables'
    ``f_ref``, set by ``python -m sim design`` from the flight of the programme then committed):
    flown with a new programme it pulls the attitude off the command toward the old trajectory's
    lift. The programme is designed on the attitude-hold law, which tracks it (the integrator nulls
    the error), so that it depends on the vehicle and the wind, not on the tables' ``f_ref``.
    """
    from sim.mission import GAIN_COLUMNS
    gains = mission.gains.copy()
    gains[:, GAIN_COLUMNS.index("K_lr")] = 0.0
    return dataclasses.replace(mission, gains=gains)


def design(vehicle_path, mission, gamma_target_deg: float = CUTOFF_GAMMA_DEG, iterations: int = 8,
           log=print):
    """Iterate nominal flights to the zero-lift programme; returns ``(table (n, 2) rad, history)``.

    Each flight gives the speed, gravity and wind terms of :func:`zero_lift_path`; the zero-lift
    path from ``BLEND_END_S`` whose cut-off flight path is the target is found on them
    (:func:`shoot`); the kick is corrected (secant) so that the flown air-relative flight path at
    ``BLEND_END_S`` is that path's start. ``table`` rows: time since release s, pitch rad (the
    flight software's format), the table the last flight of ``history`` flew (None if only the
    mission's own programme was flown).
    """
    from models.fcs import layout as F
    from sim.linear.points import fly
    from sim.outputs import summary

    mission = without_load_relief(mission)
    flight = fly(vehicle_path, mission=mission)
    kick = KICK_START_S
    history, tried = [], []
    table, node_err, previous = None, math.nan, None
    for it in range(iterations):
        res, cols = flight.result, flight.cols
        coast = np.nonzero(cols["phase"] >= F.PHASE_COAST)[0]
        if res.status_name != "ok" or not coast.size:
            log(f"flight {it + 1}: status {res.status_name}, no cut-off: the iteration stops")
            return table, history
        k = int(coast[0])
        t_prog = res.t[:k + 1] - mission.release_time_s
        gamma, v_air, f_n, g_l = (a[:k + 1] for a in pitch_plane(mission, res))
        n_smooth = max(1, int(round(SMOOTH_S / float(t_prog[1] - t_prog[0]))))
        gamma, f_n = _running_mean(gamma, n_smooth), _running_mean(f_n, n_smooth)
        i0 = int(np.searchsorted(t_prog, BLEND_END_S))
        ground = math.atan2(-cols["v_D_m_s"][k], math.hypot(cols["v_N_m_s"][k], cols["v_E_m_s"][k]))
        target = math.radians(gamma_target_deg) + gamma[-1] - ground    # air-relative at cut-off
        z0 = shoot(t_prog, gamma, v_air, f_n, g_l, mission.azimuth_rad, i0, target)
        z = zero_lift_path(t_prog, gamma, v_air, f_n, g_l, mission.azimuth_rad, i0, z0)
        summ = summary(res, cols, flight.vehicle, flight.mission)
        g_cut = summ["cutoff_flight_path_deg"]
        after = t_prog >= BLEND_END_S
        flown_cmd = mission.pitch_program if table is None else table
        tracking = math.degrees(float(np.max(np.abs(
            np.interp(t_prog[after], flown_cmd[:, 0], flown_cmd[:, 1]) - gamma[after]))))
        start_err = math.degrees(gamma[i0] - z0)
        residual = math.inf if previous is None else math.degrees(float(np.max(np.abs(
            z[after] - np.interp(t_prog[after], *previous)))))
        if table is not None:
            tried.append((kick, gamma[i0]))
        history.append(Iteration(kick, residual, start_err, tracking, g_cut, summ, node_err))
        log(f"flight {it + 1}: vertical to {kick:.3f} s, cut-off gamma {g_cut:.3f} deg, "
            f"h {summ['cutoff_altitude_m'] / 1e3:.2f} km, v {summ['cutoff_speed_m_s']:.1f} m/s; "
            f"air path at {BLEND_END_S:g} s {math.degrees(gamma[i0]):.3f} deg, zero-lift start "
            f"{math.degrees(z0):.3f}; change of the command {residual:.4f} deg, command - flown path "
            f"{tracking:.3f} deg")
        if converged(history[-1], gamma_target_deg) or it == iterations - 1:
            break
        previous = (t_prog, z)
        # a later kick, a steeper path at BLEND_END_S: d(path)/d(t_kick) from the last two flights
        slope = KICK_SLOPE_START
        if len(tried) >= 2 and abs(tried[-1][0] - tried[-2][0]) > 1e-6:
            measured = math.degrees(tried[-1][1] - tried[-2][1]) / (tried[-1][0] - tried[-2][0])
            slope = measured if measured > 0.001 else slope
        if tried:
            kick = min(max(RISE_END_S, kick - start_err / slope), BLEND_END_S - 5.0)
        node_t = nodes(kick, float(t_prog[-1]) + 5.0)
        zero_lift = np.interp(node_t, t_prog, z)
        table = np.column_stack((node_t, command(node_t, kick, zero_lift)))
        dense = command(t_prog[t_prog >= 0.0], kick, z[t_prog >= 0.0])
        node_err = math.degrees(float(np.max(np.abs(
            np.interp(t_prog[t_prog >= 0.0], table[:, 0], table[:, 1]) - dense))))
        flight = fly(vehicle_path, mission=dataclasses.replace(mission, pitch_program=table))
    return table, history


def header(args, mission, history) -> str:
    last = history[-1]
    s = last.summary
    return "\n".join([
        "# Ascent pitch programme: pitch of the commanded 3-2-1 attitude relative to the launch frame",
        "# (90 deg = vertical), against the time since the hold-down release. Linear between points.",
        f"# Made by `python -m sim pitch-program` (sim/pitch_design.py; {Path(args.vehicle).name}, "
        f"{Path(args.mission).name}):",
        f"# vertical to {last.t_kick_s:.3f} s, then linear to {BLEND_END_S:g} s into a zero-lift turn in the mean",
        f"# wind {mission.wind.profile}: the pitch of the air-relative velocity, zero angle of",
        "# attack in the pitch plane, to the cut-off. Fixed point of nominal flights (no sensor noise, the",
        f"# load relief off: it pulls toward the tables' f_ref): {len(history)} flights, residual "
        f"{last.residual_deg:.4f} deg (change",
        f"# of the command), flown path at {BLEND_END_S:g} s {last.start_error_deg:+.4f} deg from the "
        f"turn's start, command - flown air path",
        f"# {last.tracking_deg:.3f} deg at most after {BLEND_END_S:g} s; nodes every {NODE_STEP_S:g} s, "
        f"within {last.node_error_deg:.4f} deg of the 100 Hz command.",
        "# The kick time makes the flown path meet the turn; the turn is the one whose cut-off flight",
        f"# path is {args.cutoff_gamma:g} deg (the hand-placed programme's: the state the boost-back and "
        "landing were sized for).",
        f"# Cut-off of the last flight: t = {s['cutoff_time_s']:.2f} s, h = {s['cutoff_altitude_m'] / 1e3:.2f} km, "
        f"v = {s['cutoff_speed_m_s']:.1f} m/s, gamma = {s['cutoff_flight_path_deg']:.2f} deg,",
        f"# downrange {s['cutoff_downrange_m'] / 1e3:.2f} km, "
        f"vacuum apogee {s['apogee_vacuum_m'] / 1e3:.2f} km.",
    ])


def converged(it: Iteration, gamma_target_deg: float) -> bool:
    return (it.residual_deg < RESIDUAL_TOL_DEG and abs(it.cutoff_gamma_deg - gamma_target_deg) < GAMMA_TOL_DEG
            and abs(it.start_error_deg) < START_TOL_DEG and it.node_error_deg <= MAX_NODE_ERROR_DEG)


def main(args) -> int:
    from models.paths import check_output_file
    from sim.mission import load_mission
    from sim.vehicle import load_flight_vehicle

    out = check_output_file(args.out)
    load_flight_vehicle(args.vehicle)          # bad input fails here, before any flight
    mission = load_mission(args.mission)
    start = time.perf_counter()
    table, history = design(args.vehicle, mission, args.cutoff_gamma, args.iterations)
    last = history[-1]
    if table is None or not math.isfinite(last.residual_deg):
        print("pitch-program: no flight with a designed programme reached the cut-off; nothing written")
        return 1
    ok = converged(last, args.cutoff_gamma)
    text = header(args, mission, history) + "\ntime_s,pitch_deg\n" + "".join(
        f"{t:.3f},{math.degrees(p):.4f}\n" for t, p in table)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text)
    print(f"wrote {out} ({len(history)} flights, {time.perf_counter() - start:.0f} s): residual "
          f"{last.residual_deg:.4f} deg, start {last.start_error_deg:+.4f} deg, cut-off gamma "
          f"{last.cutoff_gamma_deg:.3f} deg, nodes within {last.node_error_deg:.4f} deg"
          + ("" if ok else f" (not converged: tolerances {RESIDUAL_TOL_DEG}, {START_TOL_DEG}, "
                           f"{GAMMA_TOL_DEG}, {MAX_NODE_ERROR_DEG} deg)"))
    return 0 if ok else 1
