"""The vehicle at a propellant fill: mass distribution, rigid-body mass properties, beam model.

``fill`` is the remaining fraction of the loaded (usable) propellant, 1 at lift-off down to 0;
both tanks drain together at the engine mixture ratio, so each tank holds ``fill`` times its
loaded mass. The propellant settles at the aft end of its tank (thrust acceleration toward the
nose) and is treated as mass attached to the tank walls up to the liquid level (no slosh: a
slosh model would replace part of it by pendulums). Its line density follows the tank's cross
section ``rho pi r(x)^2``, including the elliptical domes; its slices carry the rotary inertia of
solid discs (``rho pi r^4 / 4`` per metre about a transverse axis, twice that about the axis),
a frozen-propellant convention, also for roll.

One mass distribution feeds both the rigid-body mass properties (:func:`mass_properties`,
closed-form integrals of the line density) and the finite-element model (:func:`beam_model`,
Gauss quadrature of the same density with the element shape functions), so the FEM mass
matrix carries exactly the same rigid-body mass, centre of mass and pitch inertia.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.polynomial import Polynomial

from .beam import BeamModel, LineDensity, PointMass, assemble
from .vehicle import Tank, Vehicle

__all__ = [
    "PLANES", "MassProperties", "tank_level_m", "tank_density", "line_density", "point_masses",
    "mesh", "beam_model", "mass_properties",
]

PLANES = ("pitch", "yaw")
_SNAP_M = 0.005     # key stations closer than this share one node


# -- propellant -------------------------------------------------------------------------------
def _tank_volume_below(tank: Tank, z: float) -> float:
    """Volume (m^3) below the height ``z`` above the aft dome apex."""
    r2, h, lc = tank.radius_m ** 2, tank.dome_height_m, tank.cylinder_length_m
    z = min(max(z, 0.0), 2 * h + lc)
    v = 0.0
    if h > 0.0:
        zb = min(z, h)
        v += math.pi * r2 / h ** 2 * (h * zb ** 2 - zb ** 3 / 3.0)
    zc = min(max(z - h, 0.0), lc)
    v += math.pi * r2 * zc
    zt = max(z - h - lc, 0.0)
    if h > 0.0 and zt > 0.0:
        v += math.pi * r2 * (zt - zt ** 3 / (3.0 * h ** 2))
    return v


def tank_level_m(tank: Tank, mass_kg: float) -> float:
    """Station (m) of the liquid surface when the tank holds ``mass_kg`` (settled aft)."""
    volume = mass_kg / tank.density_kg_m3
    height = tank.x_top_m - tank.x_bottom_m
    if volume <= 0.0:
        return tank.x_bottom_m
    if volume >= tank.volume_m3 * (1.0 - 1e-15):
        return tank.x_top_m
    from scipy.optimize import brentq     # (here: the flight's imports need no optimiser)

    z = brentq(lambda s: _tank_volume_below(tank, s) - volume, 0.0, height, xtol=1e-13, rtol=1e-15)
    return tank.x_bottom_m + z


def tank_density(tank: Tank, mass_kg: float) -> LineDensity:
    """Line density of ``mass_kg`` of propellant settled in ``tank`` (polynomial pieces)."""
    if mass_kg <= 0.0:
        return LineDensity.empty()
    level = tank_level_m(tank, mass_kg)
    rho, r2, h = tank.density_kg_m3, tank.radius_m ** 2, tank.dome_height_m
    x0 = tank.x_bottom_m
    x1 = x0 + h
    x2 = x1 + tank.cylinder_length_m
    pieces = []
    s = Polynomial([0.0, 1.0])
    if h > 0.0 and level > x0:            # aft dome: r^2 = R^2 (2 h u - u^2) / h^2, u = x - x0
        u = s - x0
        pieces.append((x0, min(level, x1), r2 / h ** 2 * (2 * h * u - u * u)))
    if level > x1:                          # cylinder
        pieces.append((x1, min(level, x2), Polynomial([r2])))
    if h > 0.0 and level > x2:            # forward dome: r^2 = R^2 (1 - u^2 / h^2), u = x - x2
        u = s - x2
        pieces.append((x2, level, r2 * (1.0 - u * u / h ** 2)))
    out = LineDensity.empty()
    for a, b, area_r2 in pieces:
        if b <= a:
            continue
        mu = rho * math.pi * area_r2
        j = rho * math.pi * area_r2 * area_r2 / 4.0
        out = out + LineDensity((a,), (b,), (tuple(mu.coef),), (tuple(j.coef),), (tuple(2.0 * j.coef),))
    return out


def _check_fill(fill: float) -> float:
    fill = float(fill)
    if not (0.0 <= fill <= 1.0):
        raise ValueError(f"fill must be in [0, 1], got {fill}")
    return fill


def line_density(vehicle: Vehicle, fill: float, rotary_inertia: bool = True) -> LineDensity:
    """Distributed mass of the structure plus the propellant at ``fill``.

    ``rotary_inertia=False`` drops the transverse rotary inertia of the slices (``j = 0``), as
    in the classical Euler-Bernoulli beam; the roll density is kept.
    """
    fill = _check_fill(fill)
    out = LineDensity.empty()
    for sec in vehicle.sections:
        mu = sec.mass_per_length_kg_m
        out = out + LineDensity.uniform(sec.x_start_m, sec.x_end_m, mu, mu * sec.radius_m ** 2 / 2.0,
                                        mu * sec.radius_m ** 2)
    for tank in vehicle.tanks:
        out = out + tank_density(tank, fill * tank.loaded_mass_kg)
    if not rotary_inertia:
        out = LineDensity(out.x_start_m, out.x_end_m, out.mu, tuple((0.0,) for _ in out.j), out.j_roll)
    return out


def point_masses(vehicle: Vehicle, plane: str = "pitch") -> tuple:
    """The lumped items as :class:`PointMass` for ``plane`` ("pitch": ``Iyy``, "yaw": ``Izz``)."""
    if plane not in PLANES:
        raise ValueError(f"plane must be one of {PLANES}, got {plane!r}")
    return tuple(PointMass(i.mass_kg, i.x_m, i.attach_x_m,
                           i.Iyy_kg_m2 if plane == "pitch" else i.Izz_kg_m2) for i in vehicle.lumped)


# -- mesh and model -----------------------------------------------------------------------------
def _key_stations(vehicle: Vehicle) -> np.ndarray:
    length = vehicle.geometry.length_m
    pts = [0.0, length]
    pts += [s.x_start_m for s in vehicle.sections]
    pts += [i.attach_x_m for i in vehicle.lumped]
    pts += list(vehicle.stations.points.values())
    pts += list(vehicle.stations.loads_x_m)
    for t in vehicle.tanks:
        pts += [t.x_bottom_m, t.x_bottom_m + t.dome_height_m, t.x_top_m - t.dome_height_m, t.x_top_m]
    pts = np.sort(np.asarray(pts, dtype=float))
    keep = [pts[0]]
    for p in pts[1:]:
        if p - keep[-1] > _SNAP_M:
            keep.append(p)
    if keep[-1] != length:
        keep[-1] = length
    return np.asarray(keep)


def mesh(vehicle: Vehicle, max_element_length_m: float | None = None) -> np.ndarray:
    """Node stations: every key station (section joints, attachment points, the 6-DoF points,
    the load stations, tank dome joints) plus equal subdivisions no longer than
    ``max_element_length_m`` (default ``vehicle.fem.max_element_length_m``)."""
    h = vehicle.fem.max_element_length_m if max_element_length_m is None else max_element_length_m
    keys = _key_stations(vehicle)
    nodes = [keys[0]]
    for a, b in zip(keys[:-1], keys[1:]):
        n = max(1, int(math.ceil((b - a) / h - 1e-9)))
        nodes.extend(a + (b - a) * np.arange(1, n + 1) / n)
    return np.asarray(nodes)


def _nearest(nodes: np.ndarray, x: float) -> float:
    return float(nodes[int(np.argmin(np.abs(nodes - x)))])


def beam_model(vehicle: Vehicle, fill: float, plane: str = "pitch", *, element: str | None = None,
               rotary_inertia: bool | None = None, max_element_length_m: float | None = None) -> BeamModel:
    """The free-free beam model (K, M) of the vehicle at ``fill`` in ``plane``.

    ``element``, ``rotary_inertia`` and ``max_element_length_m`` default to ``vehicle.fem``.
    Lumped items are attached at the node nearest their ``attach_x_m`` (a key station, so exact
    to 5 mm) with their true offset.
    """
    element = vehicle.fem.element if element is None else element
    rotary = vehicle.fem.rotary_inertia if rotary_inertia is None else rotary_inertia
    nodes = mesh(vehicle, max_element_length_m)
    mids = 0.5 * (nodes[:-1] + nodes[1:])
    ei = np.empty(len(mids))
    kga = np.empty(len(mids))
    for sec in vehicle.sections:
        inside = (mids >= sec.x_start_m) & (mids <= sec.x_end_m)
        ei[inside] = sec.ei_N_m2 if plane == "pitch" else sec.ei_yaw_N_m2
        kga[inside] = sec.kga_N if plane == "pitch" else sec.kga_yaw_N
    if element == "euler-bernoulli":
        kga[:] = np.inf
    elif element != "timoshenko":
        raise ValueError(f"element must be 'timoshenko' or 'euler-bernoulli', got {element!r}")
    points = tuple(PointMass(p.mass_kg, p.x_m, _nearest(nodes, p.attach_x_m), p.inertia_kg_m2)
                   for p in point_masses(vehicle, plane))
    return assemble(nodes, ei, kga, line_density(vehicle, fill, rotary), points)


# -- rigid-body mass properties -----------------------------------------------------------------
@dataclass(frozen=True)
class MassProperties:
    """Rigid-body mass properties at a fill (body axes: x toward the nose, inertias about the
    centre of mass; ``Ixx`` roll, ``Iyy`` pitch, ``Izz`` yaw)."""

    fill: float
    mass_kg: float
    x_cg_m: float
    Ixx_kg_m2: float
    Iyy_kg_m2: float
    Izz_kg_m2: float
    propellant_kg: float
    lox_kg: float
    lh2_kg: float


def mass_properties(vehicle: Vehicle, fill: float) -> MassProperties:
    """Mass, centre of mass and inertias of the vehicle at ``fill`` (closed-form integrals).

    Parameters
    ----------
    vehicle : Vehicle
    fill : float
        Remaining propellant fraction in [0, 1].

    Returns
    -------
    MassProperties
    """
    fill = _check_fill(fill)
    dens = line_density(vehicle, fill, rotary_inertia=True)
    m0, m1, m2 = (dens.moments(k) for k in (0, 1, 2))
    jt = dens.moments(0, "j")
    jr = dens.moments(0, "j_roll")
    mass = m0 + sum(i.mass_kg for i in vehicle.lumped)
    first = m1 + sum(i.mass_kg * i.x_m for i in vehicle.lumped)
    second = m2 + sum(i.mass_kg * i.x_m ** 2 for i in vehicle.lumped)
    x_cg = first / mass
    transfer = second - mass * x_cg ** 2
    iyy = transfer + jt + sum(i.Iyy_kg_m2 for i in vehicle.lumped)
    izz = transfer + jt + sum(i.Izz_kg_m2 for i in vehicle.lumped)
    ixx = jr + sum(i.Ixx_kg_m2 for i in vehicle.lumped)
    lox, lh2 = (fill * t.loaded_mass_kg for t in vehicle.tanks)
    return MassProperties(fill=fill, mass_kg=mass, x_cg_m=x_cg, Ixx_kg_m2=ixx, Iyy_kg_m2=iyy,
                          Izz_kg_m2=izz, propellant_kg=lox + lh2, lox_kg=lox, lh2_kg=lh2)
