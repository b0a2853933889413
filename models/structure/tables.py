"""Mode tables across the propellant fill: computing, mode tracking, writing and reading.

For each plane (pitch, yaw) and each fill of a uniform grid from 1 (lift-off) to 0, the vehicle's
beam model is solved and its first ``n_modes`` bending modes are tabulated. Modes are *tracked*
from one fill to the next by the modal assurance criterion (MAC) on the nodal translations, so
that mode ``i`` of the table is the same physical mode at every fill (its frequency may cross
another's) and its sign never flips: at lift-off the modes are sorted by frequency with a
positive translation at the aft end (x = 0); at each next fill every tracked mode takes the
candidate of largest MAC (one-to-one assignment) and the sign that makes its translations
positively correlated with the previous fill's.

Files written by :func:`write_mode_tables` (all CSV numeric, ``#`` comment lines first):

``modes.toml``
    metadata: vehicle, settings, fill grid, planes, point names and stations, load stations,
    node count, conventions and units.
``mass_properties.csv``
    ``fill, burn_time_s, propellant_kg, lox_kg, lh2_kg, mass_kg, x_cg_m, Ixx_kg_m2, Iyy_kg_m2,
    Izz_kg_m2``: one row per fill.
``modes_pitch.csv``, ``modes_yaw.csv``
    one row per (fill, mode), fill-major: ``fill, burn_time_s, mode`` (1-based), ``freq_hz,
    omega_rad_s, zeta, modal_mass_kg`` (generalised form, unit translation at x = 0),
    ``mac_prev`` (MAC with the same mode at the previous fill, 1 at the first), then for each
    point P in (gimbal, hns, fins, rcs): ``phi_P_m`` (translation), ``sigma_P_rad`` (slope
    dphi/dx), ``theta_P_rad`` (cross-section rotation), then for each load station k:
    ``bm_k_N_m`` (bending moment), ``sf_k_N`` (shear force). Shapes and loads are per unit of the
    mass-normalised modal coordinate.
``shapes_pitch.csv``, ``shapes_yaw.csv``
    one row per (fill, mode): ``fill, mode, phi_0_m .. phi_{n-1}_m, sigma_0_rad ..
    sigma_{n-1}_rad`` at the FEM nodes of ``nodes.csv`` (``node, x_m``).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from models.config import InputError, load_csv, load_toml

from .layout import PLANES, beam_model, mass_properties
from .modal import generalised, internal_loads, mac, slopes, solve_modes
from .vehicle import Vehicle

__all__ = ["ModeTables", "compute_mode_tables", "write_mode_tables", "load_mode_tables",
           "track_modes", "shapes_at", "FORMAT", "MAC_MIN"]

FORMAT = "flexsim-modes-1"
MAC_MIN = 0.8           # below this between adjacent fills, tracking is ambiguous: refine the grid
_EXTRA = 4              # candidates computed beyond n_modes for tracking


@dataclass(frozen=True)
class ModeTables:
    """Modal data across the fill, as plain numpy arrays (plane index 0 = pitch, 1 = yaw).

    Shapes: ``nf`` fills, ``nm`` modes, ``npt`` points, ``ns`` load stations, ``nn`` nodes.
    """

    fill: np.ndarray                # (nf,) 1 -> 0, uniform
    burn_time_s: np.ndarray         # (nf,) at 100 % thrust from lift-off
    mass_kg: np.ndarray             # (nf,) rigid-body mass properties (models.structure.mass_properties)
    x_cg_m: np.ndarray
    Ixx_kg_m2: np.ndarray
    Iyy_kg_m2: np.ndarray
    Izz_kg_m2: np.ndarray
    propellant_kg: np.ndarray
    lox_kg: np.ndarray
    lh2_kg: np.ndarray
    freq_hz: np.ndarray             # (2, nf, nm)
    omega_rad_s: np.ndarray         # (2, nf, nm)
    zeta: np.ndarray                # (2, nf, nm)
    modal_mass_kg: np.ndarray       # (2, nf, nm) generalised form, unit translation at x = 0
    mac_prev: np.ndarray            # (2, nf, nm) MAC with the same mode at the previous fill
    point_names: tuple              # ("gimbal", "hns", "fins", "rcs")
    point_x_m: np.ndarray           # (npt,)
    phi_points: np.ndarray          # (2, nf, nm, npt) translation, m per unit modal coordinate
    sigma_points: np.ndarray        # (2, nf, nm, npt) slope dphi/dx, rad per unit modal coordinate
    theta_points: np.ndarray        # (2, nf, nm, npt) cross-section rotation
    loads_x_m: np.ndarray           # (ns,)
    moment_N_m: np.ndarray          # (2, nf, nm, ns)
    shear_N: np.ndarray             # (2, nf, nm, ns)
    node_x_m: np.ndarray            # (nn,)
    phi_nodes: np.ndarray           # (2, nf, nm, nn)
    sigma_nodes: np.ndarray         # (2, nf, nm, nn) slope dphi/dx
    planes: tuple = PLANES
    meta: dict = field(default_factory=dict, compare=False)

    @property
    def n_modes(self) -> int:
        return self.freq_hz.shape[2]

    def point(self, name: str) -> int:
        """Index of a named point in the ``*_points`` arrays."""
        return self.point_names.index(name)


# -- tracking -----------------------------------------------------------------------------------
def structure_digest(vehicle: Vehicle) -> str:
    """A hash of everything the mode tables are computed from: the validated structural
    vehicle (geometry, sections, lumped items, tanks, engine, stations, damping, propellant
    budget, FEM settings) without its name and file. Comments and layout of the file do not
    change it; any value that changes a table does."""
    import dataclasses
    import hashlib
    import json

    values = dataclasses.asdict(vehicle)
    values.pop("name")
    values.pop("source")
    for key in ("propellant_gauge_error_kg", "ascent_protected_reserve_kg"):
        values["mission"].pop(key)      # the flight software's cut-off policy: no table uses it
    text = json.dumps(values, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def track_modes(previous: np.ndarray, candidates: np.ndarray):
    """Match tracked modes to the candidates of the next fill.

    Parameters
    ----------
    previous : (n, k) translations of the k tracked modes at the previous fill.
    candidates : (n, c) translations of c >= k candidate modes at the new fill.

    Returns
    -------
    order : (k,) int, index of the candidate that continues each tracked mode.
    signs : (k,) +-1, to multiply the candidate by so that it correlates positively.
    mac_values : (k,) MAC of each match.
    """
    from scipy.optimize import linear_sum_assignment   # (here: the flight's imports need no optimiser)

    m = mac(previous, candidates)
    rows, cols = linear_sum_assignment(-m)
    order = cols[np.argsort(rows)]
    dots = np.einsum("ij,ij->j", previous, candidates[:, order])
    signs = np.where(dots < 0.0, -1.0, 1.0)
    return order, signs, m[np.arange(previous.shape[1]), order]


# -- computing ----------------------------------------------------------------------------------
def compute_mode_tables(vehicle: Vehicle, fills=None, n_modes: int | None = None) -> ModeTables:
    """Mode tables of ``vehicle`` on a fill grid.

    Parameters
    ----------
    vehicle : Vehicle
    fills : array, optional
        Decreasing fills, first 1.0 (default: ``vehicle.fem.fill_points`` uniform points 1 -> 0).
    n_modes : int, optional
        Bending modes per plane (default ``vehicle.fem.n_modes``).

    Raises
    ------
    RuntimeError
        If a mode cannot be tracked between adjacent fills (MAC < ``MAC_MIN``).
    """
    nm = vehicle.fem.n_modes if n_modes is None else n_modes
    fills = np.round(np.linspace(1.0, 0.0, vehicle.fem.fill_points), 12) if fills is None \
        else np.asarray(fills, float)
    if len(fills) < 2 or np.any(np.diff(fills) >= 0.0):
        raise ValueError("fills must be at least two, strictly decreasing")
    nf = len(fills)
    st = vehicle.stations
    pnames = tuple(st.points)
    px = np.array([st.points[p] for p in pnames])
    lx = np.array(st.loads_x_m)
    mp = [mass_properties(vehicle, f) for f in fills]
    out = {k: np.empty((2, nf, nm)) for k in ("freq_hz", "omega_rad_s", "zeta", "modal_mass_kg", "mac_prev")}
    nodes = beam_model(vehicle, fills[0]).x_m
    shp = (2, nf, nm)
    arr = {k: np.empty(shp + (len(px),)) for k in ("phi_points", "sigma_points", "theta_points")}
    arr.update({k: np.empty(shp + (len(lx),)) for k in ("moment_N_m", "shear_N")})
    arr.update({k: np.empty(shp + (len(nodes),)) for k in ("phi_nodes", "sigma_nodes")})
    zeta = np.array([vehicle.damping.ratio(i) for i in range(nm)])
    for p, plane in enumerate(PLANES):
        prev = None
        for j, f in enumerate(fills):
            model = beam_model(vehicle, f, plane)
            ncand = min(nm + _EXTRA, model.K.shape[0] - 2)
            modes = solve_modes(model, ncand)
            if prev is None:
                order, signs, macs = np.arange(nm), np.ones(nm), np.ones(nm)
            else:
                order, signs, macs = track_modes(prev, modes.translation)
                if macs.min() < MAC_MIN:
                    i = int(np.argmin(macs))
                    raise RuntimeError(f"{plane} mode {i + 1}: MAC {macs[i]:.3f} between fill "
                                       f"{fills[j - 1]:g} and {f:g} is below {MAC_MIN}: refine the fill grid")
            phi = modes.phi[:, order] * signs
            modes = type(modes)(modes.x_m, modes.omega_rad_s[order], phi, modes.rigid,
                                modes.rigid_omega_rad_s)
            prev = modes.translation
            gen = generalised(modes, 0.0)
            slope = slopes(model, modes)
            idx = [model.node(x) for x in px]
            moment, shear = internal_loads(model, modes, lx)
            out["freq_hz"][p, j] = modes.freq_hz
            out["omega_rad_s"][p, j] = modes.omega_rad_s
            out["zeta"][p, j] = zeta
            out["modal_mass_kg"][p, j] = gen.modal_mass_kg
            out["mac_prev"][p, j] = macs
            arr["phi_points"][p, j] = modes.translation[idx].T
            arr["sigma_points"][p, j] = slope[idx].T
            arr["theta_points"][p, j] = modes.rotation[idx].T
            arr["moment_N_m"][p, j] = moment.T
            arr["shear_N"][p, j] = shear.T
            arr["phi_nodes"][p, j] = modes.translation.T
            arr["sigma_nodes"][p, j] = slope.T
    e = vehicle.engine
    meta = {
        "structure_digest": structure_digest(vehicle),
        "vehicle_name": vehicle.name, "vehicle": vehicle.source, "element": vehicle.fem.element,
        "rotary_inertia": vehicle.fem.rotary_inertia,
        "max_element_length_m": vehicle.fem.max_element_length_m,
        "loaded_propellant_kg": vehicle.loaded_propellant_kg,
        "mass_flow_kg_s": e.mass_flow_kg_s, "ascent_end_fill": vehicle.ascent_end_fill,
        "axisymmetric": _axisymmetric(vehicle),
    }
    return ModeTables(
        fill=fills, burn_time_s=vehicle.burn_time_s(fills),
        mass_kg=np.array([m.mass_kg for m in mp]), x_cg_m=np.array([m.x_cg_m for m in mp]),
        Ixx_kg_m2=np.array([m.Ixx_kg_m2 for m in mp]), Iyy_kg_m2=np.array([m.Iyy_kg_m2 for m in mp]),
        Izz_kg_m2=np.array([m.Izz_kg_m2 for m in mp]),
        propellant_kg=np.array([m.propellant_kg for m in mp]),
        lox_kg=np.array([m.lox_kg for m in mp]), lh2_kg=np.array([m.lh2_kg for m in mp]),
        point_names=pnames, point_x_m=np.array([nodes[np.argmin(abs(nodes - x))] for x in px]),
        loads_x_m=np.array([nodes[np.argmin(abs(nodes - x))] for x in lx]), node_x_m=nodes,
        meta=meta, **out, **arr)


def _axisymmetric(v: Vehicle) -> bool:
    return all(s.ei_N_m2 == s.ei_yaw_N_m2 and s.kga_N == s.kga_yaw_N for s in v.sections) and \
        all(i.Iyy_kg_m2 == i.Izz_kg_m2 for i in v.lumped)


# -- writing ------------------------------------------------------------------------------------
_MP_COLUMNS = ("fill", "burn_time_s", "propellant_kg", "lox_kg", "lh2_kg", "mass_kg", "x_cg_m",
               "Ixx_kg_m2", "Iyy_kg_m2", "Izz_kg_m2")


def _mode_columns(points, n_loads) -> list:
    cols = ["fill", "burn_time_s", "mode", "freq_hz", "omega_rad_s", "zeta", "modal_mass_kg", "mac_prev"]
    for p in points:
        cols += [f"phi_{p}_m", f"sigma_{p}_rad", f"theta_{p}_rad"]
    for k in range(n_loads):
        cols += [f"bm_{k}_N_m", f"sf_{k}_N"]
    return cols


def _shape_columns(n_nodes) -> list:
    return ["fill", "mode"] + [f"phi_{i}_m" for i in range(n_nodes)] + [f"sigma_{i}_rad" for i in range(n_nodes)]


def _write_csv(path: Path, header_lines, columns, rows, fmt):
    with open(path, "w", newline="") as fh:
        for line in header_lines:
            fh.write(f"# {line}\n")
        fh.write(",".join(columns) + "\n")
        for row in rows:
            fh.write(",".join(f(v) for f, v in zip(fmt, row)) + "\n")


def _g(digits):
    return lambda v: format(float(v), f".{digits}g")


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    return repr(float(v))


_CONVENTIONS = {
    "x": "station from the aft end of the structure (x = 0) toward the nose, m",
    "fill": "remaining fraction of the loaded propellant, 1 at lift-off to 0; both tanks drain at the mixture ratio",
    "burn_time": "time from lift-off to the fill at 100 % thrust (mass flow of engine.thrust_vac_N and isp_vac_s)",
    "normalisation": "mass-normalised modes, phi^T M phi = 1 (Eq. 9); shapes and loads per unit modal coordinate",
    "phi": "lateral translation in the plane (pitch: along z_B, yaw: along y_B)",
    "sigma": "slope dphi/dx of the translation (equals theta for Euler-Bernoulli elements)",
    "theta": "rotation of the cross-section (Timoshenko: sigma - theta is the shear strain); what a gyro or the gimbal sees",
    "sign": "phi(x = 0) > 0 at fill 1; modes tracked by MAC between adjacent fills: no flips in order or sign",
    "modal_mass": "generalised form (Eqs. 7-8) with unit translation at x = 0: m_i = 1 / phi_i(0)^2, k_i = omega_i^2 m_i",
    "loads": "bending moment M = EI dtheta/dx and shear V = kGA (dv/dx - theta) of the section just forward of the station, exerted by the forward part",
    "body_axes": "the 6-DoF maps: pitch rotation about y_B = -sigma (or -theta), yaw rotation about z_B = +sigma",
}


def write_mode_tables(tables: ModeTables, directory, command: str = "") -> list:
    """Write the tables (and nothing else) into ``directory`` (created if needed).

    Returns the list of written paths.
    """
    d = Path(directory)
    d.mkdir(parents=True, exist_ok=True)
    t = tables
    written = []
    nf, nm = len(t.fill), t.n_modes
    meta = dict(t.meta)
    lines = [f'format = "{FORMAT}"']
    if command:
        lines.append(f"command = {_toml_value(command)}")
    for k in ("structure_digest", "vehicle_name", "vehicle", "element", "rotary_inertia", "max_element_length_m",
              "axisymmetric", "loaded_propellant_kg", "mass_flow_kg_s", "ascent_end_fill"):
        if k in meta:
            lines.append(f"{k} = {_toml_value(meta[k])}")
    lines += [
        f"planes = {_toml_value(' '.join(t.planes))}",
        f"n_modes = {nm}",
        f"fill = {_toml_value([float(f) for f in t.fill])}",
        f"loads_x_m = {_toml_value(t.loads_x_m)}",
        f"n_nodes = {len(t.node_x_m)}",
        "",
        "[points_x_m]     # the 6-DoF's points, in table order",
    ] + [f"{n} = {_toml_value(x)}" for n, x in zip(t.point_names, t.point_x_m)] + [
        "",
        "[conventions]",
    ] + [f"{k} = {_toml_value(v)}" for k, v in _CONVENTIONS.items()]
    (d / "modes.toml").write_text("# Mode tables written by models.structure (see docs/structure.md)\n"
                                  + "\n".join(lines) + "\n")
    written.append(d / "modes.toml")

    rows = [[t.fill[j], t.burn_time_s[j], t.propellant_kg[j], t.lox_kg[j], t.lh2_kg[j], t.mass_kg[j],
             t.x_cg_m[j], t.Ixx_kg_m2[j], t.Iyy_kg_m2[j], t.Izz_kg_m2[j]] for j in range(nf)]
    _write_csv(d / "mass_properties.csv", ["rigid-body mass properties per fill (inertias about the centre of mass)"],
               _MP_COLUMNS, rows, [_g(10)] * len(_MP_COLUMNS))
    written.append(d / "mass_properties.csv")

    nodes_rows = [[i, x] for i, x in enumerate(t.node_x_m)]
    _write_csv(d / "nodes.csv", ["FEM node stations"], ("node", "x_m"), nodes_rows, [str, _g(12)])
    written.append(d / "nodes.csv")

    cols = _mode_columns(t.point_names, len(t.loads_x_m))
    for p, plane in enumerate(t.planes):
        head = [f"{plane}-plane bending modes, one row per (fill, mode)",
                "points: " + ", ".join(f"{n} x = {x:g} m" for n, x in zip(t.point_names, t.point_x_m)),
                "load stations: " + ", ".join(f"{k}: x = {x:g} m" for k, x in enumerate(t.loads_x_m))]
        rows = []
        for j in range(nf):
            for i in range(nm):
                row = [t.fill[j], t.burn_time_s[j], i + 1, t.freq_hz[p, j, i], t.omega_rad_s[p, j, i],
                       t.zeta[p, j, i], t.modal_mass_kg[p, j, i], t.mac_prev[p, j, i]]
                for q in range(len(t.point_names)):
                    row += [t.phi_points[p, j, i, q], t.sigma_points[p, j, i, q], t.theta_points[p, j, i, q]]
                for k in range(len(t.loads_x_m)):
                    row += [t.moment_N_m[p, j, i, k], t.shear_N[p, j, i, k]]
                rows.append(row)
        fmt = [_g(10), _g(10), str] + [_g(10)] * 5 + [_g(8)] * (len(cols) - 8)
        _write_csv(d / f"modes_{plane}.csv", head, cols, rows, fmt)
        written.append(d / f"modes_{plane}.csv")

        scols = _shape_columns(len(t.node_x_m))
        rows = [[t.fill[j], i + 1, *t.phi_nodes[p, j, i], *t.sigma_nodes[p, j, i]]
                for j in range(nf) for i in range(nm)]
        _write_csv(d / f"shapes_{plane}.csv", [f"{plane}-plane mode shapes at the nodes of nodes.csv"],
                   scols, rows, [_g(10), str] + [_g(6)] * (len(scols) - 2))
        written.append(d / f"shapes_{plane}.csv")
    return written


# -- reading ------------------------------------------------------------------------------------
def load_mode_tables(directory) -> ModeTables:
    """Read the tables written by :func:`write_mode_tables` (e.g. ``data/modes``).

    Returns
    -------
    ModeTables
        Plain numpy arrays; plane index 0 = pitch, 1 = yaw; mode index 0 = mode 1.

    Raises
    ------
    models.config.InputError
        Missing or malformed files (one line naming the file and key or column).
    """
    d = Path(directory)
    top = load_toml(d / "modes.toml")
    fmt = top.string("format")
    if fmt != FORMAT:
        raise top.error("format", f'"{FORMAT}"', fmt)
    meta = {}
    for k in ("command", "structure_digest", "vehicle_name", "vehicle", "element"):
        if top.has(k):
            meta[k] = top.string(k)
    for k in ("rotary_inertia", "axisymmetric"):
        if top.has(k):
            meta[k] = top.boolean(k)
    for k in ("max_element_length_m", "loaded_propellant_kg", "mass_flow_kg_s", "ascent_end_fill"):
        if top.has(k):
            meta[k] = top.number(k)
    planes = top.string("planes")
    if tuple(planes.split()) != PLANES:
        raise top.error("planes", f'"{" ".join(PLANES)}"', planes)
    nm = top.integer("n_modes", minimum=1)
    fill = top.vector("fill", min_length=2)
    lx = top.vector("loads_x_m", min_length=0)
    nn = top.integer("n_nodes", minimum=2)
    pt = top.table("points_x_m")
    points = list(pt.data)
    px = np.array([pt.number(name) for name in points])
    pt.done()
    top.table("conventions")
    top.done()
    nf = len(fill)

    mp = load_csv(d / "mass_properties.csv", _MP_COLUMNS)
    _check_rows(d / "mass_properties.csv", mp["fill"], nf)
    nodes = load_csv(d / "nodes.csv", ("node", "x_m"))
    _check_rows(d / "nodes.csv", nodes["x_m"], nn)

    cols = _mode_columns(points, len(lx))
    shp = (2, nf, nm)
    out = {k: np.empty(shp) for k in ("freq_hz", "omega_rad_s", "zeta", "modal_mass_kg", "mac_prev")}
    arr = {k: np.empty(shp + (len(points),)) for k in ("phi_points", "sigma_points", "theta_points")}
    arr.update({k: np.empty(shp + (len(lx),)) for k in ("moment_N_m", "shear_N")})
    arr.update({k: np.empty(shp + (nn,)) for k in ("phi_nodes", "sigma_nodes")})
    for p, plane in enumerate(PLANES):
        path = d / f"modes_{plane}.csv"
        c = load_csv(path, cols)
        _check_rows(path, c["fill"], nf * nm)
        for k in out:
            out[k][p] = c[k].reshape(nf, nm)
        for q, name in enumerate(points):
            arr["phi_points"][p, :, :, q] = c[f"phi_{name}_m"].reshape(nf, nm)
            arr["sigma_points"][p, :, :, q] = c[f"sigma_{name}_rad"].reshape(nf, nm)
            arr["theta_points"][p, :, :, q] = c[f"theta_{name}_rad"].reshape(nf, nm)
        for k in range(len(lx)):
            arr["moment_N_m"][p, :, :, k] = c[f"bm_{k}_N_m"].reshape(nf, nm)
            arr["shear_N"][p, :, :, k] = c[f"sf_{k}_N"].reshape(nf, nm)
        path = d / f"shapes_{plane}.csv"
        s = load_csv(path, _shape_columns(nn))
        _check_rows(path, s["fill"], nf * nm)
        arr["phi_nodes"][p] = np.stack([s[f"phi_{i}_m"] for i in range(nn)], axis=1).reshape(nf, nm, nn)
        arr["sigma_nodes"][p] = np.stack([s[f"sigma_{i}_rad"] for i in range(nn)], axis=1).reshape(nf, nm, nn)
    return ModeTables(
        fill=fill, burn_time_s=mp["burn_time_s"], mass_kg=mp["mass_kg"], x_cg_m=mp["x_cg_m"],
        Ixx_kg_m2=mp["Ixx_kg_m2"], Iyy_kg_m2=mp["Iyy_kg_m2"], Izz_kg_m2=mp["Izz_kg_m2"],
        propellant_kg=mp["propellant_kg"], lox_kg=mp["lox_kg"], lh2_kg=mp["lh2_kg"],
        point_names=tuple(points), point_x_m=px, loads_x_m=lx, node_x_m=nodes["x_m"], meta=meta,
        **out, **arr)


def _check_rows(path, column, expected):
    if len(column) != expected:
        raise InputError(f"{path}: expected {expected} data lines (modes.toml), got {len(column)}")


# -- interpolation helper -----------------------------------------------------------------------
def shapes_at(tables: ModeTables, x_m) -> tuple:
    """(phi, sigma) at stations ``x_m`` by cubic Hermite interpolation of the nodal values.

    Returns two arrays of shape ``(2, nf, nm, len(x_m))`` (e.g. to resample the body shapes on a
    uniform station grid). Exact for Euler-Bernoulli elements; for Timoshenko elements the error
    is of the order of the shear-strain jumps at lumped items.
    """
    x = np.atleast_1d(np.asarray(x_m, dtype=float))
    xn = tables.node_x_m
    if x.min() < xn[0] - 1e-9 or x.max() > xn[-1] + 1e-9:
        raise ValueError(f"stations must lie in [{xn[0]}, {xn[-1]}] m")
    k = np.clip(np.searchsorted(xn, x, side="right") - 1, 0, len(xn) - 2)
    h = xn[k + 1] - xn[k]
    s = (x - xn[k]) / h
    s2, s3 = s * s, s ** 3
    p0, p1 = tables.phi_nodes[..., k], tables.phi_nodes[..., k + 1]
    m0, m1 = tables.sigma_nodes[..., k] * h, tables.sigma_nodes[..., k + 1] * h
    phi = (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * m0 + (-2 * s3 + 3 * s2) * p1 + (s3 - s2) * m1
    dphi = ((6 * s2 - 6 * s) * p0 + (3 * s2 - 4 * s + 1) * m0 + (-6 * s2 + 6 * s) * p1
            + (3 * s2 - 2 * s) * m1) / h
    return phi, dphi
