"""`pendular convert IN OUT`: move a packing between pendular, LAMMPS/LIGGGHTS, YADE,
GSD and ParaView files (``pendular.io.spheres``).

Examples::

    pendular convert packing.csv packing.data              # LAMMPS read_data input
    pendular convert run.dump packing.csv --frame 0         # first frame of a dump
    pendular convert yade.txt packing.csv --cell 1e-3 1e-3 1e-3
    pendular convert packing.csv yade.txt                   # with a '# cell' line
    pendular convert final.data view.gsd                    # OVITO
    pendular convert in.dat out.csv --from lammps-data      # suffix not telling
"""

from __future__ import annotations

import argparse
import sys


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> argparse.ArgumentParser:
    from pendular.io.spheres import FORMATS

    names = ", ".join(f"{k} ({v})" for k, v in FORMATS.items())
    p = sub.add_parser(
        "convert",
        help="convert a packing between pendular, LAMMPS, YADE, GSD and VTU files",
        description=(
            "Convert a sphere packing file; formats from the suffixes or --from/--to: "
            f"{names}. Units SI throughout."
        ),
    )
    p.add_argument("input", metavar="IN", help="input file")
    p.add_argument("output", metavar="OUT", help="output file (written atomically)")
    p.add_argument("--from", dest="fmt_in", choices=list(FORMATS), help="input format")
    p.add_argument("--to", dest="fmt_out", choices=list(FORMATS), help="output format")
    p.add_argument(
        "--cell",
        nargs=3,
        type=float,
        metavar=("LX", "LY", "LZ"),
        help="periodic box edges [m] (needed for YADE text without a '# cell' line; "
        "replaces the input's otherwise)",
    )
    p.add_argument(
        "--frame",
        type=int,
        default=-1,
        help="frame of a trajectory input (dump, GSD): index, negative from the end "
        "(default -1, the last)",
    )
    p.add_argument(
        "--density",
        type=float,
        default=2500.0,
        help="solid density [kg/m^3] written into a LAMMPS data file when the input "
        "has none (default 2500)",
    )
    p.add_argument(
        "--overlap-tolerance",
        type=float,
        default=None,
        help="refuse overlaps above this fraction of R1 + R2 (default: no check; "
        "pendular.Packing.load checks 0.02)",
    )
    return p


def main(args: argparse.Namespace) -> int:
    from pendular.io import spheres as S

    if args.cell is not None and not all(c > 0 for c in args.cell):
        raise ValueError(f"--cell: is {args.cell}; valid range: three edge lengths > 0 m")
    sph = S.read(args.input, format=args.fmt_in, cell=args.cell, frame=args.frame)
    if sph.cell is None:
        raise S.FormatError(
            args.input, None, "holds no periodic cell; give it with --cell LX LY LZ [m]"
        )
    if args.overlap_tolerance is not None:
        sph.to_packing(args.overlap_tolerance)  # raises on an overlap above the tolerance
    S.write(args.output, sph, format=args.fmt_out, density=args.density)
    cell = (
        "no cell" if sph.cell is None else "cell " + " x ".join(f"{c:.6g}" for c in sph.cell) + " m"
    )
    print(f"{args.input} -> {args.output}: {len(sph)} spheres, {cell}", file=sys.stderr)
    return 0
