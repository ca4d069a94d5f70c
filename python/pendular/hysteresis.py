"""Contact-angle hysteresis of one capillary bridge: its quasi-static path.

A contact line stays pinned (its filling angle fixed) while its apparent contact angle lies
between the receding angle ``theta_r`` and the advancing angle ``theta_a``, and slides at
the limit it reaches otherwise. :func:`quasi_static_path` follows one exact Laplace-Young
bridge of fixed volume (or at imposed suction) along a sequence of distances. Theory:
``docs/theory/hysteresis.md``. SI units; angles in radians.

>>> from pendular import capillary
>>> p = capillary.quasi_static_path(1e-4, 1e-4, [0.0, 1e-5, 0.0], volume=1e-14,
...                                 receding_angle=0.0, advancing_angle=0.5)
>>> bool(p.exists.all()), bool(p.work[-1] > 0)
(True, True)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import SupportsFloat

import numpy as np
import numpy.typing as npt

from . import _core

__all__ = ["PinnedBridge", "QuasiStaticPath", "quasi_static_path", "solve_pinned"]

#: Surface tension of air-water at 20 C [N/m].
WATER_SURFACE_TENSION = 0.073


@dataclass(frozen=True)
class QuasiStaticPath:
    """A bridge followed along distances: one array element per requested distance.

    Where ``exists`` is False (from rupture on) every other quantity is 0 (False), except
    ``distance`` and ``work`` (the work done up to rupture).

    - ``distance``: surface-to-surface distance [m].
    - ``exists``: whether the bridge exists (bool); False from rupture on.
    - ``force``: attractive force (Eq. 30, from sphere 1's contact line) [N].
    - ``suction``: suction uc = u_gas - u_liquid [Pa] (constant at imposed suction).
    - ``volume``: liquid volume [m^3] (constant at imposed volume).
    - ``area``: meniscus (liquid-gas) area A_lv [m^2].
    - ``delta1``, ``delta2``: filling angles of the contact lines on spheres 1 and 2 [rad].
    - ``contact_angle1``, ``contact_angle2``: contact angles there [rad], in
      [receding_angle, advancing_angle].
    - ``pinned1``, ``pinned2``: whether that contact line was pinned over the last part of
      the step that reached this distance (bool; False: sliding at a limit angle).
    - ``work``: work done on the bridge separating the spheres since the first distance,
      the integral of force over distance [J], from the exact energy balance of each
      stretch (pinned: gamma dA_lv; sliding: gamma (dA_lv - cos(theta) dA_sw); imposed
      suction: plus uc dV). Over a closed cycle of distances it is the dissipated energy.
    """

    distance: np.ndarray
    exists: np.ndarray
    force: np.ndarray
    suction: np.ndarray
    volume: np.ndarray
    area: np.ndarray
    delta1: np.ndarray
    delta2: np.ndarray
    contact_angle1: np.ndarray
    contact_angle2: np.ndarray
    pinned1: np.ndarray
    pinned2: np.ndarray
    work: np.ndarray


@dataclass(frozen=True)
class PinnedBridge:
    """One bridge with given contact lines (scalars; where ``exists`` is False all are 0).

    - ``distance``: surface-to-surface distance [m].
    - ``exists``: whether a bridge was found (bool).
    - ``force``: attractive force (Eq. 30, from sphere 1's contact line) [N].
    - ``suction``: suction [Pa]; ``volume``: liquid volume [m^3]; ``area``: meniscus
      area [m^2].
    - ``delta1``, ``delta2``: filling angles [rad] (the given ones where pinned).
    - ``contact_angle1``, ``contact_angle2``: contact angles [rad] (the given ones where
      sliding).
    - ``pinned1``, ``pinned2``: whether that line was pinned (bool).
    """

    distance: float
    exists: bool
    force: float
    suction: float
    volume: float
    area: float
    delta1: float
    delta2: float
    contact_angle1: float
    contact_angle2: float
    pinned1: bool
    pinned2: bool


def _scalar(name: str, value: SupportsFloat | str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: must be a real number, got {value!r}") from exc
    return v


def quasi_static_path(
    r1: float,
    r2: float,
    distances: npt.ArrayLike,
    *,
    volume: float | None = None,
    suction: float | None = None,
    surface_tension: float = WATER_SURFACE_TENSION,
    receding_angle: float,
    advancing_angle: float,
    initial_angle: float | None = None,
    tol: float | None = None,
) -> QuasiStaticPath:
    """Follow one bridge quasi-statically along ``distances`` with contact-angle hysteresis.

    Parameters:
      r1, r2: sphere radii [m], > 0, any order.
      distances: the surface-to-surface distances [m] of the path, in path order (approach,
        separation, cycles), each finite and >= 0.
      volume: liquid volume of the bridge [m^3], > 0 (constant along the path); or
      suction: imposed suction [Pa] (the liquid exchanged with a reservoir); exactly one.
      surface_tension: gamma [N/m], > 0.
      receding_angle, advancing_angle: theta_r <= theta_a [rad], both in [0, pi/2).
      initial_angle: both contact angles at ``distances[0]`` [rad], in [theta_r, theta_a];
        default ``advancing_angle`` (a bridge formed by liquid arriving, whose contact
        lines advanced while it grew). The first bridge is the stable one of that angle
        (:func:`pendular.capillary.solve_volume`, or :func:`pendular.capillary.solve` at
        imposed suction).
      tol: integration tolerance (default 1e-8).

    Each step first keeps both contact lines pinned; a line whose contact angle would
    leave [theta_r, theta_a] slides at the limit it reaches from the distance where it
    reaches it (located inside the step); a sliding line pins again when the pinned bridge
    keeps its angle inside the range. With theta_r = theta_a the path is the sequence of
    :func:`pendular.capillary.solve_volume` bridges (to 1e-9). Raises ValueError naming the
    first invalid parameter.
    """
    if (volume is None) == (suction is None):
        raise ValueError(
            f"volume, suction: give exactly one of them, got volume={volume!r}, suction={suction!r}"
        )
    try:
        d = np.ascontiguousarray(np.asarray(distances, dtype=np.float64).ravel())
    except (TypeError, ValueError) as exc:
        raise ValueError(
            f"distances: must be a sequence of real numbers [m], got {distances!r}"
        ) from exc
    theta_a = _scalar("advancing_angle", advancing_angle)
    theta_i = theta_a if initial_angle is None else _scalar("initial_angle", initial_angle)
    cols = _core.quasi_static_path_exact(
        _scalar("r1", r1),
        _scalar("r2", r2),
        d,
        None if volume is None else _scalar("volume", volume),
        None if suction is None else _scalar("suction", suction),
        _scalar("surface_tension", surface_tension),
        _scalar("receding_angle", receding_angle),
        theta_a,
        theta_i,
        tol,
    )
    return QuasiStaticPath(**{k: np.asarray(v) for k, v in cols.items()})


def _optional(name: str, value: SupportsFloat | str | None) -> float | None:
    return None if value is None else _scalar(name, value)


def solve_pinned(
    r1: float,
    r2: float,
    distance: float,
    *,
    volume: float | None = None,
    suction: float | None = None,
    surface_tension: float = WATER_SURFACE_TENSION,
    delta1: float | None = None,
    contact_angle1: float | None = None,
    delta2: float | None = None,
    contact_angle2: float | None = None,
) -> PinnedBridge:
    """One exact bridge whose contact lines are each pinned or sliding.

    Parameters (scalars):
      r1, r2: sphere radii [m], > 0; distance: surface-to-surface distance [m], >= 0.
      volume: liquid volume [m^3], > 0; or suction: imposed suction [Pa]; exactly one.
      surface_tension: gamma [N/m], > 0.
      On each sphere i exactly one of ``delta{i}`` (the line pinned at that filling angle
      [rad], in (0, pi); its contact angle is an output) and ``contact_angle{i}`` (the
      line sliding at that contact angle [rad], in [0, pi/2); its filling angle is an
      output).

    The bridge is found by continuation from the stable bridge whose two contact angles
    are the mean of the sliding ones (0.3 rad if both lines are pinned), moving the
    angles linearly to the requested ones: it is the bridge connected to that one
    (``exists`` False if the continuation finds none, e.g. beyond rupture). Pinned
    filling angles hold exactly on the smaller sphere and to 1e-13 rad on the other.
    Raises ValueError naming the first invalid parameter.
    """
    if (volume is None) == (suction is None):
        raise ValueError(
            f"volume, suction: give exactly one of them, got volume={volume!r}, suction={suction!r}"
        )
    cols = _core.solve_pinned_exact(
        _scalar("r1", r1),
        _scalar("r2", r2),
        _scalar("distance", distance),
        _optional("volume", volume),
        _optional("suction", suction),
        _scalar("surface_tension", surface_tension),
        _optional("delta1", delta1),
        _optional("contact_angle1", contact_angle1),
        _optional("delta2", delta2),
        _optional("contact_angle2", contact_angle2),
    )
    return PinnedBridge(**cols)  # type: ignore[arg-type]  # the binding's typed fields
