"""The uncertainty envelope of a design point: dispersed aerodynamics, MCI and modal parameters.

Choice: a **gridded** envelope (the vertices of a parameter box, with three levels of the modal
frequencies), not a random sample and not an LFT. Why:

* the requirements are classical margins per loop (gain and phase margins at crossovers, the
  attenuation of each bending peak); an LFT with mu-analysis answers robust stability, not
  these margins, and its real-parametric bounds are conservative for them;
* the margins depend monotonically, or nearly, on each parameter over these ranges (the
  aerodynamic instability grows with CN_alpha and with the centre of pressure moving forward,
  the control power with thrust and falls with inertia, and a modal peak moves with its
  frequency), so the extremes sit at the vertices; the three modal-frequency levels are those of
  the robust notch (lowest, nominal, highest), where the notch's shoulders are weakest;
* it is deterministic and small (96 cases per plane and point, seconds), so the whole ascent
  is checked at every run of ``python -m sim design``; random sampling is the Monte Carlo
  campaign's job.

Parameters and bounds: **the ranges of the Monte Carlo dispersions file**
(``data/dispersions/callisto.toml``, read by :func:`models.dispersion_ranges.envelope_ranges`),
so that the design and the campaign cover the same ranges (one uncertainty model; the file
states each range's source, ``tests/test_uncertainty_ranges.py`` checks the agreement):

* normal-force slope (all aerodynamic force derivatives): the bounds of ``aero.cn``;
* centre of pressure relative to the centre of mass: the bounds of ``aero.x_cp_m`` plus those
  of ``cg.x_m``;
* pitch/yaw inertia: ``inertia.pitch_yaw``; thrust: ``engine.thrust``;
* bending frequencies, per mode 1-6: the bounds of ``mode<k>.frequency``, five levels (low,
  halfway to nominal, nominal, halfway to high, high), all modes at the same level together;
* modal slopes and translations at the gimbal and the navigation unit (the couplings), per
  mode: the bounds of ``mode<k>.shape``, low or high for all modes together;
* modal damping: kept at 0.5 % (already the conservative value, the seed paper's footnote 2).

A mode the file does not disperse keeps its nominal value in both.
"""
from __future__ import annotations

import dataclasses
import itertools
from dataclasses import dataclass

import numpy as np

from models.dispersion_ranges import DEFAULT_DISPERSIONS, envelope_ranges
from sim.linear.plant import PlaneData


def frequency_levels(low: float, high: float) -> tuple:
    """The five levels of a frequency range: low, halfway to 1, 1, halfway to high, high."""
    return (low, 0.5 * (low + 1.0), 1.0, 0.5 * (1.0 + high), high)


@dataclass(frozen=True)
class Dispersion:
    """One case of the envelope: factors and shifts applied to a :class:`PlaneData`."""
    cn: float = 1.0
    x_cp_m: float = 0.0
    inertia: float = 1.0
    thrust: float = 1.0
    frequency: object = 1.0       # a factor for every mode, or one per mode (tuple)
    coupling: object = 1.0

    @property
    def label(self) -> str:
        f = np.atleast_1d(self.frequency)
        k = np.atleast_1d(self.coupling)
        return (f"CN x{self.cn:.2f}, x_cp {self.x_cp_m:+.2f} m, I x{self.inertia:.2f}, "
                f"T x{self.thrust:.2f}, f1 x{f[0]:.3f}, coupling1 x{k[0]:.2f}")


#: the nominal case: every factor 1, every shift 0
NOMINAL_CASE = Dispersion()


def apply(d: PlaneData, c: Dispersion) -> PlaneData:
    """The plane's coefficients in case ``c``."""
    n = d.omega_rad_s.size
    f = np.broadcast_to(np.asarray(c.frequency, dtype=float)[..., :n] if np.ndim(c.frequency)
                        else float(c.frequency), (n,))
    k = np.broadcast_to(np.asarray(c.coupling, dtype=float)[..., :n] if np.ndim(c.coupling)
                        else float(c.coupling), (n,))
    return dataclasses.replace(
        d,
        dfn_dvn_N_s_m=d.dfn_dvn_N_s_m * c.cn, dfn_du_N_s_m=d.dfn_du_N_s_m * c.cn, fn_N=d.fn_N * c.cn,
        x_cp_m=d.x_cp_m + c.x_cp_m, inertia_kg_m2=d.inertia_kg_m2 * c.inertia,
        thrust_N=d.thrust_N * c.thrust, thrust_x_N=d.thrust_x_N * c.thrust,
        axial_force_N=d.axial_force_N + (c.thrust - 1.0) * d.thrust_x_N,
        omega_rad_s=d.omega_rad_s * f,
        phi_g=d.phi_g * k, theta_g=d.theta_g * k, phi_h=d.phi_h * k, theta_h=d.theta_h * k)


def envelope(path=DEFAULT_DISPERSIONS) -> list:
    """The gridded cases: 16 rigid vertices x 5 frequency levels x 2 coupling levels (160),
    over the ranges of the dispersions file ``path``."""
    r = envelope_ranges(path)
    levels = list(zip(*(frequency_levels(*fr) for fr in r.frequency)))     # 5 tuples of 6
    couplings = [tuple(c[0] for c in r.coupling), tuple(c[1] for c in r.coupling)]
    cases = []
    for cn, xcp, inertia, thrust in itertools.product(r.cn, r.x_cp_m, r.inertia, r.thrust):
        for f, k in itertools.product(levels, couplings):
            cases.append(Dispersion(cn, xcp, inertia, thrust, f, k))
    return cases


def rigid_corners(path=DEFAULT_DISPERSIONS) -> tuple:
    """The two rigid-body vertices of the envelope that bound the rigid gain margins, modal
    parameters nominal: ``(destabilising, stiff)``.

    The destabilising corner (highest normal-force slope, centre of pressure furthest forward,
    highest inertia, lowest thrust: the largest aerodynamic instability against the least control
    power) sets the lower gain margin; the stiff corner (the opposite vertex: the most control
    power, the highest crossover) sets the upper gain margin; the smallest phase margin of the
    rigid vertices is at one of the two (tests/test_design_dense.py).
    """
    r = envelope_ranges(path)
    return (Dispersion(cn=r.cn[1], x_cp_m=r.x_cp_m[1], inertia=r.inertia[1], thrust=r.thrust[0]),
            Dispersion(cn=r.cn[0], x_cp_m=r.x_cp_m[0], inertia=r.inertia[0], thrust=r.thrust[1]))


def mode1_range(d: PlaneData, path=DEFAULT_DISPERSIONS) -> tuple:
    """(lowest, nominal, highest) first-mode frequency over the envelope, rad/s."""
    w = float(d.omega_rad_s[0])
    low, high = envelope_ranges(path).frequency[0]
    return (w * low, w, w * high)
