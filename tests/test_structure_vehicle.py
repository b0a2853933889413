"""The reference vehicle: its file, its mass properties, its modes, the committed tables, bad input."""
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from models.config import InputError
from models.structure import (beam_model, compute_mode_tables, line_density, load_mode_tables, load_vehicle,
                              mass_properties, mesh, rigid_body_properties, shapes_at, solve_modes,
                              tank_level_m, write_mode_tables)
from models.structure.__main__ import main
from models.structure.layout import tank_density
from models.structure.vehicle import G0_M_S2
from test_structure_beam import transfer_matrix_frequencies

ROOT = Path(__file__).resolve().parents[1]
VEHICLE = ROOT / "data" / "vehicle" / "callisto.toml"
MODES_DIR = ROOT / "data" / "modes"


@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle(VEHICLE)


# -- the reference vehicle ----------------------------------------------------------------------
def test_reference_vehicle_matches_the_public_figures_and_is_consistent(vehicle):
    v = vehicle
    assert v.geometry.length_m == 13.5 and v.geometry.diameter_m == 1.1          # domain-facts
    assert v.geometry.reference_area_m2 == pytest.approx(math.pi / 4 * 1.1 ** 2, rel=1e-6)
    assert 3450.0 <= v.liftoff_mass_kg <= 3650.0                                  # about 3.5-3.6 t
    tw = v.engine.thrust_sl_N / (v.liftoff_mass_kg * G0_M_S2)
    assert 1.2 <= tw <= 1.4
    assert 40e3 <= v.engine.thrust_sl_N <= 50e3                                   # 40 kN class
    assert v.engine.throttle_min == pytest.approx(0.4)                            # landing ~40 %
    # the ascent burn uses only part of the propellant; the rest is for boost-back and landing
    assert 0.5 < v.mission.ascent_propellant_kg / v.loaded_propellant_kg < 0.85
    assert 0.0 < v.ascent_end_fill < 0.5
    assert 80.0 < v.burn_time_s(v.ascent_end_fill) < 150.0
    # both tanks drain at the mixture ratio and hold their load with a few % ullage
    lox, lh2 = v.tanks
    assert lox.loaded_mass_kg / lh2.loaded_mass_kg == pytest.approx(v.engine.mixture_ratio, rel=0.01)
    for t in v.tanks:
        assert 0.01 < t.ullage_fraction < 0.06
        assert t.radius_m <= v.geometry.diameter_m / 2
    # tank ends lie at the section joints declared in the file (equators = joints)
    joints = {s.x_start_m for s in v.sections}
    for t in v.tanks:
        assert min(abs(t.x_bottom_m + t.dome_height_m - j) for j in joints) < 1e-3
        assert min(abs(t.x_top_m - t.dome_height_m - j) for j in joints) < 1e-3
    # the named points are on the structure and the HNS / fins items sit at their stations
    items = {i.name: i for i in v.lumped}
    assert items["hns"].x_m == v.stations.hns_x_m
    assert items["fins"].attach_x_m == v.stations.fins_x_m
    assert items["engine"].attach_x_m == v.engine.gimbal_x_m
    # lift-off centre of mass forward of the gimbal, aft of the HNS; stays there along the burn
    for f in (1.0, 0.5, 0.0):
        mp = mass_properties(v, f)
        assert v.engine.gimbal_x_m < mp.x_cg_m < v.stations.hns_x_m


@pytest.mark.parametrize("fill", [1.0, 0.63, 0.2786, 0.0])
@pytest.mark.parametrize("plane", ["pitch", "yaw"])
def test_mass_properties_equal_the_rigid_content_of_the_fem(vehicle, fill, plane):
    mp = mass_properties(vehicle, fill)
    mass, x_cg, inertia = rigid_body_properties(beam_model(vehicle, fill, plane))
    assert mass == pytest.approx(mp.mass_kg, rel=1e-12)
    assert x_cg == pytest.approx(mp.x_cg_m, rel=1e-11)
    assert inertia == pytest.approx(mp.Iyy_kg_m2 if plane == "pitch" else mp.Izz_kg_m2, rel=1e-9)
    assert mp.mass_kg == pytest.approx(vehicle.dry_mass_kg + fill * vehicle.loaded_propellant_kg, rel=1e-12)


MINI = """
name = "mini"
[geometry]
length_m = 10.0
diameter_m = 1.0
reference_area_m2 = 0.785
reference_length_m = 1.0
nose_length_m = 1.0
[[section]]
name = "body"
x_start_m = 0.0
x_end_m = 10.0
ei_N_m2 = 1e8
kga_N = 1e8
mass_per_length_kg_m = 20.0
radius_m = 0.5
[[lumped]]
name = "box"
mass_kg = 50.0
x_m = 8.0
Ixx_kg_m2 = 3.0
Iyy_kg_m2 = 2.0
[tanks.lox]
x_bottom_m = 4.0
x_top_m = 6.0
radius_m = 0.4
dome_height_m = 0.0
loaded_mass_kg = 570.0
density_kg_m3 = 1141.0
[tanks.lh2]
x_bottom_m = 1.0
x_top_m = 3.5
radius_m = 0.45
dome_height_m = 0.0
loaded_mass_kg = 100.0
density_kg_m3 = 70.85
[engine]
thrust_vac_N = 40000.0
isp_vac_s = 380.0
nozzle_exit_area_m2 = 0.03
mixture_ratio = 5.7
throttle_min = 0.4
throttle_max = 1.0
gimbal_x_m = 1.0
gimbal_range_deg = 5.0
mass_kg = 100.0
x_cg_m = 0.5
Ixx_kg_m2 = 1.0
Iyy_kg_m2 = 10.0
[stations]
hns_x_m = 9.0
fins_x_m = 9.5
rcs_x_m = 9.5
loads_x_m = [5.0]
[damping]
zeta_default = 0.005
[mission]
apogee_m = 30000.0
ascent_propellant_kg = 500.0
boostback_propellant_kg = 50.0
landing_propellant_kg = 50.0
propellant_gauge_error_kg = 5.0
ascent_protected_reserve_kg = 20.0
[fem]
element = "timoshenko"
rotary_inertia = true
max_element_length_m = 0.5
n_modes = 4
fill_points = 11
"""


def test_mass_properties_by_hand(tmp_path):
    """Flat-ended (cylindrical) tanks: every term has a closed form."""
    path = tmp_path / "mini.toml"
    path.write_text(MINI)
    v = load_vehicle(path)
    fill = 0.5
    lox_m, lh2_m = 285.0, 50.0
    h_lox = lox_m / 1141.0 / (math.pi * 0.4 ** 2)           # liquid column heights
    h_lh2 = lh2_m / 70.85 / (math.pi * 0.45 ** 2)
    parts = [  # mass, x, own pitch inertia, own roll inertia
        (200.0, 5.0, 200.0 * (10.0 ** 2 / 12 + 0.5 ** 2 / 2), 200.0 * 0.5 ** 2),        # thin shell
        (50.0, 8.0, 2.0, 3.0), (100.0, 0.5, 10.0, 1.0),
        (lox_m, 4.0 + h_lox / 2, lox_m * (h_lox ** 2 / 12 + 0.4 ** 2 / 4), lox_m * 0.4 ** 2 / 2),    # solid discs
        (lh2_m, 1.0 + h_lh2 / 2, lh2_m * (h_lh2 ** 2 / 12 + 0.45 ** 2 / 4), lh2_m * 0.45 ** 2 / 2),
    ]
    m = sum(p[0] for p in parts)
    xc = sum(p[0] * p[1] for p in parts) / m
    iyy = sum(p[2] + p[0] * (p[1] - xc) ** 2 for p in parts)
    ixx = sum(p[3] for p in parts)
    mp = mass_properties(v, fill)
    assert mp.mass_kg == pytest.approx(m, rel=1e-13)
    assert mp.x_cg_m == pytest.approx(xc, rel=1e-13)
    assert mp.Iyy_kg_m2 == pytest.approx(iyy, rel=1e-12) and mp.Izz_kg_m2 == mp.Iyy_kg_m2
    assert mp.Ixx_kg_m2 == pytest.approx(ixx, rel=1e-12)
    assert tank_level_m(v.tank("lox"), lox_m) == pytest.approx(4.0 + h_lox, rel=1e-12)
    with pytest.raises(ValueError):
        mass_properties(v, 1.2)


def test_propellant_in_domed_tanks(vehicle):
    for t in vehicle.tanks:
        h, x0 = t.dome_height_m, t.x_bottom_m
        dome = 2.0 / 3.0 * math.pi * t.radius_m ** 2 * h
        assert tank_level_m(t, dome * t.density_kg_m3) == pytest.approx(x0 + h, abs=1e-9)     # aft dome full
        assert tank_level_m(t, t.volume_m3 * t.density_kg_m3) == pytest.approx(t.x_top_m, abs=1e-9)
        levels = []
        for fill in (1.0, 0.7, 0.3, 0.05):
            mass = fill * t.loaded_mass_kg
            d = tank_density(t, mass)
            assert d.moments(0) == pytest.approx(mass, rel=1e-10)              # all the propellant is there
            level = tank_level_m(t, mass)
            assert max(d.x_end_m) == pytest.approx(level, abs=1e-12) and min(d.x_start_m) == x0
            levels.append(level)
            # the line density is rho pi r(x)^2 (elliptical dome profile)
            x = np.linspace(x0, min(level, x0 + h), 7)[1:-1]
            r2 = t.radius_m ** 2 * (1 - ((x0 + h - x) / h) ** 2)
            np.testing.assert_allclose(d.evaluate(x), t.density_kg_m3 * math.pi * r2, rtol=1e-12)
        assert np.all(np.diff(levels) < 0.0)
        # at lift-off the liquid reaches into the forward dome (3 % ullage)
        assert t.x_top_m - h < levels[0] < t.x_top_m


# -- the modes of the reference vehicle ---------------------------------------------------------
def test_mesh_is_converged(vehicle):
    for fill in (1.0, 0.0):
        coarse = solve_modes(beam_model(vehicle, fill), 6).freq_hz
        fine = solve_modes(beam_model(vehicle, fill, max_element_length_m=0.05), 6).freq_hz
        err = coarse / fine - 1.0
        assert np.all(err >= -1e-9)
        assert np.all(err[:3] < 1e-3) and np.all(err < 5e-3), err


def _transfer_matrix_model(vehicle, fill, n_sub=8):
    """Segments and point items of the vehicle for the transfer-matrix reference: the
    (polynomial) propellant density is replaced by its mean over n_sub sub-segments per piece."""
    dens = line_density(vehicle, fill)
    items = [i for i in vehicle.lumped]
    cuts = set(dens.breakpoints().tolist()) | {s.x_start_m for s in vehicle.sections} | {vehicle.geometry.length_m}
    cuts |= {i.attach_x_m for i in items}
    cuts = np.array(sorted(cuts))
    cuts = cuts[np.concatenate(([True], np.diff(cuts) > 1e-9))]
    fine = []
    for a, b in zip(cuts[:-1], cuts[1:]):
        poly = any(len(c) > 1 for s, e, c in zip(dens.x_start_m, dens.x_end_m, dens.mu) if s <= a and b <= e)
        fine.extend(np.linspace(a, b, n_sub + 1)[:-1] if poly else [a])
    fine = np.array(fine + [vehicle.geometry.length_m])
    gx, gw = np.polynomial.legendre.leggauss(4)
    segs = []
    for a, b in zip(fine[:-1], fine[1:]):
        xq = 0.5 * (a + b) + 0.5 * (b - a) * gx
        mu = float(np.sum(0.5 * gw * dens.evaluate(xq, "mu")))
        jj = float(np.sum(0.5 * gw * dens.evaluate(xq, "j")))
        sec = next(s for s in vehicle.sections if s.x_start_m <= 0.5 * (a + b) <= s.x_end_m)
        segs.append((a, b, sec.ei_N_m2, sec.kga_N, mu, jj))
    points = {}
    for i in items:
        x_att = float(fine[np.argmin(np.abs(fine - i.attach_x_m))])
        points.setdefault(x_att, []).append((i.mass_kg, i.x_m - x_att, i.Iyy_kg_m2))
    return segs, points


@pytest.mark.parametrize("fill", [0.0, 1.0])
def test_vehicle_against_transfer_matrix(vehicle, fill):
    """The whole reference vehicle (sections, offset engine, 23 items, propellant in domed tanks)
    against the independent exact transfer-matrix solution (test_structure_beam.py)."""
    fem = solve_modes(beam_model(vehicle, fill, max_element_length_m=0.05), 6).freq_hz
    segs, points = _transfer_matrix_model(vehicle, fill)
    ref = transfer_matrix_frequencies(segs, points, 1.04 * fem[-1], n_scan=240)
    assert len(ref) == 6, ref
    # fill 0 is piecewise uniform (exact reference); at fill 1 the reference averages the dome
    # densities over sub-segments
    np.testing.assert_allclose(fem, ref, rtol=1e-4 if fill == 0.0 else 5e-4)
    coarse = solve_modes(beam_model(vehicle, fill), 6).freq_hz     # the mesh of the tables
    np.testing.assert_allclose(coarse[:3], ref[:3], rtol=1e-3)
    np.testing.assert_allclose(coarse, ref, rtol=5e-3)


def test_shear_deformation_lowers_the_vehicle_frequencies(vehicle):
    ti = solve_modes(beam_model(vehicle, 1.0), 6).freq_hz
    eb = solve_modes(beam_model(vehicle, 1.0, element="euler-bernoulli"), 6).freq_hz
    assert np.all(ti < eb)
    assert 0.01 < 1 - ti[0] / eb[0] < 0.08 and 1 - ti[5] / eb[5] > 0.15


def test_first_frequency_rises_as_the_propellant_burns(vehicle):
    f = [solve_modes(beam_model(vehicle, fill), 1).freq_hz[0] for fill in np.linspace(1, 0, 6)]
    assert np.all(np.diff(f) > 0.0)
    assert 10.0 < f[0] < 25.0 and f[-1] < 35.0


def test_a_non_axisymmetric_variant_has_distinct_yaw_modes(tmp_path):
    text = VEHICLE.read_text()
    old = "ei_N_m2 = 8.629e7               # assumption: Al 2219 welded shell"
    assert old in text
    text = text.replace(old, "ei_yaw_N_m2 = 6.0e7\n" + old, 1)
    old = "Iyy_kg_m2 = 23.2 "
    assert old in text
    text = text.replace(old, "Izz_kg_m2 = 40.0\n" + old, 1)
    text = text.replace("fill_points = 21", "fill_points = 11")
    path = tmp_path / "v.toml"
    path.write_text(text)
    v = load_vehicle(path)
    mp = mass_properties(v, 1.0)
    assert mp.Izz_kg_m2 - mp.Iyy_kg_m2 == pytest.approx(40.0 - 23.2, rel=1e-9)
    t = compute_mode_tables(v)
    assert t.meta["axisymmetric"] is False
    assert np.all(t.freq_hz[1, :, 0] < t.freq_hz[0, :, 0])       # softer LH2 tank in yaw
    ref = compute_mode_tables(load_vehicle(VEHICLE), fills=t.fill)
    np.testing.assert_allclose(t.freq_hz[0], ref.freq_hz[0], rtol=1e-12)   # pitch unchanged


# -- tables and commands ------------------------------------------------------------------------
def _assert_same_csv(a: Path, b: Path):
    ta, tb = a.read_text().splitlines(), b.read_text().splitlines()
    head_a = [l for l in ta if not l.startswith("#")]
    head_b = [l for l in tb if not l.startswith("#")]
    assert head_a[0] == head_b[0], f"{a.name}: columns differ"
    x = np.array([[float(v) for v in l.split(",")] for l in head_a[1:]])
    y = np.array([[float(v) for v in l.split(",")] for l in head_b[1:]])
    assert x.shape == y.shape, a.name
    scale = np.maximum(np.max(np.abs(y), axis=0), 1e-300)
    assert np.all(np.abs(x - y) <= 2e-5 * scale), f"{a.name}: values differ"


def test_committed_tables_are_reproduced_by_the_command(tmp_path):
    out = tmp_path / "modes"
    run = subprocess.run([sys.executable, "-m", "models.structure", "modes", "--out", str(out)],
                         capture_output=True, text=True, cwd=ROOT)
    assert run.returncode == 0, run.stderr
    assert "first bending frequency" in run.stdout and run.stderr == ""
    committed = sorted(p.name for p in MODES_DIR.iterdir())
    assert sorted(p.name for p in out.iterdir()) == committed
    for name in committed:
        if name.endswith(".csv"):
            _assert_same_csv(out / name, MODES_DIR / name)
    strip = lambda p: [l for l in p.read_text().splitlines() if not l.startswith("command")]
    assert strip(out / "modes.toml") == strip(MODES_DIR / "modes.toml")
    assert (out / "fig3_modes.png").stat().st_size > 20_000
    assert sum((MODES_DIR / n).stat().st_size for n in committed if n.endswith(".csv")) < 600_000


def test_loader_round_trip_and_layout(vehicle, tmp_path):
    t = compute_mode_tables(vehicle, fills=np.linspace(1.0, 0.0, 11))
    write_mode_tables(t, tmp_path)
    r = load_mode_tables(tmp_path)
    nf, nm, nn = 11, vehicle.fem.n_modes, len(mesh(vehicle))
    assert r.freq_hz.shape == (2, nf, nm) and r.phi_nodes.shape == (2, nf, nm, nn)
    assert r.phi_points.shape == (2, nf, nm, 4) and r.moment_N_m.shape == (2, nf, nm, len(vehicle.stations.loads_x_m))
    assert r.point_names == ("gimbal", "hns", "fins", "rcs") and r.planes == ("pitch", "yaw")
    for name in ("fill", "burn_time_s", "mass_kg", "x_cg_m", "Iyy_kg_m2", "freq_hz", "omega_rad_s", "zeta",
                 "modal_mass_kg", "point_x_m", "loads_x_m", "node_x_m"):
        np.testing.assert_allclose(getattr(r, name), getattr(t, name), rtol=1e-9, err_msg=name)
    for name in ("phi_points", "sigma_points", "theta_points", "moment_N_m", "shear_N", "phi_nodes", "sigma_nodes"):
        a, b = getattr(r, name), getattr(t, name)
        assert np.max(np.abs(a - b)) <= 1e-5 * np.max(np.abs(b)), name
        assert isinstance(a, np.ndarray) and a.dtype == np.float64
    np.testing.assert_allclose(r.burn_time_s, (1 - r.fill) * vehicle.loaded_propellant_kg / vehicle.engine.mass_flow_kg_s)
    np.testing.assert_allclose(r.freq_hz[0], r.freq_hz[1])          # axisymmetric: yaw = pitch
    assert r.meta["axisymmetric"] is True
    # points are nodes: the point values are the node values there
    for q, x in enumerate(r.point_x_m):
        k = int(np.argmin(np.abs(r.node_x_m - x)))
        np.testing.assert_allclose(r.phi_points[..., q], r.phi_nodes[..., k], rtol=1e-5, atol=1e-9)
    # and the fixed-fill pieces agree with a direct solution
    direct = solve_modes(beam_model(vehicle, 0.4), 6).freq_hz
    np.testing.assert_allclose(r.freq_hz[0, 6], direct, rtol=1e-9)


def test_shapes_at_interpolates_the_body_shapes():
    t = load_mode_tables(MODES_DIR)
    phi, sigma = shapes_at(t, t.node_x_m)
    np.testing.assert_allclose(phi, t.phi_nodes, atol=1e-12)
    np.testing.assert_allclose(sigma, t.sigma_nodes, atol=1e-12)
    x = 0.5 * (t.node_x_m[1:] + t.node_x_m[:-1])            # element midpoints
    phi, sigma = shapes_at(t, x)
    assert phi.shape == (2, len(t.fill), t.n_modes, len(x))
    # the interpolated slope is the derivative of the interpolated translation
    dx = 1e-6
    dphi = (shapes_at(t, x + dx)[0] - shapes_at(t, x - dx)[0]) / (2 * dx)
    np.testing.assert_allclose(dphi, sigma, atol=1e-7 * np.max(np.abs(sigma)))
    # and the midpoint translation is within the range spanned by the neighbours' Hermite data
    lin = 0.5 * (t.phi_nodes[..., 1:] + t.phi_nodes[..., :-1])
    assert np.max(np.abs(phi - lin)) < 0.05 * np.max(np.abs(t.phi_nodes))
    with pytest.raises(ValueError):
        shapes_at(t, [14.0])


# -- bad input ----------------------------------------------------------------------------------
TEXT = VEHICLE.read_text()

BAD = [
    ("gimbal_x_m = 1.30 ", "# removed ", "'engine.gimbal_x_m': missing"),
    ('mass_kg = 30.0 ', 'mass_kg = "thirty" ', ("'lumped[0].mass_kg': expected a number: a mass in (0, 1e+07] kg", "got 'thirty'")),
    ('mass_kg = 30.0 ', 'mass_kg = -30.0 ', ("'lumped[0].mass_kg': expected a number: a mass in (0, 1e+07] kg", "got -30.0")),
    ("ei_N_m2 = 1.011e8 ", "ei_N_m2 = -1.011e8 ", "'section[0].ei_N_m2': expected a number: a bending stiffness in (0, 1e+14] N m^2"),
    ("kga_N = 1.218e8 ", "kga_N = 0.0 ", "'section[1].kga_N': expected a number: a shear stiffness in (0, 1e+13] N"),
    ("hns_x_m = 9.60 ", "hns_x_m = 14.0 ", "'stations.hns_x_m': expected a number in [0, 13.5], got 14.0"),
    ("x_m = 0.05\n", "x_m = -0.05\n", "'lumped[0].x_m': expected a number in [0, 13.5]"),
    ("loads_x_m = [1.30,", "loads_x_m = [13.5,", "'stations.loads_x_m'"),
    ("hns_x_m = 9.60 ", "hsn_x_m = 9.60 ", "'stations.hns_x_m': missing; expected a number in [0, 13.5] (found unknown key 'stations.hsn_x_m')"),
    ("x_start_m = 6.55\n", "x_start_m = 6.60\n", "'section[2].x_start_m': expected 6.55"),
    ("loaded_mass_kg = 1710.0 ", "loaded_mass_kg = 1800.0 ", "'tanks.lox.loaded_mass_kg': expected a number <="),
    ("loaded_mass_kg = 300.0 ", "loaded_mass_kg = 280.0 ", "'tanks.lox.loaded_mass_kg': expected a LOX/LH2 loaded mass ratio"),
    ('element = "timoshenko"', 'element = "bernoulli"', "'fem.element': expected one of"),
    ("[damping]\n", "[aero]\ncd = 0.4\n\n[damping]\n", "'aero': unknown key"),
    ("[geometry]\n", "[geometry\n", "not valid TOML"),
    ("ascent_protected_reserve_kg = 145.0 ", "ascent_protected_reserve_kg = 10.0 ",
     "'mission.ascent_protected_reserve_kg': expected at least propellant_gauge_error_kg (20 kg"),
    ("ascent_protected_reserve_kg = 145.0 ", "ascent_protected_reserve_kg = 1800.0 ",
     "'mission.ascent_protected_reserve_kg': expected boostback + landing propellant + the protected reserve below"),
    ("propellant_gauge_error_kg = 20.0 ", "propellant_gauge_error_kg = -1.0 ",
     "'mission.propellant_gauge_error_kg': expected"),
    ("ascent_protected_reserve_kg = 145.0 ", "ascnt_protected_reserve_kg = 145.0 ",
     "'mission.ascent_protected_reserve_kg': missing"),
]


@pytest.mark.parametrize("old,new,message", BAD, ids=[str(b[2])[:40] for b in BAD])
def test_bad_vehicle_input_is_one_line_naming_file_and_key(tmp_path, old, new, message):
    assert old in TEXT, "the test no longer matches the vehicle file"
    path = tmp_path / "bad.toml"
    path.write_text(TEXT.replace(old, new, 1))
    with pytest.raises(InputError) as err:
        load_vehicle(path)
    text = str(err.value)
    assert "\n" not in text and text.startswith(str(path)), text
    for part in message if isinstance(message, tuple) else (message,):
        assert part in text, text


def test_cli_bad_vehicle_exit_2_one_line_no_output(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(TEXT.replace("ei_N_m2 = 1.011e8 ", "ei_N_m2 = -1.011e8 ", 1))
    out = tmp_path / "out"
    run = subprocess.run([sys.executable, "-m", "models.structure", "modes", "--out", str(out), "--vehicle", str(path)],
                         capture_output=True, text=True, cwd=ROOT)
    assert run.returncode == 2 and run.stdout == ""
    assert run.stderr.count("\n") == 1 and run.stderr.startswith(f"error: {path}: key 'section[0].ei_N_m2'")
    assert not out.exists()


def test_cli_missing_vehicle_file(tmp_path, capsys):
    assert main(["modes", "--out", str(tmp_path / "o"), "--vehicle", str(tmp_path / "none.toml")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and "file not found" in err and err.count("\n") == 1
    assert not (tmp_path / "o").exists()
    (tmp_path / "file").write_text("x")
    assert main(["modes", "--out", str(tmp_path / "file")]) == 2
    assert "--out: expected a directory" in capsys.readouterr().err
    assert main(["beam", "--length", "1", "--ei", "1", "--mass-per-length", "1", "--elements", "2", "--modes", "9"]) == 2
    assert "--modes" in capsys.readouterr().err
