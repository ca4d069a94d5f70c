"""YADE capillary-table exporter (pendular.export.yade_tables).

Most tests drive the exporter with a small fake solver that follows pendular's capillary
contract (``solve`` with numpy broadcasting, ``rupture_distance``) and is scale-free: its
outputs depend only on the dimensionless groups d/R2, uc R2/gamma, R2/R1 and theta, so the
dimensionless table must not depend on the reference radius or surface tension used to call
it. The last test runs the real solver when the build has it.
"""

from __future__ import annotations

import math
import os
import sys
import types

import numpy as np
import pytest
from pendular.export import yade_tables as yt


class _Bridges:
    pass


def _groups(r1, r2, suction, gamma):
    big = np.maximum(r1, r2)
    return big, suction * big / gamma, big / np.minimum(r1, r2)


def _d_rupt_star(u_star, ratio, theta):
    # decreasing in suction and radius ratio, like the real rupture distance
    return 0.4 / (1.0 + 0.05 * u_star) / ratio**0.2 * (1.0 + theta / 2.0)


def fake_rupture_distance(r1, r2, suction, surface_tension, contact_angle):
    r1, r2, suction = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (r1, r2, suction)))
    big, u_star, ratio = _groups(r1, r2, suction, surface_tension)
    return big * _d_rupt_star(u_star, ratio, contact_angle)


def fake_solve(r1, r2, distance, suction, surface_tension=0.073, contact_angle=0.0):
    r1, r2, d, suction = np.broadcast_arrays(
        *(np.asarray(v, dtype=float) for v in (r1, r2, distance, suction))
    )
    big, u_star, ratio = _groups(r1, r2, suction, surface_tension)
    d_star = d / big
    eps = 1.0 - d_star / _d_rupt_star(u_star, ratio, contact_angle)
    b = _Bridges()
    b.exists = eps >= 0.0
    nan = np.where(b.exists, 1.0, np.nan)  # the contract leaves missing bridges undefined
    b.delta1 = (0.2 + 0.3 * eps + 0.01 * ratio) * nan
    b.delta2 = (0.15 + 0.2 * eps) * nan
    b.force = (
        2.0
        * math.pi
        * surface_tension
        * big
        * math.cos(contact_angle)
        * (0.9 + 0.1 * eps)
        / ratio
        * nan
    )
    b.volume = big**3 * 0.01 * (1.0 + eps) / (1.0 + u_star) * nan
    b.nn11 = big**2 * 0.1 * (1.0 + eps) * nan
    b.nn33 = big**2 * 0.05 * (1.0 + 0.5 * eps) * nan
    return b


FAKE = types.SimpleNamespace(solve=fake_solve, rupture_distance=fake_rupture_distance)
THETA = math.radians(10.0)
U = np.geomspace(1.0, 100.0, 12)


def expected_row(d_star, u_star, ratio, theta):
    """The fake's dimensionless outputs, written independently of the exporter's scaling."""
    eps = 1.0 - d_star / _d_rupt_star(u_star, ratio, theta)
    return np.array(
        [
            d_star,
            u_star,
            0.01 * (1.0 + eps) / (1.0 + u_star),
            math.cos(theta) * (0.9 + 0.1 * eps) / ratio,
            math.degrees(0.2 + 0.3 * eps + 0.01 * ratio),
            math.degrees(0.15 + 0.2 * eps),
            0.1 * (1.0 + eps),
            0.05 * (1.0 + 0.5 * eps),
        ]
    )


def test_writes_the_ten_files_yade_opens(tmp_path):
    paths = yt.write_yade_tables(tmp_path, THETA, U, solver=FAKE, n_distances=20, suffix="_t10")
    names = sorted(os.listdir(tmp_path))
    want = sorted(
        "M(r=%s)_t10" % s for s in ("1", "1.1", "1.25", "1.5", "1.75", "2", "3", "4", "5", "10")
    )
    assert names == want  # also: no temporary file left behind
    assert [os.path.basename(p) for p in paths] == [
        "M(r=%s)_t10" % s for s in ("1", "1.1", "1.25", "1.5", "1.75", "2", "3", "4", "5", "10")
    ]


@pytest.mark.parametrize("ratio", [1.0, 1.25, 10.0])
def test_layout_and_dimensionless_values(tmp_path, ratio):
    path = yt.write_yade_table(
        tmp_path / "M", ratio, yt.yade_table(ratio, THETA, U, solver=FAKE, n_distances=25)
    )
    lines = open(path).read().splitlines()
    assert float(lines[0]) == ratio
    r, blocks = yt.read_yade_table(path)
    assert r == ratio and int(lines[1]) == len(blocks)
    d_prev = -1.0
    for blk in blocks:
        assert blk.shape[1] == 8 and blk.shape[0] >= 2  # YADE interpolates between 2 rows
        assert np.all(blk[:, 0] == blk[0, 0])  # one distance per block
        assert blk[0, 0] > d_prev
        d_prev = blk[0, 0]
        assert np.all(np.diff(blk[:, 1]) > 0)  # suction increasing
        assert np.all(np.isfinite(blk))
        for row in blk:
            # 1e-12 relative: the exporter and this test scale the same numbers in a
            # different order, so only rounding separates them
            np.testing.assert_allclose(
                row, expected_row(row[0], row[1], ratio, THETA), rtol=1e-12, atol=1e-15
            )
    assert (
        blocks[0][0, 0] == 0.0 and blocks[0].shape[0] == U.size
    )  # every suction bridges at contact
    # the last block sits just below the largest rupture distance (lowest suction)
    d_top = _d_rupt_star(U[0], ratio, THETA)
    assert blocks[-1][0, 0] <= d_top and blocks[-1][0, 0] > 0.9 * d_top
    # a row is listed exactly when the bridge exists: rows per block fall with distance
    counts = [b.shape[0] for b in blocks]
    assert counts == sorted(counts, reverse=True) and counts[-1] < counts[0]
    for blk in blocks:
        listed = set(blk[:, 1])
        exists = {u for u in U if blk[0, 0] <= _d_rupt_star(u, ratio, THETA)}
        assert listed == exists


def test_table_does_not_depend_on_the_physical_scale():
    a = yt.yade_table(
        1.5, THETA, U, solver=FAKE, n_distances=15, reference_radius=1e-3, surface_tension=0.073
    )
    b = yt.yade_table(
        1.5, THETA, U, solver=FAKE, n_distances=15, reference_radius=1.37e-4, surface_tension=0.05
    )
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=False):
        np.testing.assert_allclose(x, y, rtol=1e-12, atol=1e-15)  # rounding only


def test_explicit_distances():
    d = np.array([0.0, 0.01, 0.05, 0.1])
    blocks = yt.yade_table(1.1, THETA, U, solver=FAKE, distances_star=d)
    assert [blk[0, 0] for blk in blocks] == list(d)


def test_default_solver_is_pendular_capillary(tmp_path, monkeypatch):
    import pendular

    fake_mod = types.ModuleType("pendular.capillary")
    fake_mod.solve, fake_mod.rupture_distance = fake_solve, fake_rupture_distance
    monkeypatch.setitem(sys.modules, "pendular.capillary", fake_mod)
    monkeypatch.setattr(pendular, "capillary", fake_mod, raising=False)
    blocks = yt.yade_table(2.0, THETA, U, n_distances=10)
    np.testing.assert_allclose(blocks[0][0], expected_row(0.0, U[0], 2.0, THETA), rtol=1e-12)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(contact_angle=2.0), "contact_angle"),
        (dict(contact_angle=-0.1), "contact_angle"),
        (dict(radius_ratio=0.5), "radius_ratio"),
        (dict(suctions_star=[1.0, 3.0, 2.0]), "strictly increasing"),
        (dict(suctions_star=[0.0, 1.0]), "suctions_star"),
        (dict(suctions_star=[1.0]), "at least 2"),
        (dict(n_distances=1), "n_distances"),
        (dict(surface_tension=-1.0), "surface_tension"),
        (dict(reference_radius=0.0), "reference_radius"),
        (dict(distances_star=[0.1, 0.2]), "distances_star"),
    ],
)
def test_bad_input_names_the_parameter(kwargs, match):
    args = dict(radius_ratio=1.1, contact_angle=THETA, suctions_star=U)
    args.update({k: v for k, v in kwargs.items() if k in args})
    extra = {k: v for k, v in kwargs.items() if k not in args}
    with pytest.raises(ValueError, match=match):
        yt.yade_table(
            args["radius_ratio"], args["contact_angle"], args["suctions_star"], solver=FAKE, **extra
        )


def test_suction_without_bridge_at_contact_is_an_error():
    def solve_no_high_suction(r1, r2, distance, suction, surface_tension=0.073, contact_angle=0.0):
        b = fake_solve(r1, r2, distance, suction, surface_tension, contact_angle)
        _, u_star, _ = _groups(
            *np.broadcast_arrays(
                np.asarray(r1, float), np.asarray(r2, float), np.asarray(suction, float)
            ),
            surface_tension,
        )
        b.exists = b.exists & (np.broadcast_to(u_star, b.exists.shape) < 50.0)
        return b

    solver = types.SimpleNamespace(
        solve=solve_no_high_suction, rupture_distance=fake_rupture_distance
    )
    with pytest.raises(ValueError, match="no bridge at contact"):
        yt.yade_table(1.0, THETA, U, solver=solver, n_distances=10)


def test_non_finite_solver_output_is_an_error():
    def solve_nan(*a, **k):
        b = fake_solve(*a, **k)
        b.force = np.where(b.exists, np.nan, b.force)
        return b

    with pytest.raises(ValueError, match="non-finite"):
        yt.yade_table(
            1.0,
            THETA,
            U,
            solver=types.SimpleNamespace(solve=solve_nan, rupture_distance=fake_rupture_distance),
            n_distances=10,
        )


def test_file_names_match_yade_spelling():
    assert [yt.table_file_name(r) for r in yt.YADE_RADIUS_RATIOS] == [
        "M(r=1)",
        "M(r=1.1)",
        "M(r=1.25)",
        "M(r=1.5)",
        "M(r=1.75)",
        "M(r=2)",
        "M(r=3)",
        "M(r=4)",
        "M(r=5)",
        "M(r=10)",
    ]
    with pytest.raises(ValueError, match="suffix"):
        yt.write_yade_tables("/tmp", THETA, U, solver=FAKE, suffix="a/b")


def test_with_the_real_solver_force_matches_eq30():
    """With pendular's solver: each row's F* equals Eq. 30 in YADE's scaling, from its delta1.

    F / (2 pi gamma R2) = (R1/R2) sin d1 [uc* (R1/R2) sin d1 / 2 + sin(theta + d1)]; 1e-9
    relative: both sides come from the same solution, rounding and the degree conversion only.
    """
    cap = pytest.importorskip("pendular.capillary")
    if not hasattr(cap, "solve"):
        pytest.skip("pendular.capillary.solve not in this build")
    ratio = 1.1
    blocks = yt.yade_table(ratio, THETA, np.geomspace(5.0, 40.0, 6), n_distances=12)
    for blk in blocks:
        d1 = np.radians(blk[:, 4])
        q = 1.0 / ratio
        f = q * np.sin(d1) * (blk[:, 1] * q * np.sin(d1) / 2.0 + np.sin(THETA + d1))
        np.testing.assert_allclose(blk[:, 3], f, rtol=1e-9)
