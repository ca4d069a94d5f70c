"""Material parameters of the spheres."""

from __future__ import annotations

import math

from . import _core
from ._args import Quantity, friction_degrees, keyword_only, optional, renamed


class Material:
    """Mechanical parameters of the solid. ``None`` takes the engine's default
    (``pendular._core.DEFAULTS``: Table 1 of Duriez et al. 2017,
    doi:10.1016/j.jmps.2017.03.006). Each accepts a number in SI units or a string with
    a unit (``"10 MPa"``, ``"20 deg"``).

    Parameters (keyword-only; defaults: Table 1 of Duriez et al. 2017,
    doi:10.1016/j.jmps.2017.03.006):

    - kn_over_d: ``kn / D`` [Pa]; per pair ``kn = kn_over_d * 4 R1 R2 / (R1 + R2)``
      (YADE's FrictMat mapping). Default 10e6.
    - kt_over_kn: ``kt / kn`` [-]. Default 0.21.
    - friction_angle: inter-particle friction angle [rad] in [0, pi/2) (a bare number is
      radians; ``"20 deg"`` for degrees). Default 20 deg. ``friction_deg`` (degrees) is
      its deprecated old name.
    - density: solid density [kg/m^3]. Not in Table 1; default 2500 (glass-like).

    >>> round(Material(friction_angle="20 deg").friction_deg, 12)
    20.0
    """

    __slots__ = ("_inner",)

    @keyword_only(1, ("kn_over_d", "kt_over_kn", "friction_deg", "density"))
    @renamed("friction_deg", "friction_angle", degrees=True)
    def __init__(
        self,
        *,
        kn_over_d: Quantity | None = None,
        kt_over_kn: Quantity | None = None,
        friction_angle: Quantity | None = None,
        density: Quantity | None = None,
    ) -> None:
        self._inner = _core.Material(
            optional("kn_over_d", kn_over_d, "pressure"),
            optional("kt_over_kn", kt_over_kn, "dimensionless"),
            friction_degrees("friction_angle", friction_angle),
            optional("density", density, "density"),
        )

    @classmethod
    def _wrap(cls, inner: _core.Material) -> Material:
        obj = cls.__new__(cls)
        obj._inner = inner
        return obj

    @property
    def kn_over_d(self) -> float:
        """``kn / D`` [Pa]."""
        return self._inner.kn_over_d

    @property
    def kt_over_kn(self) -> float:
        """``kt / kn`` [-]."""
        return self._inner.kt_over_kn

    @property
    def friction_angle(self) -> float:
        """Friction angle [rad]."""
        return math.radians(self._inner.friction_deg)

    @property
    def friction_deg(self) -> float:
        """Friction angle [deg] (the ``_deg`` view of ``friction_angle``)."""
        return self._inner.friction_deg

    @property
    def density(self) -> float:
        """Density [kg/m^3]."""
        return self._inner.density

    def __repr__(self) -> str:
        return repr(self._inner)
