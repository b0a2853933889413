"""Aerodynamic forces and moments.

Constant-coefficient model (the NASA check cases): drag along the air-relative velocity and the
damping derivatives Clp, Cmq, Cnr, with the aerodynamic reference point at the centre of mass::

    F = -qbar S CD v_air / |v_air|
    L = qbar S b Clp (p b / 2V),  M = qbar S c Cmq (q c / 2V),  N = qbar S b Cnr (r b / 2V)

written as 1/4 rho V S b^2 Clp p (and likewise) so that V -> 0 is regular.

Tabulated model (the reference vehicle): :func:`aero_table_lookup`, a bilinear lookup of CN, CA
and the centre-of-pressure station on a (Mach, total angle of attack) grid, and
:func:`table_aero_force_moment`, the force and moment they make; the conventions are in the notes
above :func:`grid_interval`. The tables are estimated by :mod:`models.aero_estimate` and read by
:mod:`models.aero_table` (this module stays kernel-only: numba and math, no file reading).
"""
import math

from numba import njit


@njit(cache=True, fastmath={"contract"})
def constant_coefficient_aero(ub, vb, wb, airspeed, rho, p, q, r, s_ref, b_ref, c_ref,
                              cd, clp, cmq, cnr):
    """Aerodynamic force (N) and moment (N m) in body axes, as a 6-tuple.

    ``ub, vb, wb`` air-relative velocity in body axes (m/s), ``airspeed`` its norm, ``rho``
    density (kg/m^3), ``p, q, r`` the body rates the damping derivatives use (rad/s).
    """
    k = 0.5 * rho * airspeed * s_ref * cd          # qbar S CD / V
    fx, fy, fz = -k * ub, -k * vb, -k * wb
    kd = 0.25 * rho * airspeed * s_ref
    return (fx, fy, fz,
            kd * b_ref * b_ref * clp * p,
            kd * c_ref * c_ref * cmq * q,
            kd * b_ref * b_ref * cnr * r)


# -- tabulated aerodynamics (the reference vehicle) ---------------------------------------------
#
# Coefficient tables on a rectangular (Mach, total angle of attack) grid, written by
# ``python -m models.aero_estimate --out data/vehicle`` and read by
# :func:`models.aero_table.load_aero_table` (which validates the file). How the 6-DoF uses them:
#
# * Air-relative velocity of the vehicle in body axes ``(u, v, w)`` (body x toward the nose,
#   y right, z down), airspeed ``V``, crossflow speed ``V_c = sqrt(v^2 + w^2)``.
# * Total angle of attack ``alpha_t = atan2(V_c, u)`` in [0, pi]: 0 nose first, pi engine first
#   (the aerodynamic descent). Mach ``M = V / a``, dynamic pressure ``qbar = rho V^2 / 2``.
# * ``CN, CA, x_cp = aero_table_lookup(M, alpha_t, ...)``. CN >= 0 is the normal force in the
#   plane containing the body axis and the air-relative velocity, pointing AGAINST the
#   crossflow (v, w); CA is the axial force, positive toward the base (-x): CA > 0 nose first,
#   CA < 0 engine first. Reference area S = pi D^2 / 4, reference length D.
# * Force in body axes (see :func:`table_aero_force_moment`)::
#
#       F_B = qbar S [-CA, -CN v / V_c, -CN w / V_c]        (lateral part 0 when V_c = 0)
#
#   applied on the axis at the station x_cp (metres from the aft end, + toward the nose: the
#   project's station convention, the same direction as body x). Moment about the centre of
#   mass at station x_cg: M_B = (x_cp - x_cg, 0, 0) x F_B = (0, -(x_cp - x_cg) F_z, (x_cp - x_cg) F_y).
# * Sign check: nose first with w > 0 (alpha > 0, nose above the velocity) gives F_z < 0 (lift
#   up); with x_cp aft of the centre of mass the pitching moment is negative (nose down,
#   restoring). Engine first (u < 0) with the fins' x_cp above the centre of mass, w > 0 gives a
#   positive pitching moment, whose rate q > 0 makes dw/dt = q u < 0: restoring too.
# * Pitch/yaw damping (optional table column Cmq, about its stated station x_ref): add
#   qbar S D Cmq (q D / 2V) to M_y and qbar S D Cmq (r D / 2V) to M_z, with q, r the body rates
#   relative to the air mass; transfer to the centre of mass is described in docs/aero.md.
# * Engine on, use the table's CA_on array in place of CA (base drag on the annulus outside the
#   nozzle exit only; the exit-plane pressure belongs to the thrust, F = F_vac - p_amb A_e).


@njit(cache=True, inline="always", fastmath={"contract"})
def grid_interval(grid, x):
    """Interval of a strictly increasing grid holding ``x``, clamped: ``(i, t)``.

    Returns ``i`` in [0, n-2] and ``t`` in [0, 1] with ``x = (1 - t) grid[i] + t grid[i+1]``;
    ``x`` below (above) the grid gives ``(0, 0.0)`` (``(n-2, 1.0)``). Bisection: about
    log2(n) comparisons, works on non-uniform grids. A NaN ``x`` gives a NaN ``t``.
    """
    n = grid.shape[0]
    if x <= grid[0]:
        return 0, 0.0
    if x >= grid[n - 1]:
        return n - 2, 1.0
    lo = 0
    hi = n - 1
    while hi - lo > 1:
        mid = (lo + hi) >> 1
        if grid[mid] <= x:
            lo = mid
        else:
            hi = mid
    # (x - g_lo) times the reciprocal of the cell width: the reciprocal does not wait for x
    return lo, (x - grid[lo]) * (1.0 / (grid[lo + 1] - grid[lo]))


@njit(cache=True, inline="always", fastmath={"contract"})
def bilinear_at(z, i, ti, j, tj):
    """Bilinear value of the 2-D array ``z`` in cell ``(i, j)`` at fractions ``(ti, tj)``.

    Written with the weights (1 - t) and t so that grid points (t = 0 or 1) are reproduced
    exactly.
    """
    a = (1.0 - tj) * z[i, j] + tj * z[i, j + 1]
    b = (1.0 - tj) * z[i + 1, j] + tj * z[i + 1, j + 1]
    return (1.0 - ti) * a + ti * b


@njit(cache=True, fastmath={"contract"})
def aero_table_lookup(mach, alpha_t_rad, mach_grid, alpha_grid, cn, ca, xcp):
    """Bilinear lookup of the aerodynamic table: ``(CN, CA, x_cp_m)``.

    Parameters
    ----------
    mach : float
        Mach number; clamped to the grid.
    alpha_t_rad : float
        Total angle of attack, rad, in [0, pi]; clamped to the grid.
    mach_grid, alpha_grid : 1-D float64 arrays
        Strictly increasing grids (non-uniform allowed), ``alpha_grid`` in rad.
    cn, ca, xcp : 2-D float64 arrays, shape (n_mach, n_alpha)
        Normal-force and axial-force coefficients and centre-of-pressure station (m from the
        aft end). Pass the table's ``ca_on`` as ``ca`` for the engine-on axial force.

    Returns
    -------
    (CN, CA, x_cp_m) : tuple of float
        See the module notes above for the force and moment they make.
    """
    i, ti = grid_interval(mach_grid, mach)
    j, tj = grid_interval(alpha_grid, alpha_t_rad)
    return (bilinear_at(cn, i, ti, j, tj), bilinear_at(ca, i, ti, j, tj),
            bilinear_at(xcp, i, ti, j, tj))


@njit(cache=True, fastmath={"contract"})
def table_aero_force_moment(ub, vb, wb, airspeed, qbar, s_ref, d_ref, cn, ca, x_cp, x_cg,
                            cmq, q, r):
    """Aerodynamic force (N) and moment about the centre of mass (N m), body axes, 6-tuple.

    ``ub, vb, wb`` air-relative velocity in body axes (m/s), ``airspeed`` its norm, ``qbar``
    dynamic pressure (Pa), ``s_ref`` (m^2) and ``d_ref`` (m) the table's reference area and
    length, ``cn, ca, x_cp`` from :func:`aero_table_lookup`, ``x_cg`` the centre-of-mass station
    (m from the aft end, on the axis), ``cmq`` the pitch-damping coefficient about ``x_cg``
    (0 to omit), ``q, r`` body pitch and yaw rates relative to the air (rad/s).
    """
    qs = qbar * s_ref
    fx = -qs * ca
    fy = 0.0
    fz = 0.0
    vc = math.sqrt(vb * vb + wb * wb)
    if vc > 0.0:
        fy = -qs * cn * vb / vc
        fz = -qs * cn * wb / vc
    dx = x_cp - x_cg
    my = -dx * fz
    mz = dx * fy
    if airspeed > 0.0:
        k = qs * d_ref * cmq * d_ref / (2.0 * airspeed)
        my += k * q
        mz += k * r
    return fx, fy, fz, 0.0, my, mz
