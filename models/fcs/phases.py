"""The mission's phases and their entry conditions, in one table; the end of the run is one of them.

Each row of :data:`PHASES` names a phase, the phase it is entered from and its entry condition.
:func:`transition` evaluates the conditions at a flight-software tick; :func:`run_ended`, the
last row's condition, is evaluated by the executive (sim/flight.py) at each output row. The
run's last phase ``F_END_PHASE`` (the mission's ``[phases] end_after``: the coast after the
ascent's cut-off, or the exo-atmospheric coast after the boost-back's) is never left: the run
ends ``F_COAST_S`` after the cut-off that began it. A phase's guidance is in models/fcs/fsw.py
(the return's: :func:`models.fcs.fsw.return_guidance`).
"""
import math

from numba import njit

from models.fcs.layout import (
    F_APOGEE, F_BB_ERR, F_BB_MIN_S, F_BB_RATE, F_COAST_S, F_END_PHASE, F_PROP_CUTOFF, F_T_RELEASE,
    PHASE_ASCENT, PHASE_BOOSTBACK, PHASE_COAST, PHASE_EXO_COAST, PHASE_FLIP, PHASE_PAD, S_INT,
    S_MISS_PREV, S_T_MECO, S_T_PHASE,
)

#: (phase, entered from, entry condition); "end" is the end of the run
PHASES = (
    ("pad", None, "ignition, t = 0 (the initial phase)"),
    ("ascent", "pad", "t >= F_T_RELEASE: the hold-down is released"),
    ("coast", "ascent", "the vacuum apogee predicted from the navigated state reaches F_APOGEE, "
                        "or the propellant gauge reads F_PROP_CUTOFF or less (the return budgets "
                        "and the protected reserve): engine cut-off"),
    ("flip", "coast", "F_COAST_S after the cut-off (the engine has tailed off), unless the run "
                      "ends in the coast: the RCS turns to the boost-back attitude"),
    ("boostback", "flip", "attitude error < F_BB_ERR, body rate < F_BB_RATE and >= F_BB_MIN_S "
                          "after the ascent cut-off: re-ignition"),
    ("exo_coast", "boostback", "the predicted impact point reaches the site along the return "
                               "direction (return_predictor.cutoff_now), or the burn has lasted "
                               "F_BB_T_MAX (a recorded failure): engine cut-off"),
    ("end", "F_END_PHASE", "F_COAST_S after the cut-off that began F_END_PHASE, at an output row"),
)


@njit(cache=True)
def transition(phase, t, h_apogee, prop_kg, aligned, cut, fs, fp):
    """The phase after the entry conditions of this tick (at most one transition per tick).

    ``h_apogee``: the predicted vacuum apogee; ``prop_kg``: the propellant gauge's reading;
    ``aligned``: the flip's attitude and rate are within the re-ignition tolerances;
    ``cut``: the boost-back guidance cuts the engine (models.fcs.fsw.return_guidance)."""
    if phase >= fp[F_END_PHASE]:
        return phase
    if phase == PHASE_PAD:
        if t >= fp[F_T_RELEASE] - 1e-9:
            fs[S_T_PHASE] = t
            return PHASE_ASCENT
    elif phase == PHASE_ASCENT:
        if h_apogee >= fp[F_APOGEE] or prop_kg <= fp[F_PROP_CUTOFF]:
            fs[S_T_PHASE] = t
            fs[S_T_MECO] = t
            return PHASE_COAST
    elif phase == PHASE_COAST:
        if t >= fs[S_T_MECO] + fp[F_COAST_S] - 1e-9:
            fs[S_T_PHASE] = t
            return PHASE_FLIP
    elif phase == PHASE_FLIP:
        if aligned and t >= fs[S_T_MECO] + fp[F_BB_MIN_S] - 1e-9:
            fs[S_T_PHASE] = t
            fs[S_INT] = 0.0                 # the TVC's integrators start afresh
            fs[S_INT + 1] = 0.0
            fs[S_MISS_PREV] = math.nan      # no prediction of this burn yet
            return PHASE_BOOSTBACK
    elif phase == PHASE_BOOSTBACK:
        if cut:
            fs[S_T_PHASE] = t
            fs[S_T_MECO] = t
            return PHASE_EXO_COAST
    return phase


@njit(cache=True)
def reignition_ready(ex, ey, ez, wx, wy, wz, fp):
    """The flip's end: attitude error (rad, body axes) and body rate (rad/s) within tolerance."""
    return (ex * ex + ey * ey + ez * ez < fp[F_BB_ERR] ** 2
            and wx * wx + wy * wy + wz * wz < fp[F_BB_RATE] ** 2)


@njit(cache=True)
def run_ended(phase, t, fs, fp):
    """The entry condition of the end of the run."""
    return phase >= fp[F_END_PHASE] and t >= fs[S_T_MECO] + fp[F_COAST_S] - 1e-9
