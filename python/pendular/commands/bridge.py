"""`pendular bridge`: solve one capillary bridge exactly, print it, optionally plot it.

Example::

    pendular bridge --r1 1.25e-4 --r2 1.5e-4 --distance 2e-6 --suction 4000 --theta-deg 10
    pendular bridge --r1 1e-4 --r2 1e-4 --distance 0 --suction 2000 --json
    pendular bridge --r1 1e-4 --r2 2e-4 --distance 5e-6 --suction 1000 --plot bridge.png
    pendular bridge --r1 1e-4 --r2 1e-4 --distance 1e-5 --volume 1e-14 --theta-deg 10
    pendular bridge --r1 1e-4 --r2 1e-4 --volume 1e-14 --receding-deg 5 --advancing-deg 35 \
        --path 0,3e-5,0 --plot loop.png
"""

from __future__ import annotations

import argparse
import json
import math
from typing import TYPE_CHECKING

import numpy as np

from pendular.commands import check_output_file
from pendular.io.atomic import savefig

from .. import _core
from .._args import cli_angle, cli_type

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..capillary import F64
    from ..hysteresis import QuasiStaticPath


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "bridge",
        help="solve one capillary bridge exactly (Laplace-Young) and print or plot it",
        description="Solve the stable Laplace-Young capillary bridge between two spheres (SI units).",
    )
    length, d = cli_type("length"), _core.DEFAULTS
    p.add_argument("--r1", type=length, required=True, help="radius of sphere 1 [m] or '0.1 mm'")
    p.add_argument("--r2", type=length, required=True, help="radius of sphere 2 [m]")
    p.add_argument(
        "--distance",
        type=length,
        help="surface-to-surface distance [m] (0 touching, < 0 overlap); required "
        "unless --path is given",
    )
    liquid = p.add_mutually_exclusive_group(required=True)
    liquid.add_argument(
        "--suction",
        type=cli_type("pressure"),
        help="imposed suction uc = u_gas - u_liquid [Pa] or '4 kPa'",
    )
    liquid.add_argument(
        "--volume",
        type=cli_type("volume"),
        help="imposed liquid volume of the bridge [m^3] or '1e4 um^3' (constant-volume "
        "bridge: its suction is solved for; the stable, contact-connected solution)",
    )
    p.add_argument(
        "--surface-tension",
        type=cli_type("surface_tension"),
        default=d.surface_tension,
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
        "--unstable",
        action="store_true",
        help="with --suction: return the unstable (smaller-volume) solution",
    )
    p.add_argument("--json", action="store_true", help="print the bridge as JSON")
    p.add_argument(
        "--plot", metavar="PNG", help="draw the meniscus between the two spheres into this file"
    )
    # Contact-angle hysteresis: a quasi-static path of the bridge (pendular.hysteresis).
    h = p.add_argument_group("contact-angle hysteresis (with --path)")
    h.add_argument("--receding-deg", type=float, help="receding contact angle [deg] in [0, 90)")
    h.add_argument("--advancing-deg", type=float, help="advancing contact angle [deg] in [0, 90)")
    h.add_argument(
        "--path",
        help="comma-separated distances [m] the bridge is taken through in turn "
        "(e.g. 0,3e-5,0: separation then approach); prints and with --plot draws the "
        "force-distance loop",
    )
    h.add_argument(
        "--steps",
        type=int,
        default=20,
        help="points on each leg of --path, its end included (default 20)",
    )
    return p


def _path_distances(args: argparse.Namespace) -> F64:
    try:
        corners = [float(x) for x in args.path.split(",")]
    except ValueError as exc:
        raise ValueError(
            f"--path: must be comma-separated distances in m, got {args.path!r}"
        ) from exc
    if args.steps < 1:
        raise ValueError(f"--steps: must be an integer >= 1, got {args.steps}")
    legs = [np.array(corners[:1])]
    for a, b in zip(corners[:-1], corners[1:], strict=True):
        legs.append(np.linspace(a, b, args.steps + 1)[1:])
    return np.concatenate(legs)


def _loop(args: argparse.Namespace) -> int:
    from pendular import capillary

    if args.receding_deg is None or args.advancing_deg is None:
        raise ValueError("--path: needs --receding-deg and --advancing-deg")
    if args.unstable:
        raise ValueError("--unstable: does not apply to --path")
    d = _path_distances(args)
    p = capillary.quasi_static_path(
        args.r1,
        args.r2,
        d,
        volume=args.volume,
        suction=args.suction,
        surface_tension=args.surface_tension,
        receding_angle=math.radians(args.receding_deg),
        advancing_angle=math.radians(args.advancing_deg),
    )
    cols = {
        "distance_m": p.distance,
        "force_n": p.force,
        "suction_pa": p.suction,
        "volume_m3": p.volume,
        "delta1_deg": np.degrees(p.delta1),
        "delta2_deg": np.degrees(p.delta2),
        "angle1_deg": np.degrees(p.contact_angle1),
        "angle2_deg": np.degrees(p.contact_angle2),
        "pinned1": p.pinned1,
        "pinned2": p.pinned2,
        "exists": p.exists,
        "work_j": p.work,
    }
    if args.json:
        print(json.dumps({k: v.tolist() for k, v in cols.items()}, indent=2))
    else:
        print("  ".join(f"{k:>12}" for k in cols))
        for i in range(len(d)):
            print(
                "  ".join(
                    f"{v[i]!s:>12}" if v.dtype == bool else f"{v[i]:12.6g}" for v in cols.values()
                )
            )
        alive = p.work[p.exists]
        last = float(alive[-1]) if len(alive) else 0.0
        print(f"work done on the bridge over the path (dissipated on a closed cycle): {last:.6g} J")
    if args.plot:
        _plot_loop(args, p, args.plot)
        if not args.json:
            print(f"plot written to {args.plot}")
    return 0


def _plot_loop(args: argparse.Namespace, p: QuasiStaticPath, path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(9, 3.8))
    e = p.exists
    ax.plot(p.distance[e], p.force[e], "o-", ms=3)
    ax.set_xlabel("distance [m]")
    ax.set_ylabel("force [N]")
    ax.set_title(
        f"theta_r = {args.receding_deg:g} deg, theta_a = {args.advancing_deg:g} deg",
        fontsize=10,
    )
    bx.plot(p.distance[e], np.degrees(p.contact_angle1[e]), "o-", ms=3, label="sphere 1")
    bx.plot(p.distance[e], np.degrees(p.contact_angle2[e]), "s--", ms=3, label="sphere 2")
    bx.set_xlabel("distance [m]")
    bx.set_ylabel("contact angle [deg]")
    bx.legend()
    fig.tight_layout()
    _save_atomic(fig, path)


def _save_atomic(fig: Figure, path: str) -> None:
    import matplotlib.pyplot as plt

    try:
        savefig(fig, path, dpi=150)  # atomic, usual permissions (umask)
    finally:
        plt.close(fig)


def _bridge_dict(args: argparse.Namespace) -> tuple[dict[str, object], float]:
    from pendular import capillary

    a = cli_angle(args)
    theta = _core.DEFAULTS.contact_angle if a is None else a
    b: capillary.Bridge
    if args.volume is not None:
        if args.unstable:
            raise ValueError(
                "--unstable: applies to --suction only (at imposed volume the stable, "
                "contact-connected bridge is returned)"
            )
        b = vb = capillary.solve_volume(
            args.r1,
            args.r2,
            args.distance,
            args.volume,
            surface_tension=args.surface_tension,
            contact_angle=theta,
        )
        out = {
            "r1_m": args.r1,
            "r2_m": args.r2,
            "distance_m": args.distance,
            "imposed_volume_m3": args.volume,
            "surface_tension_n_per_m": args.surface_tension,
            "contact_angle_rad": theta,
            "suction_pa": float(vb.suction),
            # Which imposed-suction solution this bridge is ("none" beyond rupture).
            "branch": ("stable" if bool(vb.suction_stable) else "unstable")
            if bool(vb.exists)
            else "none",
            "rupture_distance_m": float(
                capillary.rupture_distance_volume(
                    args.r1,
                    args.r2,
                    args.volume,
                    surface_tension=args.surface_tension,
                    contact_angle=theta,
                )
            ),
        }
        # The profile is drawn at the solved suction on the branch the bridge lies on
        # (none beyond the constant-volume rupture).
        args.suction = float(vb.suction) if bool(vb.exists) else None
        args.unstable = not bool(vb.suction_stable)
    else:
        b = capillary.solve(
            args.r1,
            args.r2,
            args.distance,
            suction=args.suction,
            surface_tension=args.surface_tension,
            contact_angle=theta,
            stable=not args.unstable,
        )
        out = {
            "r1_m": args.r1,
            "r2_m": args.r2,
            "distance_m": args.distance,
            "suction_pa": args.suction,
            "surface_tension_n_per_m": args.surface_tension,
            "contact_angle_rad": theta,
            "branch": "unstable" if args.unstable else "stable",
            "rupture_distance_m": float(
                capillary.rupture_distance(
                    args.r1,
                    args.r2,
                    suction=args.suction,
                    surface_tension=args.surface_tension,
                    contact_angle=theta,
                )
            ),
        }
    units = {
        "exists": "",
        "delta1": "rad",
        "delta2": "rad",
        "volume": "m3",
        "area": "m2",
        "neck_radius": "m",
        "force": "N",
        "force2": "N",
        "wetted_area1": "m2",
        "wetted_area2": "m2",
        "contact_line1": "m",
        "contact_line2": "m",
        "nn11": "m2",
        "nn33": "m2",
    }
    for k, u in units.items():
        v = getattr(b, k)
        out[f"{k}_{u}" if u else k] = bool(v) if k == "exists" else float(v)
    return out, theta


def _plot(args: argparse.Namespace, theta: float, path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    from matplotlib.patches import Circle

    from pendular import capillary

    if args.suction is None:
        z = y = np.zeros(0)
    else:
        z, y = capillary.profile(
            args.r1,
            args.r2,
            args.distance,
            suction=args.suction,
            surface_tension=args.surface_tension,
            contact_angle=theta,
            stable=not args.unstable,
        )
    fig, ax = plt.subplots(figsize=(6, 4))
    c2 = args.r1 + args.r2 + args.distance
    for c, r in ((0.0, args.r1), (c2, args.r2)):
        ax.add_patch(Circle((c, 0.0), r, color="0.75", zorder=1))
    if len(z):
        zz = np.concatenate([z, z[::-1]])
        yy = np.concatenate([y, -y[::-1]])
        ax.fill(zz, yy, color="tab:blue", alpha=0.35, zorder=0, label="liquid")
        ax.plot(z, y, "tab:blue", z, -y, "tab:blue", zorder=2)
        title = "meniscus"
    else:
        title = "no bridge (beyond rupture)"
    ax.set_aspect("equal")
    ax.set_xlim(-1.1 * args.r1, c2 + 1.1 * args.r2)
    h = 1.1 * max(args.r1, args.r2)
    ax.set_ylim(-h, h)
    ax.set_xlabel("z [m]")
    ax.set_ylabel("y [m]")
    imposed = f"V = {args.volume:g} m^3, " if args.volume is not None else ""
    uc = "" if args.suction is None else f"uc = {args.suction:g} Pa, "
    ax.set_title(
        f"{title}: {imposed}{uc}\ntheta = {math.degrees(theta):g} deg, d = {args.distance:g} m",
        fontsize=10,
    )
    fig.tight_layout()
    try:
        savefig(fig, path, dpi=150)  # atomic, usual permissions (umask)
    finally:
        plt.close(fig)


def main(args: argparse.Namespace) -> int:
    if args.plot is not None:
        check_output_file(args.plot, "--plot")
    if args.path is not None:
        return _loop(args)
    if args.distance is None:
        raise ValueError("--distance: required (or give --path)")
    out, theta = _bridge_dict(args)
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        width = max(len(k) for k in out)
        for k, v in out.items():
            print(f"{k:<{width}}  {v:.10g}" if isinstance(v, float) else f"{k:<{width}}  {v}")
    if args.plot:
        _plot(args, theta, args.plot)
        if not args.json:
            print(f"plot written to {args.plot}")
    return 0
