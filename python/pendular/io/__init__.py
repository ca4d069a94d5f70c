"""Files in and out: atomic writes, tidy time-series tables, ParaView VTK, and the
packing and trajectory files of other codes (LAMMPS/LIGGGHTS, YADE, GSD).

- ``read_spheres`` / ``write_spheres`` (``pendular.io.spheres``): packings in the
  pendular, LAMMPS data and dump, YADE text, GSD and VTU formats, by suffix or name;
- ``read_table``: a time-series table as a pandas DataFrame (``pendular.io.dataframe``;
  the numpy reader is ``pendular.io.table.read_table``); ``write_parquet``;
- ``GsdTrajectory`` (``pendular.io.gsdfile``): GSD trajectories for OVITO, with
  contacts and capillary bridges as bonds.

Pure Python (numpy; pandas, pyarrow and gsd where those files are used); only the
pendular packing format needs the compiled extension.
"""

from .dataframe import read_table, write_parquet
from .gsdfile import GsdTrajectory
from .spheres import FORMATS, FormatError, Spheres
from .spheres import read as read_spheres
from .spheres import write as write_spheres

__all__ = [
    "FORMATS",
    "FormatError",
    "GsdTrajectory",
    "Spheres",
    "read_spheres",
    "read_table",
    "write_parquet",
    "write_spheres",
]
