"""The exceptions pendular raises beyond Python's own.

- ``ValueError``: a bad argument (the message names the parameter, its value and the
  valid range).
- ``OSError`` and its subclasses (``FileNotFoundError``, ``PermissionError``, ...): the
  operating system refused a file operation; ``filename`` is the path.
- :class:`CorruptFileError` (a ``ValueError``): a file was read but is not a valid file of
  its kind (checksum, truncation, a field the constructors refuse, a bad line).
- :class:`SimulationError` (a ``RuntimeError``): a run went unstable, or the engine
  failed internally; the message says where and how to fix it.
"""

from __future__ import annotations


class CorruptFileError(ValueError):
    """A file that is not what it claims to be.

    Attributes: ``path`` (the file, str) and ``what`` (what is wrong, str), when the
    engine raised it.
    """

    path: str | None = None
    what: str | None = None


class SimulationError(RuntimeError):
    """A run stopped on numerical trouble (or an internal failure of the engine).

    Attributes, when the engine raised it: ``step`` (int, the step count at the check),
    ``item`` (``"particle 12"``, ``"pair 3-17"``, ``"cell"`` or ``"the sample"``; user ids),
    ``quantity`` (what was checked, with its unit), ``value`` and ``limit`` (floats, in
    that unit) and ``hint`` (how to fix it). The simulation is left at the failing step.
    """

    step: int | None = None
    item: str | None = None
    quantity: str | None = None
    value: float | None = None
    limit: float | None = None
    hint: str | None = None


__all__ = ["CorruptFileError", "SimulationError"]
