"""The vehicle file (TOML) -> a validated, frozen :class:`Vehicle`.

Every value is checked as it is read (``models.config``): a missing key, a wrong type, a
negative mass or stiffness, a station outside the body, a gap between structural sections or
an over-filled tank raise :class:`models.config.InputError` with a one-line message naming the
file and the key. Unknown keys are errors too (a misspelt key is never silently ignored).

Tables of the file (all SI; stations ``x_m`` from the aft end of the structure, toward the
nose; see ``data/vehicle/callisto.toml`` for the reference vehicle and its sources):

``name`` (string), ``[geometry]``, ``[[section]]`` (structural sections from x = 0 to the nose,
contiguous), ``[[lumped]]`` (rigid items), ``[tanks.lox]``, ``[tanks.lh2]``, ``[engine]``,
``[stations]``, ``[damping]``, ``[mission]``, ``[fem]``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from models import quantities as Q
from models.config import InputError, Table, load_toml

__all__ = [
    "Geometry", "Section", "Lumped", "Tank", "Engine", "Stations", "Damping", "Mission",
    "FemSettings", "Vehicle", "load_vehicle", "DEFAULT_VEHICLE", "G0_M_S2", "P0_PA",
]

G0_M_S2 = 9.80665          # standard gravity (ISO 80000-3), for Isp and thrust-to-weight
P0_PA = 101325.0           # sea-level standard pressure (US 1976), for the sea-level thrust

DEFAULT_VEHICLE = Path(__file__).resolve().parents[2] / "data" / "vehicle" / "callisto.toml"


@dataclass(frozen=True)
class Geometry:
    """Outer geometry and aerodynamic reference values."""

    length_m: float
    diameter_m: float
    reference_area_m2: float
    reference_length_m: float
    nose_length_m: float


@dataclass(frozen=True)
class Section:
    """A structural section with constant properties over ``[x_start_m, x_end_m]``.

    ``ei_N_m2``/``kga_N`` bend the pitch plane, ``ei_yaw_N_m2``/``kga_yaw_N`` the yaw plane
    (equal for an axisymmetric section). ``radius_m`` is the mean radius of the shell that
    carries the smeared mass ``mass_per_length_kg_m`` (for its rotary inertia as a thin shell:
    ``mu r^2 / 2`` per metre about a transverse axis, ``mu r^2`` about the vehicle axis).
    """

    name: str
    x_start_m: float
    x_end_m: float
    ei_N_m2: float
    ei_yaw_N_m2: float
    kga_N: float
    kga_yaw_N: float
    mass_per_length_kg_m: float
    radius_m: float

    @property
    def length_m(self) -> float:
        return self.x_end_m - self.x_start_m

    @property
    def mass_kg(self) -> float:
        return self.mass_per_length_kg_m * self.length_m


@dataclass(frozen=True)
class Lumped:
    """A rigid item: mass, centre of mass ``x_m``, the station where it is attached to the
    structure ``attach_x_m``, and its inertias about its own centre of mass (``Ixx`` about the
    vehicle axis, ``Iyy`` / ``Izz`` about the pitch / yaw axes)."""

    name: str
    mass_kg: float
    x_m: float
    attach_x_m: float
    Ixx_kg_m2: float
    Iyy_kg_m2: float
    Izz_kg_m2: float


@dataclass(frozen=True)
class Tank:
    """A propellant tank: a cylinder of inner radius ``radius_m`` closed by two elliptical
    domes of height ``dome_height_m``, from the aft dome apex ``x_bottom_m`` to the forward
    dome apex ``x_top_m``; the propellant settles aft (thrust acceleration toward the nose)."""

    name: str
    x_bottom_m: float
    x_top_m: float
    radius_m: float
    dome_height_m: float
    loaded_mass_kg: float
    density_kg_m3: float

    @property
    def area_m2(self) -> float:
        return math.pi * self.radius_m ** 2

    @property
    def cylinder_length_m(self) -> float:
        return self.x_top_m - self.x_bottom_m - 2.0 * self.dome_height_m

    @property
    def dome_volume_m3(self) -> float:
        return 2.0 / 3.0 * self.area_m2 * self.dome_height_m

    @property
    def volume_m3(self) -> float:
        return self.area_m2 * self.cylinder_length_m + 2.0 * self.dome_volume_m3

    @property
    def loaded_volume_m3(self) -> float:
        return self.loaded_mass_kg / self.density_kg_m3

    @property
    def ullage_fraction(self) -> float:
        """Gas volume at loading as a fraction of the tank volume."""
        return 1.0 - self.loaded_volume_m3 / self.volume_m3


@dataclass(frozen=True)
class Engine:
    """The engine: performance, throttle, gimbal, and its own mass properties (it is also one of
    the vehicle's lumped items, named ``engine``, rigidly attached at the gimbal: actuators
    locked, the usual basis of the bending modes; the 6-DoF adds the nozzle's gimbal motion)."""

    thrust_vac_N: float
    isp_vac_s: float
    nozzle_exit_area_m2: float
    mixture_ratio: float
    throttle_min: float
    throttle_max: float
    gimbal_x_m: float
    gimbal_range_deg: float
    mass_kg: float
    x_cg_m: float
    Ixx_kg_m2: float
    Iyy_kg_m2: float

    @property
    def mass_flow_kg_s(self) -> float:
        """Propellant mass flow at full (100 %) thrust: ``F_vac / (Isp_vac g0)``."""
        return self.thrust_vac_N / (self.isp_vac_s * G0_M_S2)

    @property
    def thrust_sl_N(self) -> float:
        """Thrust at 100 % at sea level: ``F_vac - p0 A_e``."""
        return self.thrust_vac_N - P0_PA * self.nozzle_exit_area_m2

    @property
    def cg_below_gimbal_m(self) -> float:
        return self.gimbal_x_m - self.x_cg_m


@dataclass(frozen=True)
class Stations:
    """Points of the 6-DoF on the structure (the gimbal is ``engine.gimbal_x_m``) and the
    stations where the modal bending moment and shear force are reported."""

    gimbal_x_m: float
    hns_x_m: float
    fins_x_m: float
    rcs_x_m: float
    loads_x_m: tuple

    @property
    def points(self) -> dict:
        """Named points, in the order of the mode tables: gimbal, hns, fins, rcs."""
        return {"gimbal": self.gimbal_x_m, "hns": self.hns_x_m, "fins": self.fins_x_m,
                "rcs": self.rcs_x_m}


@dataclass(frozen=True)
class Damping:
    """Structural damping ratio per bending mode: ``zeta[i]`` if given, else ``zeta_default``."""

    zeta_default: float
    zeta: tuple = ()

    def ratio(self, mode: int) -> float:
        """Damping ratio of bending mode ``mode`` (0-based)."""
        return self.zeta[mode] if mode < len(self.zeta) else self.zeta_default


@dataclass(frozen=True)
class Mission:
    """Propellant budget of the reference RTLS flight (design estimates, see the vehicle file)."""

    apogee_m: float
    ascent_propellant_kg: float
    boostback_propellant_kg: float
    landing_propellant_kg: float
    propellant_gauge_error_kg: float    # bound of the flight software's propellant estimate's error
    ascent_protected_reserve_kg: float  # kept above the return budgets by the ascent cut-off

    @property
    def ascent_cutoff_propellant_kg(self) -> float:
        """The gauge reading at which the ascent is cut at the latest (the flight-performance
        reserve rule): the return budgets plus the protected reserve."""
        return self.boostback_propellant_kg + self.landing_propellant_kg + self.ascent_protected_reserve_kg


@dataclass(frozen=True)
class FemSettings:
    """Settings of the structural model."""

    element: str                # "timoshenko" or "euler-bernoulli"
    rotary_inertia: bool
    max_element_length_m: float
    n_modes: int
    fill_points: int


@dataclass(frozen=True)
class Vehicle:
    """The validated vehicle. ``lumped`` includes the engine (item ``engine``)."""

    name: str
    source: str
    geometry: Geometry
    sections: tuple
    lumped: tuple
    tanks: tuple                # (lox, lh2)
    engine: Engine
    stations: Stations
    damping: Damping
    mission: Mission
    fem: FemSettings

    @property
    def loaded_propellant_kg(self) -> float:
        return sum(t.loaded_mass_kg for t in self.tanks)

    @property
    def dry_mass_kg(self) -> float:
        """Mass without the loaded (usable) propellant."""
        return sum(s.mass_kg for s in self.sections) + sum(i.mass_kg for i in self.lumped)

    @property
    def liftoff_mass_kg(self) -> float:
        return self.dry_mass_kg + self.loaded_propellant_kg

    def tank(self, name: str) -> Tank:
        for t in self.tanks:
            if t.name == name:
                return t
        raise KeyError(name)

    @property
    def full_throttle_burn_time_s(self) -> float:
        """Time to burn all the loaded propellant at 100 % thrust."""
        return self.loaded_propellant_kg / self.engine.mass_flow_kg_s

    def burn_time_s(self, fill):
        """Burn time at 100 % thrust from lift-off (fill 1) to ``fill``."""
        return (1.0 - fill) * self.full_throttle_burn_time_s

    @property
    def ascent_end_fill(self) -> float:
        """Fill at the end of the ascent burn of the reference flight."""
        return 1.0 - self.mission.ascent_propellant_kg / self.loaded_propellant_kg


# -- reading ------------------------------------------------------------------------------------
def _station(t: Table, key: str, length: float, **kw) -> float:
    return t.number(key, minimum=0.0, maximum=length, **kw)


def _geometry(top: Table) -> Geometry:
    t = top.table("geometry")
    g = Geometry(
        length_m=t.number("length_m", quantity=Q.LENGTH),
        diameter_m=t.number("diameter_m", quantity=Q.LENGTH),
        reference_area_m2=t.number("reference_area_m2", quantity=Q.AREA),
        reference_length_m=t.number("reference_length_m", quantity=Q.LENGTH),
        nose_length_m=t.number("nose_length_m", quantity=Q.LENGTH),
    )
    if g.nose_length_m >= g.length_m:
        raise t.error("nose_length_m", f"a number < length_m = {g.length_m:g}", g.nose_length_m)
    t.done()
    return g


def _sections(top: Table, length: float) -> tuple:
    out = []
    tables = top.tables("section")
    if not tables:
        raise top.error("section", "at least one [[section]]", [])
    x_prev = 0.0
    for t in tables:
        name = t.string("name")
        x0 = _station(t, "x_start_m", length)
        if abs(x0 - x_prev) > 1e-9:
            what = "0 (the first section starts at the aft end)" if not out else \
                f"{x_prev:g} (the end of section '{out[-1].name}': sections are contiguous)"
            raise t.error("x_start_m", what, x0)
        x1 = _station(t, "x_end_m", length)
        if x1 <= x0:
            raise t.error("x_end_m", f"a number > x_start_m = {x0:g}", x1)
        ei = t.number("ei_N_m2", quantity=Q.STIFFNESS)
        kga = t.number("kga_N", quantity=Q.SHEAR_STIFFNESS)
        out.append(Section(
            name=name, x_start_m=x0, x_end_m=x1, ei_N_m2=ei,
            ei_yaw_N_m2=t.number("ei_yaw_N_m2", quantity=Q.STIFFNESS, default=ei),
            kga_N=kga, kga_yaw_N=t.number("kga_yaw_N", quantity=Q.SHEAR_STIFFNESS, default=kga),
            mass_per_length_kg_m=t.number("mass_per_length_kg_m", positive=True, maximum=1.0e6),
            radius_m=t.number("radius_m", quantity=Q.LENGTH),
        ))
        t.done()
        x_prev = x1
    if abs(x_prev - length) > 1e-9:
        t = tables[-1]
        raise t.error("x_end_m", f"geometry.length_m = {length:g} (the last section ends at the nose)",
                      x_prev)
    return tuple(out)


def _lumped(top: Table, length: float) -> list:
    out = []
    names = set()
    for t in top.tables("lumped"):
        name = t.string("name")
        if name in names or name == "engine":
            raise t.error("name", "a unique name (the engine is given in [engine])", name)
        names.add(name)
        x = _station(t, "x_m", length)
        iyy = t.number("Iyy_kg_m2", quantity=Q.INERTIA_ITEM)
        out.append(Lumped(
            name=name, mass_kg=t.number("mass_kg", quantity=Q.MASS), x_m=x,
            attach_x_m=_station(t, "attach_x_m", length, default=x),
            Ixx_kg_m2=t.number("Ixx_kg_m2", quantity=Q.INERTIA_ITEM), Iyy_kg_m2=iyy,
            Izz_kg_m2=t.number("Izz_kg_m2", quantity=Q.INERTIA_ITEM, default=iyy),
        ))
        t.done()
    return out


def _tank(tanks: Table, name: str, length: float, diameter: float) -> Tank:
    t = tanks.table(name)
    x0 = _station(t, "x_bottom_m", length)
    x1 = _station(t, "x_top_m", length)
    if x1 <= x0:
        raise t.error("x_top_m", f"a number > x_bottom_m = {x0:g}", x1)
    radius = t.number("radius_m", quantity=Q.LENGTH, maximum=diameter / 2.0)
    h = t.number("dome_height_m", nonnegative=True)
    if x1 - x0 < 2.0 * h:
        raise t.error("dome_height_m", f"a number <= (x_top_m - x_bottom_m) / 2 = {(x1 - x0) / 2:g}", h)
    tank = Tank(name=name, x_bottom_m=x0, x_top_m=x1, radius_m=radius, dome_height_m=h,
                loaded_mass_kg=t.number("loaded_mass_kg", quantity=Q.MASS),
                density_kg_m3=t.number("density_kg_m3", quantity=Q.DENSITY))
    if tank.loaded_volume_m3 > tank.volume_m3:
        raise t.error("loaded_mass_kg", f"a number <= {tank.volume_m3 * tank.density_kg_m3:.6g} "
                      f"(the tank holds {tank.volume_m3:.6g} m^3)", tank.loaded_mass_kg)
    t.done()
    return tank


def _engine(top: Table, length: float) -> Engine:
    t = top.table("engine")
    tmin = t.number("throttle_min", positive=True, maximum=1.0)
    e = Engine(
        thrust_vac_N=t.number("thrust_vac_N", quantity=Q.THRUST),
        isp_vac_s=t.number("isp_vac_s", quantity=Q.ISP),
        nozzle_exit_area_m2=t.number("nozzle_exit_area_m2", quantity=Q.AREA),
        mixture_ratio=t.number("mixture_ratio", quantity=Q.MIXTURE_RATIO),
        throttle_min=tmin,
        throttle_max=t.number("throttle_max", minimum=tmin, maximum=1.5),
        gimbal_x_m=_station(t, "gimbal_x_m", length),
        gimbal_range_deg=t.number("gimbal_range_deg", positive=True, maximum=30.0),
        mass_kg=t.number("mass_kg", quantity=Q.MASS),
        x_cg_m=_station(t, "x_cg_m", length),
        Ixx_kg_m2=t.number("Ixx_kg_m2", quantity=Q.INERTIA_ITEM),
        Iyy_kg_m2=t.number("Iyy_kg_m2", quantity=Q.INERTIA_ITEM),
    )
    if e.thrust_sl_N <= 0.0:
        raise t.error("nozzle_exit_area_m2", f"a number < thrust_vac_N / p0 = {e.thrust_vac_N / P0_PA:g}",
                      e.nozzle_exit_area_m2)
    t.done()
    return e


def _stations(top: Table, length: float, gimbal: float) -> Stations:
    t = top.table("stations")
    loads = t.vector("loads_x_m", minimum=0.0, maximum=length)
    if loads.max() >= length:
        raise t.error("loads_x_m", f"stations < geometry.length_m = {length:g} (the cut is forward of the station)",
                      list(loads))
    if sorted(set(loads.tolist())) != loads.tolist():
        raise t.error("loads_x_m", "strictly increasing stations", list(loads))
    s = Stations(gimbal_x_m=gimbal, hns_x_m=_station(t, "hns_x_m", length),
                 fins_x_m=_station(t, "fins_x_m", length), rcs_x_m=_station(t, "rcs_x_m", length),
                 loads_x_m=tuple(float(v) for v in loads))
    t.done()
    return s


def _damping(top: Table) -> Damping:
    t = top.table("damping")
    d = Damping(zeta_default=t.number("zeta_default", positive=True, maximum=1.0),
                zeta=tuple(float(v) for v in t.vector("zeta", default=[], positive=True,
                                                      maximum=1.0, min_length=0)))
    t.done()
    return d


def _mission(top: Table, loaded: float) -> Mission:
    t = top.table("mission")
    m = Mission(apogee_m=t.number("apogee_m", positive=True, maximum=1.0e6),
                ascent_propellant_kg=t.number("ascent_propellant_kg", quantity=Q.MASS),
                boostback_propellant_kg=t.number("boostback_propellant_kg", nonnegative=True, maximum=1.0e7),
                landing_propellant_kg=t.number("landing_propellant_kg", nonnegative=True, maximum=1.0e7),
                propellant_gauge_error_kg=t.number("propellant_gauge_error_kg", nonnegative=True,
                                                   maximum=loaded),
                ascent_protected_reserve_kg=t.number("ascent_protected_reserve_kg", nonnegative=True,
                                                     maximum=loaded))
    total = m.ascent_propellant_kg + m.boostback_propellant_kg + m.landing_propellant_kg
    if total > loaded:
        raise t.error("ascent_propellant_kg", f"ascent + boostback + landing propellant <= the loaded "
                      f"propellant {loaded:g} kg; their sum is {total:g} kg, ascent", m.ascent_propellant_kg)
    if m.ascent_protected_reserve_kg < m.propellant_gauge_error_kg:
        raise t.error("ascent_protected_reserve_kg", "at least propellant_gauge_error_kg "
                      f"({m.propellant_gauge_error_kg:g} kg: the return budgets must hold whatever "
                      "the gauge's error)", m.ascent_protected_reserve_kg)
    if m.ascent_cutoff_propellant_kg >= loaded:
        raise t.error("ascent_protected_reserve_kg", "boostback + landing propellant + the protected "
                      f"reserve below the loaded propellant {loaded:g} kg; their sum is "
                      f"{m.ascent_cutoff_propellant_kg:g} kg, reserve", m.ascent_protected_reserve_kg)
    t.done()
    return m


def _fem(top: Table) -> FemSettings:
    t = top.table("fem")
    f = FemSettings(element=t.string("element", choices=("timoshenko", "euler-bernoulli")),
                    rotary_inertia=t.boolean("rotary_inertia"),
                    max_element_length_m=t.number("max_element_length_m", quantity=Q.LENGTH),
                    n_modes=t.integer("n_modes", minimum=1, maximum=30),
                    fill_points=t.integer("fill_points", minimum=2, maximum=1001))
    t.done()
    return f


def load_vehicle(path=DEFAULT_VEHICLE) -> Vehicle:
    """Read and validate a vehicle file.

    Parameters
    ----------
    path : str or Path
        The TOML file (default: the reference vehicle ``data/vehicle/callisto.toml``).

    Returns
    -------
    Vehicle

    Raises
    ------
    models.config.InputError
        One line naming the file and the key.
    """
    top = load_toml(path)
    name = top.string("name")
    geometry = _geometry(top)
    length = geometry.length_m
    sections = _sections(top, length)
    lumped = _lumped(top, length)
    tanks_t = top.table("tanks")
    tanks = (_tank(tanks_t, "lox", length, geometry.diameter_m),
             _tank(tanks_t, "lh2", length, geometry.diameter_m))
    tanks_t.done()
    engine = _engine(top, length)
    ratio = tanks[0].loaded_mass_kg / tanks[1].loaded_mass_kg
    if abs(ratio / engine.mixture_ratio - 1.0) > 0.01:
        raise InputError(f"{top.file}: key 'tanks.lox.loaded_mass_kg': expected a LOX/LH2 loaded mass ratio "
                         f"within 1 % of engine.mixture_ratio = {engine.mixture_ratio:g} (both tanks drain "
                         f"together), got {ratio:.6g}")
    lumped.insert(0, Lumped(name="engine", mass_kg=engine.mass_kg, x_m=engine.x_cg_m,
                            attach_x_m=engine.gimbal_x_m, Ixx_kg_m2=engine.Ixx_kg_m2,
                            Iyy_kg_m2=engine.Iyy_kg_m2, Izz_kg_m2=engine.Iyy_kg_m2))
    stations = _stations(top, length, engine.gimbal_x_m)
    damping = _damping(top)
    mission = _mission(top, sum(t.loaded_mass_kg for t in tanks))
    fem = _fem(top)
    top.done(others=("flight", "slosh"))   # [flight]: the 6-DoF's hardware tables, read by sim.vehicle; [slosh]: models.slosh
    return Vehicle(name=name, source=str(path), geometry=geometry, sections=sections,
                   lumped=tuple(lumped), tanks=tanks, engine=engine, stations=stations,
                   damping=damping, mission=mission, fem=fem)
