"""Exact Laplace-Young capillary bridges between two spheres, and error-controlled tables.

The meniscus between spheres of radii ``r1``, ``r2`` [m] at surface-to-surface distance
``distance`` [m] (negative: overlap) has constant total curvature ``suction /
surface_tension`` (Laplace-Young; Duriez et al. 2017, doi:10.1016/j.jmps.2017.03.006).
Its meridian is integrated exactly (Rust core, arc-length form, tolerance 1e-8); of the
two solutions at imposed suction the stable, larger-volume one is returned.

All functions broadcast over their array arguments like numpy ufuncs. SI units; angles in
radians. Beyond rupture ``exists`` is False and every quantity of that element is 0.

>>> from pendular import capillary
>>> b = capillary.solve(1e-4, 1.2e-4, 1e-6, 2000.0, contact_angle=0.1745)
>>> bool(b.exists), bool(abs(b.force - b.force2) < 1e-7 * b.force)
(True, True)
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from . import _core

__all__ = ["Bridge", "BridgeTable", "solve", "rupture_distance", "profile"]

#: Surface tension of air-water at 20 C [N/m].
WATER_SURFACE_TENSION = 0.073

_FIELDS = {
    "exists": "whether a solution exists (bool)",
    "delta1": "filling angle on sphere 1 [rad]",
    "delta2": "filling angle on sphere 2 [rad]",
    "volume": "liquid volume Vm [m^3]",
    "area": "lateral fluid-fluid (meniscus) area Sm [m^2]",
    "neck_radius": "smallest distance from the axis to the meniscus [m]",
    "force": "attractive force norm from sphere 1's contact line (Eq. 30) [N]",
    "force2": "the same from sphere 2; equals force at equilibrium [N]",
    "wetted_area1": "wetted area of sphere 1, 2 pi R1^2 (1 - cos delta1) [m^2]",
    "wetted_area2": "wetted area of sphere 2 [m^2]",
    "contact_line1": "contact-line length on sphere 1, 2 pi R1 sin delta1 [m]",
    "contact_line2": "contact-line length on sphere 2 [m]",
    "nn11": "transverse moment of the meniscus normal, integral of n_1^2 over Sm [m^2]",
    "nn33": "axial moment of the meniscus normal, integral of n_axial^2 over Sm [m^2]",
}


class Bridge:
    """Solved bridges: numpy arrays of the broadcast input shape (0-d for scalars).

    Attributes (where ``exists`` is False all are 0):
    """

    __slots__ = tuple(_FIELDS)

    def __init__(self, columns: dict, shape: tuple[int, ...]):
        for name in _FIELDS:
            value = np.asarray(columns[name]).reshape(shape)
            object.__setattr__(self, name, value[()] if shape == () else value)

    def __setattr__(self, name, value):
        raise AttributeError("Bridge is read-only")

    def as_dict(self) -> dict:
        """The fields as a dict of arrays (or scalars)."""
        return {name: getattr(self, name) for name in _FIELDS}

    def __repr__(self) -> str:
        parts = ", ".join(
            f"{k}={getattr(self, k)!r}" for k in ("exists", "force", "volume", "delta1", "delta2")
        )
        return f"Bridge({parts}, ...)"


Bridge.__doc__ += "".join(f"\n    - ``{k}``: {v}" for k, v in _FIELDS.items())


def _check_finite_float(name: str, value) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: must be a real number or array of them, got {value!r}") from exc
    return arr


def _broadcast(**named) -> tuple[tuple[int, ...], list[np.ndarray]]:
    arrays = {k: _check_finite_float(k, v) for k, v in named.items()}
    try:
        b = np.broadcast_arrays(*arrays.values())
    except ValueError as exc:
        shapes = {k: v.shape for k, v in arrays.items()}
        raise ValueError(f"arguments cannot be broadcast together: shapes {shapes}") from exc
    shape = b[0].shape
    return shape, [np.ascontiguousarray(x, dtype=np.float64).ravel() for x in b]


def solve(
    r1,
    r2,
    distance,
    suction,
    surface_tension=WATER_SURFACE_TENSION,
    contact_angle=0.0,
    *,
    stable: bool = True,
    tol: float | None = None,
) -> Bridge:
    """Solve the capillary bridge exactly.

    Parameters (broadcast together):

    - r1, r2: sphere radii [m], > 0, any order and ratio.
    - distance: surface-to-surface distance [m]; 0 touching, < 0 overlap.
    - suction: capillary pressure uc = u_gas - u_liquid [Pa]; > 0 pendular (concave),
      0 and < 0 (convex) supported where solutions exist.
    - surface_tension: gamma [N/m], > 0.
    - contact_angle: theta [rad] in [0, pi/2).
    - stable: True (default) returns the stable, larger-volume solution; False the other.
    - tol: integration tolerance (default 1e-8: outputs within ~1e-8 relative of a
      high-precision solve).

    Returns a :class:`Bridge`. Raises ValueError naming the first invalid parameter.
    """
    shape, (a, b, d, th, uc, g) = _broadcast(
        r1=r1,
        r2=r2,
        distance=distance,
        contact_angle=contact_angle,
        suction=suction,
        surface_tension=surface_tension,
    )
    cols = _core.solve_exact(a, b, d, th, uc, g, stable, tol)
    return Bridge(cols, shape)


def rupture_distance(r1, r2, suction, surface_tension=WATER_SURFACE_TENSION, contact_angle=0.0):
    """Rupture distance d_rupt [m] at imposed suction: the largest distance where the
    bridge exists (where the stable and unstable solutions meet). Broadcasts; finite for
    every suction >= 0 and contact angle in [0, pi/2) rad (near pi/2 tiny, exact to about
    1e-15 (r1 + r2) m; within 1e-9 rad of pi/2 possibly a ValueError naming
    contact_angle); NaN only where no rupture maximum exists (strongly negative
    suction)."""
    shape, (a, b, th, uc, g) = _broadcast(
        r1=r1, r2=r2, contact_angle=contact_angle, suction=suction, surface_tension=surface_tension
    )
    out = np.asarray(_core.rupture_distance_exact(a, b, th, uc, g)).reshape(shape)
    return out[()] if shape == () else out


def profile(r1, r2, distance, suction, surface_tension=WATER_SURFACE_TENSION, contact_angle=0.0):
    """Meridian profile ``(z, y)`` of the stable bridge [m]: ``z`` along the axis from the
    centre of sphere 1 towards sphere 2, ``y`` the distance to the axis. Scalars only.
    Empty arrays if the bridge does not exist."""
    vals = {}
    for name, v in dict(
        r1=r1,
        r2=r2,
        distance=distance,
        suction=suction,
        surface_tension=surface_tension,
        contact_angle=contact_angle,
    ).items():
        arr = _check_finite_float(name, v)
        if arr.ndim != 0:
            raise ValueError(f"{name}: profile takes scalars, got shape {arr.shape}")
        vals[name] = float(arr)
    z, y = _core.profile_exact(
        vals["r1"],
        vals["r2"],
        vals["distance"],
        vals["contact_angle"],
        vals["suction"],
        vals["surface_tension"],
    )
    return np.asarray(z), np.asarray(y)


def _default_cache_dir() -> Path:
    return Path.home() / ".cache" / "pendular"


class BridgeTable:
    """An error-controlled bridge table for one contact angle (built by the exact solver
    in parallel, cached on disk under a key of its parameters).

    Parameters:
      contact_angle: theta [rad] in [0, pi/2).
      ratio: (lo, hi) range of R2/R1, R1 the smaller radius, 1 <= lo < hi.
      suction_star: (lo, hi) range of uc R1 / gamma, 0 < lo < hi.
      cache_dir: folder of the disk cache (default: $PENDULAR_CACHE_DIR, else
        $XDG_CACHE_HOME/pendular, else ~/.cache/pendular).
      use_cache: False to always rebuild and not write the cache.

    Distances run from 0 (touching) to rupture; queries outside the domain (including
    overlaps) fall back to the exact solver.

    Attributes: ``max_relative_error`` (largest measured relative error of force and
    volume against the exact solver at seeded off-node points, rupture included),
    ``errors`` (per quantity), ``nodes``, ``build_seconds``, ``from_cache``.
    """

    def __init__(
        self,
        contact_angle=0.0,
        ratio=(1.0, 2.0),
        suction_star=(0.5, 200.0),
        *,
        cache_dir: str | Path | None = None,
        use_cache: bool = True,
    ):
        theta = float(_check_finite_float("contact_angle", contact_angle))
        ratio = tuple(float(x) for x in ratio)
        suction_star = tuple(float(x) for x in suction_star)
        if len(ratio) != 2:
            raise ValueError(f"ratio: must be a (lo, hi) pair, got {ratio!r}")
        if len(suction_star) != 2:
            raise ValueError(f"suction_star: must be a (lo, hi) pair, got {suction_star!r}")
        self._t = _core.BridgeTable(
            theta,
            ratio,
            suction_star,
            None if cache_dir is None else str(cache_dir),
            bool(use_cache),
        )

    contact_angle = property(lambda self: self._t.contact_angle, doc="contact angle [rad]")
    ratio = property(lambda self: self._t.ratio, doc="R2/R1 range")
    suction_star = property(lambda self: self._t.suction_star, doc="uc R1 / gamma range")
    nodes = property(
        lambda self: self._t.nodes, doc="grid nodes (ratio, ln suction, sqrt(1 - d/d_rupt))"
    )
    build_seconds = property(
        lambda self: self._t.build_seconds, doc="build time [s] (0 if from cache)"
    )
    from_cache = property(lambda self: self._t.from_cache, doc="whether read from the disk cache")
    errors = property(lambda self: self._t.errors, doc="measured max relative error per quantity")
    max_relative_error = property(
        lambda self: self._t.max_relative_error,
        doc="largest measured relative error of force and volume",
    )

    def solve(self, r1, r2, distance, suction, surface_tension=WATER_SURFACE_TENSION) -> Bridge:
        """Table lookup (exact solve outside the domain); same result type as
        :func:`solve`. Broadcasts."""
        shape, (a, b, d, uc, g) = _broadcast(
            r1=r1, r2=r2, distance=distance, suction=suction, surface_tension=surface_tension
        )
        return Bridge(self._t.solve(a, b, d, uc, g), shape)

    def rupture_distance(self, r1, r2, suction, surface_tension=WATER_SURFACE_TENSION):
        """Interpolated rupture distance [m]; NaN outside the ratio/suction range."""
        shape, (a, b, uc, g) = _broadcast(
            r1=r1, r2=r2, suction=suction, surface_tension=surface_tension
        )
        out = np.asarray(self._t.rupture_distance(a, b, uc, g)).reshape(shape)
        return out[()] if shape == () else out

    def __repr__(self) -> str:
        return (
            f"BridgeTable(contact_angle={self.contact_angle!r} rad = {math.degrees(self.contact_angle):.3g} deg, "
            f"ratio={self.ratio}, suction_star={self.suction_star}, nodes={self.nodes}, "
            f"max_relative_error={self.max_relative_error:.2e})"
        )
