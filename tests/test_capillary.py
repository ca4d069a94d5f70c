"""Python API of the capillary bridge solver and table (pendular.capillary)."""

from __future__ import annotations

import csv
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest
from pendular import capillary

HERE = os.path.dirname(os.path.abspath(__file__))
GAMMA = 0.073


def _reference_rows():
    with open(os.path.join(HERE, "reference", "capillary_bridges.csv")) as fh:
        lines = [line for line in fh if not line.startswith("#")]
    return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(lines)]


def test_reference_bridges_from_an_independent_solver():
    """Against scipy DOP853 at rtol 1e-13 (tests/reference/generate_capillary_reference.py):
    both solvers are accurate far below 1e-6, the issue's precision requirement, which is
    the bound. Dimensionless case: R1 = 1 m, gamma = 1 N/m."""
    rows = _reference_rows()
    assert len(rows) == 108

    def col(k: str) -> np.ndarray:
        return np.array([r[k] for r in rows])

    b = capillary.solve(
        1.0,
        col("ratio"),
        col("distance_star"),
        suction=col("suction_star"),
        surface_tension=1.0,
        contact_angle=col("theta_rad"),
    )
    assert b.exists.all()
    for name in ("delta1", "delta2", "volume", "area", "nn33", "force"):
        rel = np.abs(getattr(b, name) / col(name) - 1.0)
        assert rel.max() < 1e-6, (name, rel.max(), int(rel.argmax()))
    d = capillary.rupture_distance(
        1.0,
        col("ratio"),
        suction=col("suction_star"),
        surface_tension=1.0,
        contact_angle=col("theta_rad"),
    )
    assert np.abs(d / col("rupture_distance_star") - 1.0).max() < 1e-6


def test_broadcasting_shapes_and_dtypes():
    d = np.linspace(0.0, 1e-5, 4).reshape(4, 1)
    uc = np.array([1000.0, 3000.0, 9000.0])
    b = capillary.solve(1e-4, 1.3e-4, d, suction=uc, contact_angle=0.1)
    assert b.force.shape == (4, 3) and b.exists.shape == (4, 3)
    assert b.exists.dtype == bool and b.force.dtype == np.float64
    s = capillary.solve(1e-4, 1.3e-4, 1e-6, suction=3000.0)
    assert np.ndim(s.force) == 0 and bool(s.exists)
    # Elementwise equal to scalar solves.
    one = capillary.solve(1e-4, 1.3e-4, d[2, 0], suction=uc[1], contact_angle=0.1)
    assert b.force[2, 1] == one.force


def test_force_symmetry_and_eq36_identity():
    """Eq. 30 from both spheres and Eq. 36 hold to the solver's accuracy (~1e-9): 1e-7."""
    theta = np.radians([0.0, 15.0, 45.0])[:, None]
    b = capillary.solve(
        1e-4,
        2.5e-4,
        1e-6,
        suction=np.array([500.0, 5000.0, 50000.0]),
        surface_tension=GAMMA,
        contact_angle=theta,
    )
    assert b.exists.all()
    np.testing.assert_allclose(b.force, b.force2, rtol=1e-7)
    r1, r2, d, uc = 1e-4, 2.5e-4, 1e-6, np.array([500.0, 5000.0, 50000.0])
    lhs = uc * (3 * b.volume + r1 * b.wetted_area1 + r2 * b.wetted_area2) + GAMMA * (
        2 * b.area + (r1 * b.contact_line1 + r2 * b.contact_line2) * np.sin(theta)
    )
    rhs = (
        uc * np.pi * r1**2 * np.sin(b.delta1) ** 2
        + GAMMA * b.contact_line1 * np.sin(theta + b.delta1)
    ) * (r1 + r2 + d)
    np.testing.assert_allclose(lhs, rhs, rtol=1e-7)
    np.testing.assert_allclose(b.area, 2 * b.nn11 + b.nn33, rtol=1e-12)


def test_beyond_rupture_is_false_and_zero_for_that_element_only():
    dr = capillary.rupture_distance(1e-4, 1.2e-4, suction=3000.0, contact_angle=0.2)
    b = capillary.solve(
        1e-4, 1.2e-4, np.array([0.5 * dr, 1.01 * dr]), suction=3000.0, contact_angle=0.2
    )
    assert b.exists.tolist() == [True, False]
    for name in ("force", "volume", "delta1", "area", "nn33", "neck_radius"):
        assert getattr(b, name)[1] == 0.0 and getattr(b, name)[0] > 0.0


def test_stable_branch_is_the_larger_volume_one():
    dr = capillary.rupture_distance(1e-4, 1e-4, suction=2000.0)
    s = capillary.solve(1e-4, 1e-4, 0.5 * dr, suction=2000.0)
    u = capillary.solve(1e-4, 1e-4, 0.5 * dr, suction=2000.0, stable=False)
    assert s.volume > u.volume and s.delta1 > u.delta1


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(r1=0.0), "r1"),
        (dict(r2=-1.0), "r2"),
        (dict(distance=np.nan), "distance"),
        (dict(suction=np.inf), "suction"),
        (dict(surface_tension=0.0), "surface_tension"),
        (dict(contact_angle=math.radians(90)), "contact_angle"),
        (dict(contact_angle=-0.1), "contact_angle"),
        (dict(r1="abc"), "r1"),
    ],
)
def test_invalid_input_raises_value_error_naming_the_parameter(kwargs, name):
    args = dict(
        r1=1e-4, r2=1e-4, distance=0.0, suction=1000.0, surface_tension=GAMMA, contact_angle=0.0
    )
    args.update(kwargs)
    with pytest.raises(ValueError, match=name):
        capillary.solve(**args)


def test_profile_spans_the_gap():
    z, y = capillary.profile(
        1e-4, 2e-4, 5e-6, suction=2000.0, surface_tension=GAMMA, contact_angle=0.2
    )
    assert len(z) > 20 and z.shape == y.shape
    assert (y > 0).all() and z.min() > 0 and z.max() < 1e-4 + 2e-4 + 5e-6
    z0, y0 = capillary.profile(
        1e-4, 2e-4, 1.0, suction=2000.0, surface_tension=GAMMA, contact_angle=0.2
    )
    assert len(z0) == 0


@pytest.fixture(scope="module")
def table(tmp_path_factory):
    return capillary.BridgeTable(
        contact_angle=np.radians(10),
        ratio=(1.0, 1.25),
        suction_star=(0.5, 200.0),
        cache_dir=tmp_path_factory.mktemp("tables"),
    )


def test_table_error_and_lookups_within_it(table):
    """The table's own measure is below 1e-3 (the requirement); fresh random lookups are
    within twice the reported maximum (a sampled maximum) and within 1e-3."""
    assert table.max_relative_error < 1e-3
    assert table.errors.points > 1900
    rng = np.random.default_rng(7)
    n = 200
    r1 = 1.25e-4
    r2 = r1 * rng.uniform(1.0, 1.25, n)
    ustar = np.exp(rng.uniform(np.log(0.5), np.log(200.0), n))
    uc = ustar * GAMMA / r1
    dr = capillary.rupture_distance(
        r1, r2, suction=uc, surface_tension=GAMMA, contact_angle=table.contact_angle
    )
    d = dr * (1 - rng.uniform(0, 1, n) ** 2)
    exact = capillary.solve(
        r1, r2, d, suction=uc, surface_tension=GAMMA, contact_angle=table.contact_angle
    )
    tab = table.solve(r1, r2, d, suction=uc, surface_tension=GAMMA)
    ok = tab.exists & exact.exists
    assert ok.sum() >= n - 2  # only points within the rupture-distance error may differ
    for name in ("force", "volume"):
        rel = np.abs(getattr(tab, name)[ok] / getattr(exact, name)[ok] - 1)
        assert rel.max() < min(1e-3, 2 * max(getattr(table.errors, name), 1e-6)), (name, rel.max())


def test_table_errors_are_a_frozen_typed_result(table):
    """``BridgeTable.errors`` is a frozen BridgeTableErrors: one float per tabulated
    quantity (each a measured relative error, so in [0, 1e-3) for this table, the
    requirement), the rupture distance's, and an int count of test points; the dict
    access it replaced still reads the same numbers, with a DeprecationWarning."""
    import dataclasses

    e = table.errors
    assert isinstance(e, capillary.BridgeTableErrors)
    names = [f.name for f in dataclasses.fields(e)]
    assert names == [
        "delta1", "delta2", "volume", "area", "force", "nn33", "neck_radius",
        "rupture_distance", "points",
    ]  # fmt: skip
    for n in names[:-1]:
        v = getattr(e, n)
        assert isinstance(v, float) and 0.0 <= v < 1e-3, (n, v)
    assert isinstance(e.points, int) and e.points == table._t.errors["points"]
    assert max(e.force, e.volume) == table.max_relative_error
    with pytest.raises(dataclasses.FrozenInstanceError):
        e.force = 0.0  # type: ignore[misc]
    with pytest.warns(DeprecationWarning, match=r"errors\['force'\] is deprecated.*errors.force"):
        assert e["force"] == e.force
    with pytest.warns(DeprecationWarning), pytest.raises(KeyError):
        e["no_such_quantity"]


def test_table_cache_and_fallback(table, tmp_path):
    t2 = capillary.BridgeTable(
        contact_angle=table.contact_angle,
        ratio=(1.0, 1.25),
        suction_star=(0.5, 200.0),
        cache_dir=tmp_path,
    )
    t3 = capillary.BridgeTable(
        contact_angle=table.contact_angle,
        ratio=(1.0, 1.25),
        suction_star=(0.5, 200.0),
        cache_dir=tmp_path,
    )
    assert not t2.from_cache and t3.from_cache and t3.build_seconds == 0.0
    assert t2.errors == t3.errors
    # Outside the domain (ratio 3): exact fallback, not a zero.
    b = t3.solve(1e-4, 3e-4, 1e-6, suction=2000.0)
    e = capillary.solve(1e-4, 3e-4, 1e-6, suction=2000.0, contact_angle=t3.contact_angle)
    assert b.exists and b.force == e.force
    assert np.isnan(t3.rupture_distance(1e-4, 3e-4, suction=2000.0))


def test_table_bad_parameters():
    with pytest.raises(ValueError, match="ratio"):
        capillary.BridgeTable(contact_angle=0.1, ratio=(0.5, 2.0), use_cache=False)
    with pytest.raises(ValueError, match="suction_star"):
        capillary.BridgeTable(contact_angle=0.1, suction_star=(-1.0, 2.0), use_cache=False)
    with pytest.raises(ValueError, match="contact_angle"):
        capillary.BridgeTable(contact_angle=2.0, use_cache=False)


def _cli(*args):
    return subprocess.run(
        [sys.executable, "-m", "pendular.cli", "bridge", *args], capture_output=True, text=True
    )


def test_cli_json_and_plot(tmp_path):
    out = _cli(
        "--r1",
        "1.25e-4",
        "--r2",
        "1.5e-4",
        "--distance",
        "2e-6",
        "--suction",
        "4000",
        "--theta-deg",
        "10",
        "--json",
    )
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    b = capillary.solve(
        1.25e-4, 1.5e-4, 2e-6, suction=4000.0, surface_tension=GAMMA, contact_angle=math.radians(10)
    )
    assert data["exists"] is True and data["force_N"] == pytest.approx(float(b.force), rel=1e-12)
    png = tmp_path / "bridge.png"
    out = _cli(
        "--r1",
        "1e-4",
        "--r2",
        "2e-4",
        "--distance",
        "5e-6",
        "--suction",
        "1000",
        "--plot",
        str(png),
    )
    assert out.returncode == 0, out.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    bad = _cli("--r1=-1e-4", "--r2", "1e-4", "--distance", "0", "--suction", "1000")
    assert bad.returncode == 2 and "r1" in bad.stderr


def test_module_docstring_example_runs():
    import doctest

    failures, tried = doctest.testmod(capillary, verbose=False)
    assert tried > 0 and failures == 0


def test_wide_random_sweep_exists_below_rupture_and_balances():
    """2000 seeded bridges over ratios 1-20, contact angles 0-85 deg, uc R1/gamma 0.01-1e4,
    d in [0, d_rupt): every rupture is found, every bridge below it exists, and Eq. 30
    from both spheres agrees to 1e-6 (the precision requirement)."""
    rng = np.random.default_rng(1)
    n = 2000
    ratio = np.exp(rng.uniform(0, np.log(20), n))
    theta = np.radians(rng.uniform(0, 85, n))
    u = np.exp(rng.uniform(np.log(0.01), np.log(1e4), n))
    dr = capillary.rupture_distance(1.0, ratio, suction=u, surface_tension=1.0, contact_angle=theta)
    assert not np.isnan(dr).any()
    b = capillary.solve(
        1.0, ratio, dr * rng.uniform(0, 1, n), suction=u, surface_tension=1.0, contact_angle=theta
    )
    assert b.exists.all()
    assert np.abs(b.force / b.force2 - 1).max() < 1e-6
    assert (b.volume > 0).all() and (b.neck_radius > 0).all()


@pytest.mark.parametrize(
    "r2, ustar, theta", [(1.1e-4, 20.0, np.radians(10)), (3e-4, 200.0, 0.6), (1e-4, 1.0, 0.0)]
)
def test_near_rupture_precision(r2, ustar, theta):
    """Within eps = 1 - d/d_rupt of rupture the square-root singularity amplifies the
    distance residual; at eps = 1e-6 the default solve must still be within the 1e-6
    requirement of a 1e-13 solve (measured 4e-7 at worst)."""
    uc = ustar * GAMMA / 1e-4
    dr = capillary.rupture_distance(
        1e-4, r2, suction=uc, surface_tension=GAMMA, contact_angle=theta
    )
    for eps in (1e-2, 1e-4, 1e-6):
        d = dr * (1 - eps)
        a = capillary.solve(1e-4, r2, d, suction=uc, surface_tension=GAMMA, contact_angle=theta)
        b = capillary.solve(
            1e-4, r2, d, suction=uc, surface_tension=GAMMA, contact_angle=theta, tol=1e-13
        )
        assert a.exists and b.exists
        for name in ("force", "volume", "delta1", "delta2", "area", "nn33"):
            assert abs(getattr(a, name) / getattr(b, name) - 1) < 1e-6, (eps, name)
