"""Constant-volume bridges (pendular.capillary.solve_volume, rupture_distance_volume, the
CLI's --volume)."""

from __future__ import annotations

import csv
import dataclasses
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


def _rows():
    with open(os.path.join(HERE, "reference", "volume_bridges.csv")) as fh:
        lines = [line for line in fh if not line.startswith("#")]
    return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(lines)]


def test_against_an_independent_scipy_solution():
    """tests/reference/generate_volume_reference.py: scipy DOP853 (rtol 1e-13) shooting,
    quadrature volumes and scipy.optimize.root on (delta1, u), started off pendular's
    solution; 54 bridges over radius ratios 1-2, contact angles 0-45 deg, V/R1^3 from 1e-4
    to 0.1 and distances 0, 0.45 and 0.9 of the constant-volume rupture distance. Bound:
    1e-6 relative (the issue's), both solvers being accurate to about 1e-8."""
    rows = _rows()
    assert len(rows) == 54
    col = lambda k: np.array([r[k] for r in rows])  # noqa: E731
    b = capillary.solve_volume(
        1.0,
        col("ratio"),
        col("distance_star"),
        col("volume_star"),
        surface_tension=1.0,
        contact_angle=col("theta_rad"),
    )
    assert b.exists.all()
    for name in ("delta1", "delta2", "volume", "area", "force"):
        rel = np.abs(getattr(b, name) / col(name) - 1.0)
        assert rel.max() < 1e-6, (name, rel.max(), int(rel.argmax()))
    rel = np.abs(b.suction - col("suction_star")) / np.maximum(np.abs(col("suction_star")), 1.0)
    assert rel.max() < 1e-6, rel.max()
    # The 0.9 rupture rows include bridges past the imposed-suction rupture.
    assert (~b.suction_stable).any()


def test_volume_held_and_outputs_equal_solve_at_the_returned_suction():
    r2 = np.array([1e-4, 1.3e-4, 2e-4])[:, None]
    vol = np.array([1e-16, 1e-14, 1e-13])[None, :]
    theta = math.radians(10)
    d_rv = capillary.rupture_distance_volume(
        1e-4, r2, vol, surface_tension=GAMMA, contact_angle=theta
    )
    d = 0.5 * d_rv
    b = capillary.solve_volume(1e-4, r2, d, vol, surface_tension=GAMMA, contact_angle=theta)
    assert b.exists.all() and b.volume.shape == (3, 3)
    assert np.abs(b.volume / vol - 1.0).max() < 1e-9
    for stable in (True, False):
        m = b.suction_stable == stable
        if not m.any():
            continue
        s = capillary.solve(
            1e-4,
            np.broadcast_to(r2, d.shape)[m],
            d[m],
            suction=b.suction[m],
            surface_tension=GAMMA,
            contact_angle=theta,
            stable=stable,
        )
        # The bound, 1e-9 (certified by solve_volume, or that solve's own bits).
        for name in ("force", "volume", "delta1", "delta2", "area", "neck_radius"):
            rel = np.abs(getattr(s, name) / getattr(b, name)[m] - 1.0)
            assert rel.max() <= 1e-9, (name, rel.max())


def test_broadcasting_and_beyond_rupture_elementwise():
    d_rv = float(capillary.rupture_distance_volume(1e-4, 1e-4, 1e-14))
    b = capillary.solve_volume(1e-4, 1e-4, np.array([0.0, 0.5, 1.01]) * d_rv, 1e-14)
    assert b.exists.tolist() == [True, True, False]
    assert b.force[2] == 0.0 and b.suction[2] == 0.0 and b.volume[2] == 0.0
    # Stretching at constant volume lowers the force and the suction.
    assert b.force[0] > b.force[1] > 0 and b.suction[0] > b.suction[1]
    scalar = capillary.solve_volume(1e-4, 1e-4, 0.0, 1e-14)
    assert np.ndim(scalar.force) == 0 and scalar.force == b.force[0]
    assert set(scalar.as_dict()) >= {"suction", "suction_stable", "force"}


def test_small_volume_contact_limit():
    """Derjaguin limit: F -> 2 pi R* gamma cos(theta), R* = 2 R1 R2 / (R1 + R2)."""
    r1, r2, theta = 1e-4, 1.5e-4, math.radians(20)
    rs = 2 * r1 * r2 / (r1 + r2)
    vols = np.array([1e-6, 1e-8, 1e-10]) * r1**3
    b = capillary.solve_volume(r1, r2, 0.0, vols, surface_tension=GAMMA, contact_angle=theta)
    dev = np.abs(b.force / (2 * math.pi * rs * GAMMA * math.cos(theta)) - 1.0)
    assert dev[0] < 0.06 and dev[-1] < 0.01 and (np.diff(dev) < 0).all(), dev


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(volume=-1e-14), "volume"),
        (dict(volume=0.0), "volume"),
        (dict(volume=float("nan")), "volume"),
        (dict(r1=-1.0), "r1"),
        (dict(contact_angle=2.0), "contact_angle"),
        (dict(surface_tension=0.0), "surface_tension"),
    ],
)
def test_invalid_input_names_the_parameter(kwargs, name):
    args = dict(r1=1e-4, r2=1e-4, distance=0.0, volume=1e-14)
    kw = dict(surface_tension=GAMMA, contact_angle=0.0)
    for k, v in kwargs.items():
        (args if k in args else kw)[k] = v
    with pytest.raises(ValueError, match=name):
        capillary.solve_volume(*args.values(), **kw)


def test_units_as_values_and_engine_defaults():
    """Unit strings give the same bits as SI numbers; omitted physics is the engine's
    (gamma 0.073 N/m, theta 10 deg); the result is a frozen dataclass."""
    ref = capillary.solve_volume(
        1.25e-4, 1.5e-4, 2e-6, 1e-14, surface_tension=0.073, contact_angle=math.radians(10)
    )
    got = capillary.solve_volume(
        "0.125 mm",
        "150 um",
        "2 um",
        "1e-14 m^3",
        surface_tension="73 mN/m",
        contact_angle="10 deg",
    )
    default = capillary.solve_volume(1.25e-4, 1.5e-4, 2e-6, 1e-14)
    for k in ("force", "volume", "delta1", "delta2", "area", "suction"):
        assert getattr(got, k) == getattr(ref, k) == getattr(default, k), k
    # 1e-5 mm^3 is 1e-14 m^3 up to the last bit of the unit's factor.
    mm3 = capillary.solve_volume(1.25e-4, 1.5e-4, 2e-6, "1e-5 mm^3")
    assert abs(mm3.force / ref.force - 1.0) < 1e-12
    d_ref = capillary.rupture_distance_volume(1.25e-4, 1.5e-4, 1e-14)
    assert capillary.rupture_distance_volume("0.125 mm", "150 um", "1e-14 m^3") == d_ref
    assert isinstance(ref, capillary.Bridge) and isinstance(ref, capillary.VolumeBridge)
    assert dataclasses.is_dataclass(ref)
    with pytest.raises(dataclasses.FrozenInstanceError):
        ref.suction = 0.0  # type: ignore[misc]
    with pytest.raises(ValueError, match="volume") as e:
        capillary.solve_volume(1e-4, 1e-4, 0.0, "1 mm")
    assert "wrong unit" in str(e.value)
    with pytest.raises(TypeError):
        capillary.solve_volume(1e-4, 1e-4, 0.0, 1e-14, 0.073)  # physics is keyword-only


def _cli(*args):
    return subprocess.run(
        [sys.executable, "-m", "pendular.cli", *args], capture_output=True, text=True, check=False
    )


def test_cli_volume(tmp_path):
    png = tmp_path / "b.png"
    r = _cli(
        "bridge",
        "--r1",
        "1e-4",
        "--r2",
        "1e-4",
        "--distance",
        "1e-5",
        "--volume",
        "1e-14",
        "--theta-deg",
        "10",
        "--json",
        "--plot",
        str(png),
    )
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    b = capillary.solve_volume(1e-4, 1e-4, 1e-5, 1e-14, contact_angle=math.radians(10))
    assert out["suction_pa"] == pytest.approx(float(b.suction), rel=1e-12)
    assert out["volume_m3"] == pytest.approx(1e-14, rel=1e-9)
    assert out["exists"] is True and png.stat().st_size > 1000
    r = _cli(
        "bridge",
        "--r1",
        "0.1 mm",
        "--r2",
        "1e-4",
        "--distance",
        "0.01 mm",
        "--volume",
        "1e-14 m^3",
        "--contact-angle",
        "10 deg",
        "--json",
    )
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["suction_pa"] == out["suction_pa"]
    r = _cli("bridge", "--r1", "1e-4", "--r2", "1e-4", "--distance", "0", "--volume", "-1")
    assert r.returncode != 0 and "volume" in r.stderr
    r = _cli(
        "bridge",
        "--r1",
        "1e-4",
        "--r2",
        "1e-4",
        "--distance",
        "0",
        "--volume",
        "1e-14",
        "--suction",
        "1",
    )
    assert r.returncode != 0


def test_volume_table_in_python():
    theta = math.radians(10)
    t = capillary.VolumeTable(contact_angle=theta, ratio=(1.0, 1.2), volume_star=(1e-4, 1e-2))
    assert t.max_relative_error <= 5e-4 and t.errors.points >= 290
    assert t.max_relative_error == t.errors.force
    r1, r2 = 1.25e-4, 1.4e-4
    vol = np.array([2e-4, 5e-3]) * r1**3
    d_rv = capillary.rupture_distance_volume(
        r1, r2, vol, surface_tension=GAMMA, contact_angle=theta
    )
    assert np.abs(t.rupture_distance(r1, r2, vol) / d_rv - 1.0).max() < 1e-6
    d = np.array([0.0, 0.5, 0.95, 1.01])[:, None] * d_rv
    q = t.lookup(r1, r2, d, vol, surface_tension=GAMMA)
    assert q.in_domain.all() and q.exists.tolist() == [[True] * 2] * 3 + [[False] * 2]
    exact = capillary.solve_volume(r1, r2, d[:3], vol, surface_tension=GAMMA, contact_angle=theta)
    assert np.abs(q.force[:3] / exact.force - 1.0).max() <= 5e-4
    assert (q.force[3] == 0.0).all() and (q.suction[3] == 0.0).all()
    out = t.lookup(r1, r2, -1e-8, vol[0], surface_tension=GAMMA)
    assert not out.in_domain and not out.exists
    with pytest.raises(ValueError, match="volume_star"):
        capillary.VolumeTable(volume_star=(1e-2, 1e-4))


def test_random_sweep_rupture_is_the_existence_limit():
    """Seeded sweep over ratios 1-3, contact angles 0-50 deg and V/R1^3 from 1e-5 to 0.2:
    every rupture distance is found; a bridge exists at (1 - 1e-3) d_rupt and none at
    (1 + 1e-3) d_rupt; at (1 -/+ 1e-6) d_rupt the same holds for all but at most 3 of the
    40 (where the pendular family ends before its fold, at contact angles above about 30
    deg, the end found by the walk is fuzzy at about 1e-4: measured two cases, ratio 3 at
    41 deg with V/R1^3 = 1.3e-5, ratio 1.38 at 33 deg with 0.10); bridges at random
    distances (small overlaps to rupture) hold their volume to 1e-9."""
    rng = np.random.default_rng(7)
    n = 40
    r2 = rng.uniform(1.0, 3.0, n)
    theta = rng.uniform(0.0, math.radians(50), n)
    vol = np.exp(rng.uniform(math.log(1e-5), math.log(0.2), n))
    kw = dict(surface_tension=1.0, contact_angle=theta)
    d_rv = capillary.rupture_distance_volume(1.0, r2, vol, **kw)
    assert np.isfinite(d_rv).all() and (d_rv > 0).all()
    assert capillary.solve_volume(1.0, r2, (1 - 1e-3) * d_rv, vol, **kw).exists.all()
    assert not capillary.solve_volume(1.0, r2, (1 + 1e-3) * d_rv, vol, **kw).exists.any()
    inside = capillary.solve_volume(1.0, r2, (1 - 1e-6) * d_rv, vol, **kw).exists
    outside = capillary.solve_volume(1.0, r2, (1 + 1e-6) * d_rv, vol, **kw).exists
    wrong = ~inside | outside
    assert wrong.sum() <= 3, np.flatnonzero(wrong)
    b = capillary.solve_volume(1.0, r2, rng.uniform(-0.02, 1.0, n) * d_rv, vol, **kw)
    assert b.exists.all() and np.abs(b.volume / vol - 1.0).max() < 1e-9
