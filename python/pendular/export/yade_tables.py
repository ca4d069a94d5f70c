"""Capillary table files for YADE's ``Law2_ScGeom_CapillaryPhys_Capillarity``, from pendular's
exact Laplace-Young bridge solver.

YADE reads ten files named ``M(r=X)`` + ``suffCapFiles`` for X in
1, 1.1, 1.25, 1.5, 1.75, 2, 3, 4, 5, 10 (the radius ratio R2/R1 >= 1), from the folder the
simulation runs in; it interpolates linearly in r between files, in distance between blocks
and in suction inside a block. The layout (YADE's ``examples/capillaryLaplaceYoung/
writesCapFile.m`` writes it, ``TableauD``/``Tableau`` in ``Law2_ScGeom_CapillaryPhys_
Capillarity.cpp`` read it) is plain whitespace-separated text:

    line 1   r                      radius ratio R2/R1 [-]
    line 2   n_D                    number of distance blocks
    then n_D blocks, distances increasing, the first at d* = 0:
      n_rows 0 0 0 0 0 0 0         (YADE reads the first number, ignores the rest of the line)
      n_rows lines of 8 columns, suction increasing, all with the block's d*:
      d*  uc*  V*  F*  delta1  delta2  nn11*  nn33*

with R2 the larger radius, gamma the surface tension:
``d* = d / R2`` (surface-to-surface distance), ``uc* = uc R2 / gamma``, ``V* = V / R2^3``,
``F* = F / (2 pi gamma R2)`` (norm of the attractive force), delta1 and delta2 the filling
angles [deg] on the smaller and on the larger sphere, ``nn11* = nn11 / R2^2`` and
``nn33* = nn33 / R2^2`` (moments of the meniscus normal, ``Sm = 2 nn11 + nn33``).
Only stable bridges that exist are listed; a block lists the suctions at which a bridge
exists at its distance, so YADE finds no bridge (and erases the interaction) beyond the last
block or above a block's last suction. The files are independent of the contact angle's
name in YADE: one set of files holds one contact angle.

Reference: Duriez & Wan, Acta Geotechnica 12 (2017), doi:10.1007/s11440-016-0500-8 (the
table layout); Duriez et al., J. Mech. Phys. Solids (2017), doi:10.1016/j.jmps.2017.03.006.
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

#: The radius ratios R2/R1 [-] whose file names YADE 2023 hard-codes, in its reading order.
YADE_RADIUS_RATIOS = (1.0, 1.1, 1.25, 1.5, 1.75, 2.0, 3.0, 4.0, 5.0, 10.0)

#: Columns of a table row, in file order.
COLUMNS = (
    "d_star",
    "uc_star",
    "v_star",
    "f_star",
    "delta1_deg",
    "delta2_deg",
    "nn11_star",
    "nn33_star",
)

# The last distance block sits this fraction below the largest rupture distance: exactly at
# rupture the two solution branches meet and a solver may report the bridge either way.
RUPTURE_MARGIN = 1e-6


def table_file_name(radius_ratio: float, suffix: str = "") -> str:
    """YADE's file name for ``radius_ratio`` R2/R1 [-]: ``M(r=1.1)`` + ``suffix``."""
    return "M(r=%s)%s" % (_ratio_text(radius_ratio), suffix)


def _ratio_text(r: float) -> str:
    # YADE builds names as "M(r=1.1)", "M(r=2)": %g gives exactly these spellings.
    return "%g" % r


def default_suctions_star(
    n: int = 100, uc_star_min: float = 0.05, uc_star_max: float = 500.0
) -> np.ndarray:
    """A geometric grid of ``n`` dimensionless suctions uc* = uc R2 / gamma [-].

    The default range covers uc from about 20 Pa to 250 kPa for R2 = 0.15 mm in water
    (gamma = 0.073 N/m). YADE finds no bridge below the first or above the last value.
    """
    if int(n) != n or n < 2:
        raise ValueError("n must be an integer >= 2, got %r" % (n,))
    if not (0.0 < uc_star_min < uc_star_max and math.isfinite(uc_star_max)):
        raise ValueError(
            "need 0 < uc_star_min < uc_star_max < inf, got uc_star_min=%r, uc_star_max=%r"
            % (uc_star_min, uc_star_max)
        )
    return np.geomspace(uc_star_min, uc_star_max, int(n))


def _check_inputs(
    radius_ratio: float,
    contact_angle: float,
    suctions_star: Sequence[float] | npt.NDArray[np.float64],
    surface_tension: float,
    reference_radius: float,
) -> npt.NDArray[np.float64]:
    if not (math.isfinite(radius_ratio) and radius_ratio >= 1.0):
        raise ValueError(
            "radius_ratio must be finite and >= 1 (R2/R1 with R2 the larger), got %r"
            % (radius_ratio,)
        )
    if not (math.isfinite(contact_angle) and 0.0 <= contact_angle < 0.5 * math.pi):
        raise ValueError("contact_angle must be in [0, pi/2) rad, got %r rad" % (contact_angle,))
    if not (math.isfinite(surface_tension) and surface_tension > 0.0):
        raise ValueError("surface_tension must be finite and > 0 N/m, got %r" % (surface_tension,))
    if not (math.isfinite(reference_radius) and reference_radius > 0.0):
        raise ValueError("reference_radius must be finite and > 0 m, got %r" % (reference_radius,))
    u = np.asarray(suctions_star, dtype=float)
    if u.ndim != 1 or u.size < 2:
        raise ValueError(
            "suctions_star must be a 1-D sequence of at least 2 values, got shape %r" % (u.shape,)
        )
    if not np.all(np.isfinite(u)) or u[0] <= 0.0:
        raise ValueError("suctions_star must be finite and > 0, got first value %r" % (u[0],))
    if np.any(np.diff(u) <= 0.0):
        i = int(np.argmax(np.diff(u) <= 0.0))
        raise ValueError(
            "suctions_star must be strictly increasing, got %r then %r at index %d"
            % (u[i], u[i + 1], i + 1)
        )
    return u


def _default_solver() -> Any:
    # Imported here, not at module level: the module is also loaded by file path from the
    # benchmark scripts, where the compiled pendular extension may be absent.
    try:
        from pendular import capillary
    except ImportError as exc:
        raise ImportError(
            "pendular.capillary (the Laplace-Young bridge solver) is not in this build; "
            "pass solver= an object with its solve() and rupture_distance()"
        ) from exc
    return capillary


def yade_table(
    radius_ratio: float,
    contact_angle: float,
    suctions_star: Sequence[float] | npt.NDArray[np.float64],
    *,
    n_distances: int = 80,
    distances_star: Sequence[float] | None = None,
    surface_tension: float = 0.073,
    reference_radius: float = 1e-3,
    solver: Any = None,
) -> list[np.ndarray]:
    """The distance blocks of one YADE capillary file, computed by pendular's bridge solver.

    Parameters: ``radius_ratio`` R2/R1 [-] (>= 1); ``contact_angle`` theta [rad] in
    [0, pi/2); ``suctions_star`` strictly increasing dimensionless suctions uc* > 0 [-];
    ``n_distances`` the number of distance blocks, linearly spaced from d* = 0 to just below
    the largest rupture distance over ``suctions_star`` (YADE's writesCapFile spacing), unless
    ``distances_star`` gives them (increasing, the first 0); ``surface_tension`` gamma [N/m]
    and ``reference_radius`` R2 [m] only fix the physical scale at which the solver is called
    (the table is dimensionless, so they do not change it beyond the solver's tolerance);
    ``solver`` a module or object with pendular's ``capillary`` API (default
    ``pendular.capillary``).

    Returns a list of (n_rows, 8) float arrays, columns :data:`COLUMNS`. Raises ValueError on
    bad input, when a bridge does not exist at contact for every suction (suction too high for
    the solver), or when the solver returns non-finite values.
    """
    u = _check_inputs(
        float(radius_ratio),
        float(contact_angle),
        suctions_star,
        float(surface_tension),
        float(reference_radius),
    )
    cap = solver if solver is not None else _default_solver()
    r2 = float(reference_radius)
    r1 = r2 / float(radius_ratio)
    gamma = float(surface_tension)
    theta = float(contact_angle)
    suction = u * gamma / r2  # Pa

    if distances_star is None:
        if int(n_distances) != n_distances or n_distances < 2:
            raise ValueError("n_distances must be an integer >= 2, got %r" % (n_distances,))
        d_rupt = np.asarray(
            cap.rupture_distance(
                r1, r2, suction=suction, surface_tension=gamma, contact_angle=theta
            ),
            dtype=float,
        )
        if (
            d_rupt.shape != suction.shape
            or not np.all(np.isfinite(d_rupt))
            or np.any(d_rupt <= 0.0)
        ):
            raise ValueError(
                "solver's rupture_distance gave non-finite or non-positive values for suctions_star "
                "in [%g, %g]" % (u[0], u[-1])
            )
        d_top = float(d_rupt.max()) * (1.0 - RUPTURE_MARGIN)
        d_star = np.linspace(0.0, d_top / r2, int(n_distances))
    else:
        d_star = np.asarray(distances_star, dtype=float)
        if (
            d_star.ndim != 1
            or d_star.size < 2
            or d_star[0] != 0.0
            or np.any(np.diff(d_star) <= 0.0)
            or not np.all(np.isfinite(d_star))
        ):
            raise ValueError(
                "distances_star must be finite, strictly increasing, at least 2 values, the first 0; "
                "got %r" % (list(d_star[:5]),)
            )

    b = cap.solve(
        r1,
        r2,
        (d_star * r2)[:, None],
        suction=suction[None, :],
        surface_tension=gamma,
        contact_angle=theta,
    )
    exists = np.broadcast_to(np.asarray(b.exists, dtype=bool), (d_star.size, u.size))
    if not np.all(exists[0]):
        missing = u[~exists[0]]
        raise ValueError(
            "no bridge at contact (d = 0) for radius_ratio=%g, contact_angle=%g rad at uc* = %s; "
            "lower the largest suctions_star" % (radius_ratio, theta, np.array2string(missing[:5]))
        )
    cols = [
        np.broadcast_to(d_star[:, None], exists.shape),
        np.broadcast_to(u[None, :], exists.shape),
        np.asarray(b.volume, dtype=float) / r2**3,
        np.asarray(b.force, dtype=float) / (2.0 * math.pi * gamma * r2),
        np.degrees(np.asarray(b.delta1, dtype=float)),
        np.degrees(np.asarray(b.delta2, dtype=float)),
        np.asarray(b.nn11, dtype=float) / r2**2,
        np.asarray(b.nn33, dtype=float) / r2**2,
    ]
    table = np.stack([np.broadcast_to(c, exists.shape) for c in cols], axis=-1)

    blocks: list[np.ndarray] = []
    for i in range(d_star.size):
        rows = table[i][exists[i]]
        if not np.all(np.isfinite(rows)):
            raise ValueError(
                "solver returned non-finite bridge values at d* = %g for radius_ratio=%g"
                % (d_star[i], radius_ratio)
            )
        blocks.append(np.array(rows))
    # YADE interpolates in suction between two rows of a block and indexes the block's last
    # row for its distance: a block needs at least 2 rows. Near the largest rupture distance
    # only the lowest suctions remain, so trailing blocks may fall short and are dropped
    # (YADE then sees no bridge there, as beyond rupture); a short block before a full one
    # would mean the solver's existence is not monotonic in distance.
    while blocks and blocks[-1].shape[0] < 2:
        blocks.pop()
    for i, blk in enumerate(blocks):
        if blk.shape[0] < 2:
            raise ValueError(
                "distance block %d (d* = %g) has %d bridge(s) but a later block has more: "
                "existence is not monotonic in distance" % (i, d_star[i], blk.shape[0])
            )
    if len(blocks) < 2:
        raise ValueError(
            "fewer than 2 usable distance blocks for radius_ratio=%g: widen suctions_star"
            % radius_ratio
        )
    return blocks


def format_yade_table(radius_ratio: float, blocks: Iterable[np.ndarray]) -> str:
    """The text of one YADE capillary file (layout in the module docstring)."""
    blocks = list(blocks)
    out = [_ratio_text(radius_ratio), str(len(blocks))]
    for blk in blocks:
        blk = np.asarray(blk, dtype=float)
        if blk.ndim != 2 or blk.shape[1] != 8:
            raise ValueError("each block must be an (n_rows, 8) array, got shape %r" % (blk.shape,))
        out.append("\t".join([str(blk.shape[0])] + ["0"] * 7))
        for row in blk:
            out.append("\t".join("%.17g" % v for v in row))
    return "\n".join(out) + "\n"


def write_yade_table(
    path: str | os.PathLike[str], radius_ratio: float, blocks: Iterable[np.ndarray]
) -> str:
    """Write one capillary file atomically (temporary file, then rename); returns the path."""
    path = os.fspath(path)
    text = format_yade_table(radius_ratio, blocks)
    tmp = "%s.tmp%d" % (path, os.getpid())
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)
    return path


def write_yade_tables(
    directory: str | os.PathLike[str],
    contact_angle: float,
    suctions_star: Sequence[float] | npt.NDArray[np.float64] | None = None,
    *,
    radius_ratios: Sequence[float] = YADE_RADIUS_RATIOS,
    suffix: str = "",
    n_distances: int = 80,
    surface_tension: float = 0.073,
    reference_radius: float = 1e-3,
    solver: Any = None,
) -> list[str]:
    """Write YADE's ten capillary files ``M(r=X)<suffix>`` into ``directory``; returns their paths.

    ``contact_angle`` theta [rad]; ``suctions_star`` the dimensionless suctions uc* = uc R2 / gamma
    [-] (default :func:`default_suctions_star`); set ``suffCapFiles=suffix`` on YADE's
    ``Law2_ScGeom_CapillaryPhys_Capillarity`` and run YADE in ``directory``. YADE needs all ten
    ratios even when the packing uses few; other ``radius_ratios`` are allowed for other uses.
    See :func:`yade_table` for the other parameters.

    Example (with the compiled solver)::

        import math
        from pendular.export import yade_tables
        yade_tables.write_yade_tables("tables", math.radians(10.0),
                                      yade_tables.default_suctions_star(60, 5.0, 40.0))
    """
    if any(c in suffix for c in "/\\\0"):
        raise ValueError("suffix must not contain path separators, got %r" % (suffix,))
    u = default_suctions_star() if suctions_star is None else suctions_star
    os.makedirs(directory, exist_ok=True)
    paths = []
    for r in radius_ratios:
        blocks = yade_table(
            r,
            contact_angle,
            u,
            n_distances=n_distances,
            surface_tension=surface_tension,
            reference_radius=reference_radius,
            solver=solver,
        )
        paths.append(
            write_yade_table(
                os.path.join(os.fspath(directory), table_file_name(r, suffix)), r, blocks
            )
        )
    return paths


def read_yade_table(path: str | os.PathLike[str]) -> tuple[float, list[np.ndarray]]:
    """Read a YADE capillary file the way YADE does; returns (radius_ratio, blocks)."""
    with open(path) as f:
        lines = f.read().split("\n")
    it = iter(lines)
    n_d = None
    try:
        r = float(next(it).split()[0])
        n_d = int(next(it).split()[0])
        blocks = []
        for _ in range(n_d):
            n_rows = int(float(next(it).split()[0]))
            rows = [[float(v) for v in next(it).split()] for _ in range(n_rows)]
            if any(len(row) != 8 for row in rows):
                raise ValueError("%s: a row does not have 8 columns" % (path,))
            blocks.append(np.array(rows, dtype=float).reshape(n_rows, 8))
    except (StopIteration, IndexError):
        raise ValueError(
            "%s: file ends before the %s announced distance blocks" % (path, n_d)
        ) from None
    return r, blocks


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m pendular.export.yade_tables OUT_DIR --theta-deg 10 [--uc-star-min ..]``."""
    import argparse

    ap = argparse.ArgumentParser(
        prog="python -m pendular.export.yade_tables",
        description="Write YADE's ten capillary files M(r=X) from pendular's bridge solver.",
    )
    ap.add_argument("out_dir")
    ap.add_argument("--theta-deg", type=float, required=True, help="contact angle [deg]")
    ap.add_argument(
        "--uc-star-min", type=float, default=0.05, help="smallest uc* = uc R2/gamma [-]"
    )
    ap.add_argument("--uc-star-max", type=float, default=500.0, help="largest uc* [-]")
    ap.add_argument("--n-uc", type=int, default=100, help="number of suctions (geometric grid)")
    ap.add_argument("--n-distances", type=int, default=80, help="distance blocks per file")
    ap.add_argument("--suffix", default="", help="file name suffix (YADE's suffCapFiles)")
    a = ap.parse_args(argv)
    try:
        u = default_suctions_star(a.n_uc, a.uc_star_min, a.uc_star_max)
        for p in write_yade_tables(
            a.out_dir, math.radians(a.theta_deg), u, suffix=a.suffix, n_distances=a.n_distances
        ):
            print(p)
    except (ValueError, ImportError) as exc:
        print("yade_tables: error: %s" % exc)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
