"""VTK XML output, checked by parsing it back with xml.etree (and VTK itself if installed)."""

import base64
import sys
import types
import xml.etree.ElementTree as ET

try:
    import pendular._core  # noqa: F401
except ImportError:
    sys.modules.setdefault("pendular._core", types.SimpleNamespace(__version__="0"))

import numpy as np
import pytest
from pendular.io import vtk as V

_DTYPES = {"Float64": "<f8", "Float32": "<f4", "Int64": "<i8", "Int32": "<i4", "UInt8": "u1"}


def read_array(el):
    """Decode one DataArray (ascii or inline base64 binary with a UInt64 byte count)."""
    dt = np.dtype(_DTYPES[el.get("type")])
    if el.get("format") == "ascii":
        vals = np.array((el.text or "").split(), dtype=float).astype(dt)
    else:
        raw = base64.b64decode(el.text)
        nbytes = int(np.frombuffer(raw[:8], "<u8")[0])
        assert nbytes == len(raw) - 8
        vals = np.frombuffer(raw[8:], dt)
    nc = int(el.get("NumberOfComponents", "1"))
    return vals.reshape(-1, nc) if nc > 1 else vals


def arrays(root, section):
    return {el.get("Name"): read_array(el) for el in root.iter(section) for el in el}


@pytest.fixture
def system():
    rng = np.random.default_rng(1)
    L = np.array([1.0, 2.0, 1.5])
    x = rng.uniform(0, 1, (6, 3)) * L
    x[5] += L * np.array([1, 0, 0])  # outside the box: drawn wrapped
    r = rng.uniform(0.05, 0.1, 6)
    return x, r, L


@pytest.mark.parametrize("encoding", ["ascii", "binary"])
def test_spheres_vtu(tmp_path, system, encoding):
    x, r, L = system
    v = np.arange(18.0).reshape(6, 3)
    s = np.arange(54.0).reshape(6, 3, 3)
    V.write_spheres_vtu(
        tmp_path / "s.vtu",
        x,
        r,
        cell=L,
        velocity=v,
        stress=s,
        contact_force_norm=r * 2,
        point_data={"id": np.arange(6)},
        encoding=encoding,
    )
    root = ET.parse(tmp_path / "s.vtu").getroot()
    assert root.get("type") == "UnstructuredGrid"
    piece = root.find("UnstructuredGrid/Piece")
    assert piece.get("NumberOfPoints") == "6" and piece.get("NumberOfCells") == "6"
    pd = arrays(root, "PointData")
    assert np.array_equal(pd["radius"], r)  # %.17g or raw bytes: exact
    assert np.array_equal(pd["velocity"], v) and np.array_equal(pd["stress"], s.reshape(6, 9))
    assert pd["id"].tolist() == list(range(6))
    pts = read_array(piece.find("Points/DataArray"))
    assert np.all((pts >= 0) & (pts < L))
    np.testing.assert_allclose(pts[5], x[5] - [L[0], 0, 0], rtol=0, atol=1e-15)
    cells = {el.get("Name"): read_array(el) for el in piece.find("Cells")}
    assert cells["types"].tolist() == [1] * 6 and cells["offsets"].tolist() == list(range(1, 7))


@pytest.mark.parametrize("encoding", ["ascii", "binary"])
def test_pairs_split_across_the_box(tmp_path, encoding):
    L = np.array([1.0, 1.0, 1.0])
    x = np.array([[0.05, 0.5, 0.5], [0.95, 0.5, 0.5], [0.3, 0.5, 0.5], [0.4, 0.5, 0.5]])
    i, j = np.array([0, 2]), np.array([1, 3])
    shift = np.array([[-1, 0, 0], [0, 0, 0]])  # pair 0: j's image at x = -0.05
    V.write_pairs_vtp(
        tmp_path / "b.vtp",
        x,
        L,
        i,
        j,
        shift,
        cell_data={"volume": [1e-12, 2e-12], "force": [[1, 2, 3], [4, 5, 6]]},
        encoding=encoding,
    )
    root = ET.parse(tmp_path / "b.vtp").getroot()
    piece = root.find("PolyData/Piece")
    assert piece.get("NumberOfLines") == "3"  # pair 0 in two halves, pair 1 whole
    cd = arrays(root, "CellData")
    assert cd["pair_index"].tolist() == [0, 0, 1] and cd["half"].tolist() == [1, 2, 0]
    assert cd["volume"].tolist() == [1e-12, 1e-12, 2e-12]
    assert cd["force"].tolist() == [[1, 2, 3], [1, 2, 3], [4, 5, 6]]
    pts = read_array(piece.find("Points/DataArray"))
    # Each half starts at its own real sphere and spans half the 0.1 m branch vector;
    # atol 1e-15 m: rounding of 0.95 - 1 + 0.05 in the branch vector.
    want = [x[0], [0.0, 0.5, 0.5], x[1], [1.0, 0.5, 0.5], x[2], x[3]]
    np.testing.assert_allclose(pts, want, rtol=0, atol=1e-15)
    seg = pts.reshape(-1, 2, 3)
    assert np.all(np.linalg.norm(seg[:, 1] - seg[:, 0], axis=1) < 0.5)  # no box-long line


def test_pair_drawn_whole_when_unwrapped_images_are_adjacent():
    # Sphere 1 sits outside the box; the shift makes the pair cross, but after wrapping
    # both spheres are neighbours inside the box: one segment, not two halves.
    L = np.ones(3)
    x = np.array([[0.95, 0.5, 0.5], [-0.05 + 1.0 + 1.0, 0.5, 0.5]])
    pts, pair, half = V.pair_segments(x, L, [0], [1], [[-1, 0, 0]])
    assert half.tolist() == [0]
    np.testing.assert_allclose(pts[1] - pts[0], [0.0, 0, 0], atol=1e-12)  # l = 1.95-1-0.95


def test_bad_inputs():
    L = np.ones(3)
    with pytest.raises(ValueError, match="out of range"):
        V.pair_segments(np.zeros((2, 3)), L, [0], [2], [[0, 0, 0]])
    with pytest.raises(ValueError, match="integers"):
        V.pair_segments(np.zeros((2, 3)), L, [0], [1], [[0.5, 0, 0]])
    with pytest.raises(ValueError, match="radii must be > 0"):
        V.write_spheres_vtu("unused.vtu", np.zeros((1, 3)), [0.0], cell=L)
    with pytest.raises(ValueError, match="positive volume"):
        V.write_cell_vtp("unused.vtp", [1.0, 0.0, 1.0])
    with pytest.raises(ValueError, match="encoding"):
        V.VtkSeries("unused", encoding="base64")


def test_series_and_pvd(tmp_path, system):
    x, r, L = system
    ser = V.VtkSeries(tmp_path / "vtk")
    pairs = {
        "i": [0, 1],
        "j": [2, 3],
        "shift": np.zeros((2, 3)),
        "cell_data": {"volume": [1.0, 2.0]},
    }
    for k in range(3):
        ser.frame(k, k * 0.5, x, r, L * (1 + 0.01 * k), bridges=pairs)
    root = ET.parse(tmp_path / "vtk" / "spheres.pvd").getroot()
    ds = root.findall("Collection/DataSet")
    assert [d.get("file") for d in ds] == [f"spheres_{k:06d}.vtu" for k in range(3)]
    assert [float(d.get("timestep")) for d in ds] == [0.0, 0.5, 1.0]
    assert len(ET.parse(tmp_path / "vtk" / "bridges.pvd").getroot().findall(".//DataSet")) == 3
    cell = ET.parse(tmp_path / "vtk" / "cell_000002.vtp").getroot()
    assert cell.find("PolyData/Piece").get("NumberOfLines") == "12"
    # A resumed run reopens the index, drops frames past its checkpoint, rewrites them.
    ser2 = V.VtkSeries(tmp_path / "vtk")
    ser2.truncate(1)
    assert ser2.n_frames() == 1
    ser2.frame(1, 0.5, x, r, L)
    assert len(V.PvdIndex(tmp_path / "vtk" / "spheres.pvd").entries) == 2
    assert len(V.PvdIndex(tmp_path / "vtk" / "bridges.pvd").entries) == 1


def test_vtk_library_reads_our_files(tmp_path, system):
    vtk = pytest.importorskip("vtk")  # optional cross-check with the real reader
    from vtk.util.numpy_support import vtk_to_numpy

    x, r, L = system
    for enc in ("ascii", "binary"):
        V.write_spheres_vtu(tmp_path / f"s{enc}.vtu", x, r, cell=L, velocity=x, encoding=enc)
        V.write_pairs_vtp(
            tmp_path / f"b{enc}.vtp",
            x,
            L,
            [0, 5],
            [1, 0],
            [[0, 0, 0], [1, 1, 0]],
            cell_data={"volume": [1.0, 2.0]},
            encoding=enc,
        )
        rd = vtk.vtkXMLUnstructuredGridReader()
        rd.SetFileName(str(tmp_path / f"s{enc}.vtu"))
        rd.Update()
        g = rd.GetOutput()
        assert g.GetNumberOfPoints() == 6
        assert np.array_equal(vtk_to_numpy(g.GetPointData().GetArray("radius")), r)
        rd = vtk.vtkXMLPolyDataReader()
        rd.SetFileName(str(tmp_path / f"b{enc}.vtp"))
        rd.Update()
        p = rd.GetOutput()
        assert p.GetNumberOfLines() == 3
        assert vtk_to_numpy(p.GetCellData().GetArray("volume")).tolist() == [1.0, 2.0, 2.0]


def test_segments_property_random_pairs():
    """Random spheres (some outside the box), pairs and shifts: every segment starts at a
    wrapped real sphere inside the box and carries exactly l (whole) or l/2 (halves)."""
    rng = np.random.default_rng(11)
    H = np.array([[1.0, 0.2, 0.0], [0.0, 1.5, 0.0], [0.0, 0.0, 0.8]])  # sheared cell
    x = rng.uniform(-1, 2, (30, 3))
    i, j = rng.integers(0, 30, 200), rng.integers(0, 30, 200)
    shift = rng.integers(-2, 3, (200, 3))
    pts, pair, half = V.pair_segments(x, H, i, j, shift)
    l = x[j] + shift @ H.T - x[i]
    seg = pts.reshape(-1, 2, 3)
    frac = np.linalg.solve(H, seg[:, 0].T).T
    assert np.all((frac > -1e-12) & (frac < 1 + 1e-12))  # starts inside the box
    want = np.where(half[:, None] == 0, l[pair], np.where(half[:, None] == 1, 0.5, -0.5) * l[pair])
    # 1e-12 m: rounding of the wrap (coordinates of order 1 m).
    np.testing.assert_allclose(seg[:, 1] - seg[:, 0], want, rtol=0, atol=1e-12)
    assert np.all(
        np.bincount(pair, minlength=200) == np.where(np.isin(np.arange(200), pair[half == 0]), 1, 2)
    )
