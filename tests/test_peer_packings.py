"""The benchmark packings shared by pendular, YADE and LIGGGHTS (benchmarks/packings)."""

from __future__ import annotations

import os
import sys

import numpy as np
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "benchmarks", "packings"))
from packing_io import Packing, PackingError, read_packing, tile, write_packing  # noqa: E402

N1000 = os.path.join(ROOT, "benchmarks", "packings", "table1_N1000.csv")


def test_round_trip_is_exact(tmp_path):
    rng = np.random.default_rng(7)
    p = Packing(
        (1e-3, 2e-3, 3e-3), rng.random((5, 3)) * 1e-3, 1e-4 * (1 + rng.random(5)), {"seed": "7"}
    )
    write_packing(tmp_path / "p.csv", p)
    q = read_packing(tmp_path / "p.csv")
    assert (
        q.cell == p.cell and q.centres == p.centres and q.radii == p.radii
    )  # %.17g round-trips doubles
    assert q.meta["seed"] == "7"
    assert os.listdir(tmp_path) == ["p.csv"]  # the temporary file was renamed


def test_tiling_is_a_periodic_image():
    p = read_packing(N1000)
    t = tile(p, 2, 2, 2)
    assert len(t) == 8 * len(p)
    assert t.cell == tuple(2 * c for c in p.cell)
    assert t.void_ratio() == pytest.approx(p.void_ratio(), rel=1e-12)  # rounding of the sums only
    # sphere i of image (1, 0, 1) is sphere i shifted by (Lx, 0, Lz)
    n = len(p)
    i = 17
    k = ((1 * 2 + 0) * 2 + 1) * n + i
    assert t.centres[k] == pytest.approx(
        (p.centres[i][0] + p.cell[0], p.centres[i][1], p.centres[i][2] + p.cell[2])
    )


def test_committed_packing_is_table1():
    p = read_packing(N1000)
    r = np.array(p.radii)
    assert len(p) == 1000
    assert r.min() >= 0.125e-3 and r.max() <= 0.150e-3  # Dmin, Dmax of Table 1
    assert 0.58 < p.void_ratio() < 0.66  # dense, paper e = 0.61
    x = np.array(p.centres)
    L = np.array(p.cell)
    assert np.all(x >= 0) and np.all(x < L)
    # compacted to 10 kPa with kn ~ 2.7e3 N/m: overlaps are a few 1e-3 R; 2 % would mean
    # a broken compaction or a cell/centre mismatch
    d = x[:, None, :] - x[None, :, :]
    d -= L * np.round(d / L)
    gap = np.sqrt((d**2).sum(-1)) - (r[:, None] + r[None, :])
    np.fill_diagonal(gap, np.inf)
    assert gap.min() > -0.02 * r.min()
    contacts = (gap < 0).sum() / 2
    assert 2.0 < contacts / len(p) < 4.0  # coordination 4-8 for a dense frictional packing


@pytest.mark.parametrize(
    "text, match",
    [
        ("# wrong\n", "first line"),
        ("# pendular-packing v1\nx_m,y_m,z_m,radius_m\n0,0,0,1\n", "cell"),
        ("# pendular-packing v1\n# cell 1 1 1\nx,y,z,r\n", "column line"),
        ("# pendular-packing v1\n# cell 1 1 1\nx_m,y_m,z_m,radius_m\n0,0,0\n", "4 comma-separated"),
        ("# pendular-packing v1\n# cell 1 1 1\nx_m,y_m,z_m,radius_m\n0,0,0,-1\n", "radius"),
        ("# pendular-packing v1\n# cell 1 0 1\nx_m,y_m,z_m,radius_m\n", "cell"),
    ],
)
def test_bad_files_are_rejected(tmp_path, text, match):
    f = tmp_path / "bad.csv"
    f.write_text(text)
    with pytest.raises(PackingError, match=match):
        read_packing(f)
