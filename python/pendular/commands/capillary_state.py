"""`pendular capillary-state`: capillary analysis of a packing file at one or more
suctions, without dynamics (a DEM state, a packing from tomography).

Example::

    pendular capillary-state packing.csv --suction 1000 4000 40000 --theta-deg 10
    pendular capillary-state packing.csv --suction 4000 --rule contact --out state.csv
    pendular capillary-state packing.csv --suction 4000 --json

Prints one line per suction (bridges, Sr, p_cap, p_cap_dem, Bishop's -uc Sr); ``--out``
writes every quantity (one row per suction, ``pendular.quantities`` names) as a
``pendular-timeseries v2`` CSV (and its ``.meta.json`` sidecar), atomically; ``--json``
prints the rows as JSON.
"""

from __future__ import annotations

import argparse
import json
import math

from .. import _core
from .._args import cli_angle, cli_type


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "capillary-state",
        help="capillary analysis of a packing file (bridges, saturation, capillary stresses)",
        description="Capillary analysis of a pendular-packing v1 file at imposed suction(s), SI units.",
    )
    p.add_argument("packing", help="pendular-packing v1 CSV file")
    d = _core.DEFAULTS
    p.add_argument(
        "--suction",
        type=cli_type("pressure"),
        nargs="+",
        required=True,
        help="suction(s) uc [Pa] or '4 kPa', > 0",
    )
    p.add_argument(
        "--surface-tension",
        type=cli_type("surface_tension"),
        default=None,
        help=f"surface tension [N/m] (default {d.surface_tension:g})",
    )
    p.add_argument(
        "--contact-angle",
        type=cli_type("angle"),
        default=None,
        help="contact angle [rad] or '10 deg', in [0, pi/2) "
        f"(default {math.degrees(d.contact_angle):g} deg)",
    )
    p.add_argument("--theta-deg", type=float, default=None, help="the contact angle in degrees")
    p.add_argument(
        "--rule",
        choices=["equilibrium", "contact"],
        default=None,
        help="bridges between every pair with a solution (default) or at contacts only",
    )
    p.add_argument(
        "--overlap",
        choices=["zero", "geometric"],
        default=None,
        help="bridges of overlapping spheres at d = 0 (default, as YADE) or overlapped",
    )
    p.add_argument(
        "--table", action="store_true", help="solve with a cached table instead of exactly"
    )
    p.add_argument(
        "--overlap-tolerance",
        type=float,
        default=None,
        help=f"largest accepted overlap as a fraction of R1 + R2 (default {d.overlap_tolerance:g})",
    )
    p.add_argument("--out", metavar="CSV", help="write all quantities, one row per suction")
    p.add_argument("--json", action="store_true", help="print the rows as JSON")
    return p


def main(args: argparse.Namespace) -> int:
    import pendular
    from pendular.commands import check_output_file
    from pendular.io.table import write_table

    if args.out is not None:
        check_output_file(args.out, "--out")
    pk = pendular.Packing.load(args.packing, args.overlap_tolerance)
    theta = cli_angle(args)
    rows = []
    for uc in args.suction:
        st = pendular.capillary_state(
            pk,
            uc,
            surface_tension=args.surface_tension,
            contact_angle=theta,
            rule=args.rule,
            overlap=args.overlap,
            exact=not args.table,
        )
        rows.append(st.row())
        if not args.json:
            print(
                f"uc = {uc:g} Pa: {st.n_bridges} bridges ({st.n_contact_bridges} at contacts), "
                f"Sr = {st.saturation:.5g}, p_cap = {st.p_cap:.5g} Pa, "
                f"p_cap_dem = {float(pendular.quantities.mean_scalar(st.sigma_cap_dem)):.5g} Pa, "
                f"-uc Sr = {st.p_bishop:.5g} Pa (overlap '{st.overlap}', rule '{st.rule}')"
            )
    if args.json:
        print(json.dumps(rows, indent=1))
    if args.out:
        cols = {k: [r[k] for r in rows] for k in rows[0]}
        write_table(args.out, cols, meta={"packing": args.packing, "n_particles": len(pk)})
        if not args.json:
            print(f"wrote {args.out}")
    return 0
