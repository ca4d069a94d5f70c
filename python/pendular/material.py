"""Material parameters of the spheres."""

from __future__ import annotations

from . import _core


class Material:
    """Mechanical parameters of the solid.

    Parameters (defaults: Table 1 of Duriez et al. 2017, doi:10.1016/j.jmps.2017.03.006):

    - kn_over_d: ``kn / D`` [Pa]; per pair ``kn = kn_over_d * 4 R1 R2 / (R1 + R2)``
      (YADE's FrictMat mapping). Default 10e6.
    - kt_over_kn: ``kt / kn`` [-]. Default 0.21.
    - friction_deg: inter-particle friction angle [deg], in [0, 90). Default 20.
    - density: solid density [kg/m3]. Not in Table 1; default 2500 (glass-like).

    >>> Material(friction_deg=20.0).friction_deg
    20.0
    """

    __slots__ = ("_inner",)

    def __init__(
        self,
        kn_over_d: float = 10e6,
        kt_over_kn: float = 0.21,
        friction_deg: float = 20.0,
        density: float = 2500.0,
    ):
        self._inner = _core.Material(
            float(kn_over_d), float(kt_over_kn), float(friction_deg), float(density)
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
    def friction_deg(self) -> float:
        """Friction angle [deg]."""
        return self._inner.friction_deg

    @property
    def density(self) -> float:
        """Density [kg/m3]."""
        return self._inner.density

    def __repr__(self) -> str:
        return repr(self._inner)
