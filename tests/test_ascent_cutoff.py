"""The ascent's propellant limit, flown: the flight software cuts the burn when its propellant
gauge reads the return budgets plus the protected reserve (data/vehicle/callisto.toml [mission],
sim.pack.ascent_cutoff_propellant, models.fcs.phases), not at a time."""
import dataclasses

import numpy as np
import pytest

from models import layout as L
from models.fcs import layout as F
from sim.mission import load_mission
from sim.outputs import summary, time_series
from sim.pack import no_noise, pack
from sim.run import run
from sim.vehicle import load_flight_vehicle

#: the old limit: the ascent budget at the NOMINAL mass flow, as a time after release
OLD_CLOCK_S = 112.58


@pytest.fixture(scope="module")
def vehicle():
    return load_flight_vehicle()


def _fly(vehicle, thrust_scale, gauge_bias_kg):
    """The ascent with the apogee target out of reach (only the propellant limit can cut it),
    at ``thrust_scale`` of the vacuum thrust (the mass flow follows at constant Isp) and a
    gauge reading ``gauge_bias_kg`` above the propellant on board."""
    mission = dataclasses.replace(load_mission(), end_after="ascent", apogee_m=200e3)
    inputs = pack(vehicle, mission)
    p = inputs.p.copy()
    p[L.P_THRUST_VAC] *= thrust_scale
    p[L.P_GAUGE_BIAS] = gauge_bias_kg
    inputs = inputs.replace(p=p)
    result = run(inputs, *no_noise(inputs))
    cols = time_series(result, vehicle, mission)
    return inputs, result, cols, summary(result, cols, vehicle, mission)


@pytest.mark.parametrize("bias_kg", [20.0, -20.0])
def test_low_thrust_ascent_ends_at_the_gauge_limit_and_keeps_the_return_budgets(vehicle, bias_kg):
    m = vehicle.structure.mission
    assert m.propellant_gauge_error_kg == 20.0          # the test flies the gauge's bounds
    inputs, result, cols, s = _fly(vehicle, 0.94, bias_kg)   # the thrust dispersion's lower bound
    assert result.status_name == "ok"
    limit = inputs.fp[F.F_PROP_CUTOFF]
    assert limit == m.boostback_propellant_kg + m.landing_propellant_kg + m.ascent_protected_reserve_kg
    dry = inputs.p[L.P_MASS_DRY]
    prop = cols["mass_kg"] - dry                        # propellant on board, each row
    k = int(np.nonzero(cols["phase"] >= F.PHASE_COAST)[0][0])
    mdot = float(np.max(cols["mass_flow_kg_s"]))
    # the burn ended when the gauge (propellant + bias) reached the limit: the first coast row
    # reads at most one sample period of flow plus the sensor and actuator delays (0.01 + 0.004
    # + 0.012 s, the dispersions' largest) below it, the last ascent row no more than that
    slack = mdot * 0.026
    assert limit - slack < prop[k - 1] + bias_kg and prop[k - 1] > prop[k]
    assert limit - slack <= prop[k] + bias_kg <= limit
    # not the clock: the low-thrust burn is longer than the old limit by its lower mass flow
    assert s["cutoff_time_s"] > OLD_CLOCK_S + 10.0
    # CUT-2 (the return budgets) holds with the gauge's error, after the tail-off too
    budgets = m.boostback_propellant_kg + m.landing_propellant_kg
    reserve = m.ascent_protected_reserve_kg - m.propellant_gauge_error_kg
    assert s["cutoff_propellant_kg"] >= budgets + reserve - mdot * 0.026
    assert prop[-1] >= budgets + reserve - mdot * (0.026 + 3.0 * vehicle.propulsion.tau_down_s)
    assert s["cutoff_propellant_kg"] >= 270.0


def test_the_limit_is_refused_below_the_mode_tables(vehicle):
    from sim.pack import ascent_cutoff_propellant

    m = vehicle.structure.mission
    assert ascent_cutoff_propellant(vehicle) == pytest.approx(415.0)
    assert (415.0 - m.propellant_gauge_error_kg) / vehicle.structure.loaded_propellant_kg >= np.min(vehicle.modes.fill)
    cut = dataclasses.replace(vehicle.modes, fill=vehicle.modes.fill + 0.25)     # tables from fill 0.25
    with pytest.raises(ValueError, match="below the mode tables' lowest fill 0.25"):
        ascent_cutoff_propellant(dataclasses.replace(vehicle, modes=cut))
