"""pendular: DEM for wet granular media in the pendular regime.

Rigid spheres held together by capillary bridges solved exactly from the Laplace-Young
equation, with the micromechanical stress decomposition of Duriez, Eghbalian, Wan & Darve,
J. Mech. Phys. Solids (2017), doi:10.1016/j.jmps.2017.03.006. SI units everywhere,
compression positive.
"""
from ._core import __version__

__all__ = ["__version__"]
