"""The dense grid of the margins as flown (sim/linear/dense.py, margins_dense.csv).

* the law the dense grid evaluates is the flight software's: the gains and the filter sections
  :func:`sim.linear.closed_loop.scheduled` interpolates equal :func:`models.fcs.fsw.interp_rows`
  (the jitted routine that flies) at arbitrary V_ng, and the table rows at the breakpoints;
* at a design point's V_ng the dense grid's loop is the design's loop (same margins);
* the requirement thresholds of the rows (nominal 6 dB / 30 deg / 12 dB, dispersed 3 / 20 / 6);
* the committed tables hold the bending gain margin through the alias band of mode 4 (75-80 s,
  below 12 dB before the alias-band notch) every 0.5 s in both planes.
"""
import csv
import math

import numpy as np
import pytest

from models.fcs.fsw import interp_rows
from sim.linear import dense
from sim.linear.closed_loop import scheduled
from sim.linear.margins import Margins
from sim.linear.points import fly, point_at


@pytest.fixture(scope="module")
def flight():
    return fly()


def test_the_dense_grid_flies_the_flight_software_interpolation(flight):
    m = flight.mission
    rng = np.random.default_rng(0)
    v = np.concatenate([rng.uniform(m.gains[0, 0] - 50.0, m.gains[-1, 0] + 50.0, 25), m.gains[:, 0]])
    for vng in v:
        gains, secs = scheduled(m, vng)
        # (np.interp and the flight software's a + s (b - a) differ in the last bits only)
        assert np.allclose(gains, [interp_rows(m.gains, vng, c) for c in range(1, 8)], rtol=1e-14, atol=1e-300)
        flat = [c for plane in ("pitch", "yaw") for sec in secs[plane] for c in sec]
        assert np.allclose(flat, [interp_rows(m.filters, vng, c) for c in range(1, m.filters.shape[1])],
                           rtol=1e-14, atol=1e-300)
    # at a breakpoint: the table's own row
    gains, _ = scheduled(m, m.gains[7, 0])
    assert np.allclose(gains, m.gains[7, 1:8], rtol=1e-15, atol=0.0)


def test_dense_times_cover_the_steered_ascent(flight):
    t = dense.dense_times(flight, 0.5)
    assert t[0] == pytest.approx(flight.t_release_s + 0.5)
    assert t[-1] == pytest.approx(flight.t_cutoff_s - 0.5)
    assert np.all(np.diff(t) <= 0.5 + 1e-9) and np.all(np.diff(t) > 0)


def test_row_requirements_nominal_and_dispersed():
    m = Margins(gm_upper_dB=9.0, gm_lower_dB=7.0, pm_deg=35.0, bending_gm_dB=[30.0, 25.0, 28.0, 10.96],
                bending_pm_deg=[math.inf] * 4)
    nom = dense.row(75.5, "pitch", None, m)
    assert nom["case"] == "nominal" and nom["mode"] == 4
    assert dense.row_misses(nom) == ["mode 4 GM 10.96 < 12"]
    from sim.linear.uncertainty import envelope
    disp = dense.row(75.5, "pitch", envelope()[0], m)
    assert disp["case"] != "nominal" and "," not in disp["case"]
    assert dense.row_misses(disp) == []                      # 6 dB dispersed
    m.pm_deg = 19.0
    assert dense.row_misses(dense.row(75.5, "yaw", envelope()[0], m)) == ["rigid PM 19.00 < 20"]
    m.stable = False
    assert "closed loop unstable" in dense.row_misses(dense.row(1.0, "yaw", None, m))


def test_write_csv_has_exactly_the_columns(tmp_path):
    m = Margins(gm_upper_dB=9.0, gm_lower_dB=7.0, pm_deg=35.0, bending_gm_dB=[30.0], bending_pm_deg=[math.inf])
    path = dense.write_csv([dense.row(2.5, "yaw", None, m)], tmp_path / "margins_dense.csv")
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    assert tuple(rows[0]) == ("t_s", "plane", "case", "gm_upper_dB", "gm_lower_dB", "pm_deg",
                              "bending_gm_dB", "bending_pm_deg", "mode")
    assert rows[1][:3] == ["2.500", "yaw", "nominal"] and rows[1][7] == "inf" and rows[1][8] == "1"


def test_committed_tables_hold_the_mode_4_alias_band(flight):
    """75-80.5 s every 0.5 s, both planes, the committed law: every nominal requirement (the
    interpolated law read 10.96 dB of mode-4 bending margin at 75.5 s before the alias notch)."""
    bad = []
    for t in np.arange(75.0, 80.51, 0.5):
        pt = point_at(flight, t)
        for plane in ("pitch", "yaw"):
            r = dense.row(pt.t_s, plane, None, dense.flown_loop(flight, pt, plane).margins())
            bad += [f"{t} {plane}: {m}" for m in dense.row_misses(r)]
    assert bad == []


@pytest.mark.slow
def test_committed_tables_hold_every_nominal_requirement_on_the_dense_grid(flight):
    """The committed law as flown, every 0.5 s of the steered ascent, both planes: no nominal row
    below its requirements (the dispersed rows need the design's envelope: ``python -m sim design``
    writes them, ``python -m pytest -m design_run`` reproduces the whole design)."""
    rows = dense.dense_rows(flight, None, dense.STEP_S, dispersed=False)
    assert len(rows) == 2 * dense.dense_times(flight).size
    assert dense.misses(rows) == []


def _rigid_vertices():
    import itertools
    from models.dispersion_ranges import envelope_ranges
    from sim.linear import uncertainty as unc
    r = envelope_ranges()
    return [unc.Dispersion(cn, x, i, th) for cn, x, i, th in
            itertools.product(r.cn, r.x_cp_m, r.inertia, r.thrust)]


def test_the_rigid_corners_bound_the_rigid_margins_of_the_vertices(flight):
    """The two corners the relief's re-tuning holds (sim.linear.uncertainty.rigid_corners) are,
    of the 16 rigid vertices of the envelope with the committed law, the one with the smallest
    lower gain margin (destabilising) and the one with the smallest upper gain margin (stiff);
    the smallest phase margin is at one of the two (the stiff one's higher crossover meets more
    of the delay's and the filters' lag, the destabilising one's aerodynamic pole takes phase at
    low frequency); before, at and after maximum dynamic pressure."""
    from sim.linear import uncertainty as unc
    destab, stiff = unc.rigid_corners()
    vertices = _rigid_vertices()
    assert destab in vertices and stiff in vertices
    for t in (45.0, 60.0, 75.0, 90.0):
        pt = point_at(flight, t)
        m = {c: dense.flown_loop(flight, pt, "pitch", c).margins() for c in vertices}
        assert min(m, key=lambda c: m[c].gm_lower_dB) == destab, t
        assert min(m, key=lambda c: m[c].pm_deg) in (destab, stiff), t
        assert min(m, key=lambda c: m[c].gm_upper_dB) == stiff, t


@pytest.mark.slow
def test_committed_tables_hold_the_dispersed_rigid_requirements_at_the_corners(flight):
    """The committed law as flown, every 0.5 s of the steered ascent, both planes, at the two rigid
    corners of the envelope (modal parameters nominal): the dispersed rigid requirements (3 dB
    both ways, 20 deg). The re-run design of the previous tables read 2.59 dB of lower margin at
    54.5 s in this corner (README)."""
    from sim.linear import uncertainty as unc
    from sim.linear.margins import DISPERSED
    bad = []
    for t in dense.dense_times(flight):
        pt = point_at(flight, t)
        for plane in ("pitch", "yaw"):
            for c in unc.rigid_corners():
                m = dense.flown_loop(flight, pt, plane, c).margins()
                if not (m.stable and min(m.gm_upper_dB, m.gm_lower_dB) >= DISPERSED.rigid_gm_dB
                        and m.pm_deg >= DISPERSED.rigid_pm_deg):
                    bad.append(f"{t:.1f} {plane} {c.label}: GM {m.gm_upper_dB:.2f}/{m.gm_lower_dB:.2f} PM {m.pm_deg:.1f}")
    assert bad == []
