"""Capillary analysis of any packing: bridges, microstructure tensors, capillary stresses,
liquid and void volumes, saturation (Duriez, Eghbalian, Wan & Darve 2017,
doi:10.1016/j.jmps.2017.03.006).

>>> import numpy as np, pendular
>>> pk = pendular.Packing.random(n=200, d_min=0.25e-3, d_max=0.30e-3, seed=3)
>>> st = pendular.capillary_state(pk, suction=4e3, surface_tension=0.073,
...                               contact_angle=np.radians(10), rule="equilibrium")
>>> st.sigma_cap.shape, bool(st.n_bridges > 0), st.overlap
((3, 3), True, 'zero')

Conventions (SI, compression positive, so capillary stresses are negative):

- ``sigma_cap = -(1/V) [uc (mu_vw + mu_ssw) + gamma (mu_snw + mu_gamma)]`` (Eq. 25);
  ``sigma_cap_dem = (1/V) sum f_cap (x) l`` (Eq. 32), f_cap the attractive force on
  particle 2, l the branch vector from centre 1 to centre 2.
- ``overlap="zero"`` (default, as YADE and the paper): bridges of overlapping spheres are
  solved at d = 0; ``"geometric"``: at the overlapped distance. At high suction the choice
  changes contact-bridge volumes by several per cent, so ``st.overlap`` records it.
  Under ``"zero"`` a contact bridge adds ``F (R1 + R2)`` to sigma_cap but ``F |l|`` to
  sigma_cap_dem: the two differ by at most ``st.max_overlap_ratio`` relative; without
  overlaps they agree in full to solver precision (about 1e-10).
- Void volume ``V - sum V_sphere + sum V_lens`` (pairwise overlap lenses; triple overlaps
  neglected); ``saturation = liquid_volume / void_volume``.
"""

from __future__ import annotations

import os

import numpy as np

from . import _core
from . import quantities as Q
from .capillary import WATER_SURFACE_TENSION
from .packing import Packing

__all__ = ["capillary_state", "CapillaryState", "RULES", "OVERLAPS"]

#: Bridge rules: ``"equilibrium"`` (every pair with a Laplace-Young solution at the
#: suction; hydraulic loading, paper Sections 4.1-4.2) and ``"contact"`` (bridges form at
#: contacts and persist until rupture; mechanical loading, Section 4.3).
RULES = ("equilibrium", "contact")
#: Overlap conventions: ``"zero"`` (bridges of overlapping spheres at d = 0; default) and
#: ``"geometric"`` (at the overlapped distance).
OVERLAPS = ("zero", "geometric")

for _q in (
    Q.Quantity(
        "n_contact_bridges",
        "",
        "number of bridges between touching or overlapping spheres",
        r"$n_b^{c}$",
        "int",
    ),
    Q.Quantity(
        "n_distant_bridges", "", "number of bridges between separated spheres", r"$n_b^{d}$", "int"
    ),
    Q.Quantity(
        "void_volume_m3",
        "m^3",
        "void volume V - sum V_sphere + sum V_lens (pairwise overlap lenses)",
        r"$V_v$",
    ),
    Q.Quantity(
        "overlap_rule",
        "",
        "how bridges of overlapping spheres are solved: 'zero' (at d = 0, as YADE) or 'geometric'",
        "overlap",
        "str",
    ),
    Q.Quantity("bridge_rule", "", "bridge rule: 'equilibrium' or 'contact'", "rule", "str"),
    Q.Quantity("contact_angle_rad", "rad", "contact angle theta", r"$\theta$"),
    Q.Quantity(
        "liquid_mode",
        "",
        "liquid mode: 'suction', 'water_content' or 'bridge_volume'",
        "mode",
        "str",
    ),
    Q.Quantity(
        "liquid_total_m3",
        "m^3",
        "liquid the sample holds by its mode (fixed target at fixed water content)",
        r"$V_l$",
    ),
    Q.Quantity("liquid_bridges_m3", "m^3", "liquid in bridges (liquid_balance)", r"$V_l^b$"),
    Q.Quantity("liquid_films_m3", "m^3", "liquid not in bridges (liquid_balance)", r"$V_l^f$"),
    Q.Quantity(
        "liquid_error_m3", "m^3", "liquid balance error bridges + films - total", r"$\delta V_l$"
    ),
    Q.Quantity(
        "n_formed", "", "bridges formed since the previous record (suction solves)", r"$n_f$", "int"
    ),
    Q.Quantity(
        "n_ruptured",
        "",
        "bridges ruptured since the previous record (suction solves)",
        r"$n_r$",
        "int",
    ),
    Q.Quantity(
        "n_merged_menisci",
        "",
        "pairs of bridges whose wetted caps meet on a shared sphere (> 0: funicular onset)",
        r"$n_{merged}$",
        "int",
    ),
):
    Q.register(_q)

_BRIDGE_FIELDS = {
    "i": "particle 1 (packing order), int",
    "j": "particle 2, int",
    "shift": "(n, 3) periodic image of j, in cell edges, int",
    "branch": "(n, 3) branch vector from centre i to centre j [m]",
    "gap": "geometric surface gap |l| - R1 - R2 [m] (negative: overlap)",
    "distance": "distance the bridge was solved at [m] (0 for overlaps under 'zero')",
    "delta1": "filling angle on sphere i [rad]",
    "delta2": "filling angle on sphere j [rad]",
    "volume": "liquid volume Vm [m^3]",
    "suction": "suction of this bridge [Pa] (uniform at imposed suction or fixed water content)",
    "force": "attractive force norm (Eq. 30; overlapping spheres under 'geometric': on the "
    "balls' union, less the suction over the lens disc) [N]",
    "area": "meniscus (fluid-fluid) area Sm [m^2]",
    "wetted_area1": "wetted area of sphere i [m^2]",
    "wetted_area2": "wetted area of sphere j [m^2]",
    "contact_line1": "contact-line length on sphere i [m]",
    "contact_line2": "contact-line length on sphere j [m]",
    "nn11": "transverse moment of the meniscus normal [m^2]",
    "nn33": "axial moment of the meniscus normal [m^2]",
    "neck_radius": "neck radius [m]",
    "at_contact": "bool: spheres touch or overlap (gap <= 0)",
}


class CapillaryState:
    """Result of a capillary analysis. Attributes (SI units, compression positive):

    - ``suction`` [Pa], ``surface_tension`` [N/m], ``contact_angle`` [rad], ``rule``,
      ``overlap`` (the convention used for overlapping spheres), ``exact`` (bridges solved
      exactly, else by table);
    - ``n_bridges``, ``n_contact_bridges`` (gap <= 0), ``n_distant_bridges``,
      ``n_contacts`` (overlapping pairs);
    - ``volume`` (cell) [m^3], ``solid_volume`` [m^3], ``overlap_volume`` (sum of
      pairwise lenses) [m^3], ``void_volume`` [m^3], ``liquid_volume`` Vw [m^3],
      ``saturation`` Sr = Vw / void_volume [-], ``max_overlap_ratio`` [-];
    - 3x3 numpy arrays: ``mu_vw``, ``mu_ssw`` [m^3], ``mu_snw``, ``mu_gamma`` [m^2],
      ``sigma_cap`` (Eq. 25) [Pa], ``sigma_cap_dem`` (Eq. 32) [Pa], ``fabric`` [-]
      (overlapping pairs), ``sigma_cont`` [Pa] (a simulation's contact stress; None for a
      bare packing), ``sigma`` (``sigma_cont + sigma_cap_dem``, the DEM total net stress,
      Eq. 31; None for a bare packing);
    - ``uc_mu_vw``, ``uc_mu_ssw`` [J]: ``sum_b uc_b mu_b`` over bridges, each with its own
      suction (``suction * mu_vw`` and ``suction * mu_ssw`` when it is uniform);
    - ``contributions``: the four terms of Eq. 25 (Fig. 5), summed bridge by bridge,
      ``{"vw": -(1/V) uc_mu_vw, "ssw": -(1/V) uc_mu_ssw, "snw": -(gamma/V) mu_snw,
      "gamma": -(gamma/V) mu_gamma}`` [Pa];
    - ``p_cap``, ``q_cap`` [Pa] (of sigma_cap), ``p_bishop = -uc Sr`` [Pa];
    - ``bridges``: per-bridge columns, a dict of numpy arrays (keys below).
    """

    def __init__(self, d: dict):
        b = d.pop("bridges")
        self.__dict__.update(d)
        self.bridges = dict(b)
        # Eq. 25 bridge by bridge, each with its own suction: the suction terms come
        # from the suction-weighted sums (uc mu_vw, uc mu_ssw when it is uniform).
        self.contributions = Q.capillary_contributions(
            1.0,
            self.surface_tension,
            self.volume,
            {
                "vw": self.uc_mu_vw,
                "ssw": self.uc_mu_ssw,
                "snw": self.mu_snw,
                "gamma": self.mu_gamma,
            },
        )
        self.sigma = None if self.sigma_cont is None else self.sigma_cont + self.sigma_cap_dem

    @property
    def p_cap(self) -> float:
        """Mean capillary stress tr(sigma_cap)/3 [Pa]."""
        return float(Q.mean_scalar(self.sigma_cap))

    @property
    def q_cap(self) -> float:
        """Deviatoric capillary stress sigma_yy - (sigma_xx + sigma_zz)/2 [Pa]."""
        return float(Q.deviatoric_scalar(self.sigma_cap))

    @property
    def n_merged_menisci(self) -> int:
        """Pairs of bridges whose wetted caps overlap on a sphere they share: there the
        two menisci meet, and the liquid is no longer in separate pendular bridges (the
        onset of the funicular regime, outside this model). Caps of half-angles delta_a,
        delta_b about axes a, b overlap when the angle between a and b is below
        delta_a + delta_b. 0 in the pendular regime."""
        if not hasattr(self, "_n_merged"):
            self._n_merged = _merged_menisci(self.bridges)
        return self._n_merged

    @property
    def p_bishop(self) -> float:
        """Bishop's estimate of the mean capillary stress, -uc Sr [Pa]."""
        return -self.suction * self.saturation

    def tensors(self) -> dict:
        """The 3x3 tensors by ``pendular.quantities.TENSORS`` prefix (those present)."""
        t = {
            "sigma_cap": self.sigma_cap,
            "sigma_cap_dem": self.sigma_cap_dem,
            "mu_vw": self.mu_vw,
            "mu_ssw": self.mu_ssw,
            "mu_snw": self.mu_snw,
            "mu_gamma": self.mu_gamma,
            "fabric": self.fabric,
        }
        if self.sigma_cont is not None:
            t["sigma_cont"] = self.sigma_cont
            t["sigma"] = self.sigma
        return t

    def row(self) -> dict:
        """One table row (``pendular.quantities`` names): the scalars, the tensors'
        nine columns and m/t scalars, the four contributions to p_cap/q_cap and
        ``p_bishop_Pa``."""
        values = {
            "suction_Pa": self.suction,
            "surface_tension_N_per_m": self.surface_tension,
            "contact_angle_rad": self.contact_angle,
            "bridge_rule": self.rule,
            "overlap_rule": self.overlap,
            "n_bridges": self.n_bridges,
            "n_contact_bridges": self.n_contact_bridges,
            "n_distant_bridges": self.n_distant_bridges,
            "n_contacts": self.n_contacts,
            "volume_m3": self.volume,
            "void_volume_m3": self.void_volume,
            "liquid_volume_m3": self.liquid_volume,
            "saturation": self.saturation,
            "void_ratio": self.volume / self.solid_volume - 1.0,
        }
        return Q.make_row(values, self.tensors(), surface_tension=self.surface_tension)

    def __repr__(self) -> str:
        return (
            f"CapillaryState(uc={self.suction:g} Pa, rule={self.rule!r}, "
            f"overlap={self.overlap!r}, n_bridges={self.n_bridges}, "
            f"Sr={self.saturation:.4g}, p_cap={self.p_cap:.4g} Pa)"
        )


CapillaryState.__doc__ += "\n    Per-bridge columns:\n" + "".join(
    f"\n    - ``{k}``: {v}" for k, v in _BRIDGE_FIELDS.items()
)


def _check_choice(name: str, value, valid) -> str:
    if value not in valid:
        raise ValueError(f"{name}: is {value!r}; valid values: {', '.join(map(repr, valid))}")
    return value


def _settings(suction, surface_tension, contact_angle, rule, overlap):
    return (
        float(suction),
        float(surface_tension),
        float(contact_angle),
        _check_choice("rule", rule, RULES),
        _check_choice("overlap", overlap, OVERLAPS),
    )


def capillary_state(
    packing: Packing,
    suction: float,
    surface_tension: float = WATER_SURFACE_TENSION,
    contact_angle: float = 0.0,
    rule: str = "equilibrium",
    *,
    overlap: str = "zero",
    exact: bool = True,
    cache_dir: str | os.PathLike | None = None,
) -> CapillaryState:
    """Capillary analysis of ``packing`` without dynamics (a DEM state or a packing from
    tomography) at imposed suction.

    suction: uc = un - uw [Pa], > 0; surface_tension: gamma [N/m], > 0; contact_angle:
    theta [rad] in [0, pi/2); rule: ``"equilibrium"`` (a bridge between every pair,
    touching or not, with a Laplace-Young solution at the suction) or ``"contact"``
    (bridges at touching/overlapping pairs only); overlap: ``"zero"`` (default; bridges of
    overlapping spheres solved at d = 0, as YADE) or ``"geometric"``; exact: solve every
    bridge with the exact solver (default; analysis values precision), else with an
    error-controlled table (force and volume within 5e-4; built once and cached in
    ``cache_dir``, default ``$PENDULAR_CACHE_DIR`` or ``~/.cache/pendular``).

    Returns a :class:`CapillaryState`. Raises ValueError naming an invalid parameter.
    """
    if not isinstance(packing, Packing):
        raise TypeError("packing: expected a pendular.Packing")
    s = _settings(suction, surface_tension, contact_angle, rule, overlap)
    d = _core.capillary_state(
        packing._inner, *s, bool(exact), None if cache_dir is None else os.fspath(cache_dir)
    )
    return CapillaryState(d)


def _merged_menisci(bridges: dict) -> int:
    """Count the pairs of bridges whose caps overlap on a common sphere (vectorised: the
    caps of each sphere padded to the largest count, compared all against all)."""
    i = np.asarray(bridges["i"], dtype=np.int64)
    if i.size < 2:
        return 0
    j = np.asarray(bridges["j"], dtype=np.int64)
    b = np.asarray(bridges["branch"], dtype=float).reshape(-1, 3)
    e = b / np.linalg.norm(b, axis=1, keepdims=True)
    sphere = np.concatenate([i, j])
    axis = np.concatenate([e, -e])
    delta = np.concatenate(
        [np.asarray(bridges["delta1"], float), np.asarray(bridges["delta2"], float)]
    )
    order = np.argsort(sphere, kind="stable")
    sphere, axis, delta = sphere[order], axis[order], delta[order]
    _, start, count = np.unique(sphere, return_index=True, return_counts=True)
    k = int(count.max())
    slot = np.arange(sphere.size) - np.repeat(start, count)
    group = np.repeat(np.arange(start.size), count)
    ax = np.zeros((start.size, k, 3))
    de = np.full((start.size, k), -np.inf)  # empty slots never overlap
    ax[group, slot] = axis
    de[group, slot] = delta
    cos = np.clip(np.einsum("gad,gbd->gab", ax, ax), -1.0, 1.0)
    overlap = np.arccos(cos) < de[:, :, None] + de[:, None, :]
    return int(np.triu(overlap, k=1).sum())
