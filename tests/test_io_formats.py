"""Packing files of other codes (pendular.io.spheres, lammps, yade, gsdfile) and the
``pendular convert`` command: round trips, frames, cells, refusals naming file and line,
and a round trip through LAMMPS itself when it is installed."""

from __future__ import annotations

import shutil
import subprocess

import numpy as np
import pytest
from pendular.cli import main as cli
from pendular.io import spheres as S

try:
    import gsd.hoomd  # noqa: F401

    HAVE_GSD = True
except ImportError:
    HAVE_GSD = False


def make_spheres(n=40, seed=3, velocity=False):
    rng = np.random.default_rng(seed)
    cell = np.array([1.3e-3, 1.1e-3, 1.7e-3])
    return S.Spheres(
        rng.random((n, 3)) * cell,
        rng.uniform(1.25e-4, 1.5e-4, n),
        cell,
        velocity=rng.normal(size=(n, 3)) * 1e-3 if velocity else None,
    )


EXACT = ["a.csv", "a.data", "a.dump", "a.txt"]


@pytest.mark.parametrize("name", EXACT)
def test_exact_round_trip(tmp_path, name):
    sph = make_spheres()
    S.write(tmp_path / name, sph)
    back = S.read(tmp_path / name)
    # %.17g text: every float comes back to the bit.
    assert np.array_equal(back.centers, sph.centers)
    assert np.array_equal(back.radii, sph.radii)
    assert np.array_equal(back.cell, sph.cell)


@pytest.mark.skipif(not HAVE_GSD, reason="gsd not installed")
def test_gsd_round_trip_single_precision(tmp_path):
    sph = make_spheres(velocity=True)
    S.write(tmp_path / "a.gsd", sph)
    back = S.read(tmp_path / "a.gsd")
    # GSD stores float32 (the HOOMD schema): positions are stored as x - L/2, so the
    # error is at most half an ulp of L/2 (2^-25 L), radii and box 2^-24 relative.
    assert np.all(np.abs(back.centers - sph.centers) <= 2.0**-24 * sph.cell)
    assert np.allclose(back.radii, sph.radii, rtol=2.0**-23, atol=0)
    assert np.allclose(back.cell, sph.cell, rtol=2.0**-23, atol=0)
    assert np.allclose(back.velocity, sph.velocity, rtol=2.0**-23, atol=0)


def test_lammps_data_details(tmp_path):
    p = tmp_path / "in.data"
    p.write_text(
        "title\n\n3 atoms\n2 atom types\n"
        "-1.0 1.0 xlo xhi\n0 2 ylo yhi\n10 13 zlo zhi\n0.0 0.0 0.0 xy xz yz\n\n"
        "Masses\n\n1 1.0\n2 2.0\n\n"
        "Atoms # sphere\n\n"
        "3 2 0.2 2000 0.5 0.5 11.0 0 0 0\n"
        "1 1 0.4 3000 -0.5 1.5 12.5 1 0 -1\n"
        "2 1 0.2 2500 0.0 0.0 10.0\n\n"
        "Velocities\n\n1 1 2 3 0 0 0\n3 4 5 6 0 0 0\n2 7 8 9 0 0 0\n"
    )
    s = S.read(p)
    assert s.ids.tolist() == [1, 2, 3]
    assert s.types.tolist() == [1, 1, 2]
    assert np.array_equal(s.cell, [2.0, 2.0, 3.0])
    # shifted to start at 0, image flags (1, 0, -1) applied then wrapped
    assert np.allclose(s.centers[0], [(-0.5 + 2 + 1) % 2, 1.5, (12.5 - 3 - 10) % 3])
    assert np.allclose(s.centers[2], [1.5, 0.5, 1.0])
    assert np.array_equal(s.radii, [0.2, 0.1, 0.1])
    assert np.array_equal(s.density, [3000, 2500, 2000])
    assert np.array_equal(s.velocity, [[1, 2, 3], [7, 8, 9], [4, 5, 6]])


def _dump_frame(step, ids, cols, rows, box=((0, 1), (0, 1), (0, 1)), head="pp pp pp"):
    out = ["ITEM: TIMESTEP", str(step), "ITEM: NUMBER OF ATOMS", str(len(ids))]
    out.append(f"ITEM: BOX BOUNDS {head}")
    out += [" ".join(map(str, b)) for b in box]
    out.append("ITEM: ATOMS " + " ".join(cols))
    out += [" ".join(map(str, r)) for r in rows]
    return "\n".join(out) + "\n"


def test_lammps_dump_frames_scaled_and_sorted(tmp_path):
    p = tmp_path / "t.dump"
    box = ((0, 2), (1, 3), (0, 4))
    p.write_text(
        _dump_frame(
            0,
            [2, 1],
            ["id", "x", "y", "z", "radius"],
            [[2, 1, 2, 1, 0.1], [1, 0.5, 1.5, 0.5, 0.2]],
            box,
        )
        + _dump_frame(
            100,
            [2, 1],
            ["id", "type", "xs", "ys", "zs", "diameter", "vx", "vy", "vz", "c_extra"],
            [[2, 3, 0.25, 0.5, 0.75, 0.4, 1, 2, 3, 9], [1, 1, 0.5, 0.5, 0.5, 0.2, 4, 5, 6, 9]],
            box,
        )
    )
    first = S.read(p, frame=0)
    assert first.timestep == 0 and first.ids.tolist() == [1, 2]
    assert np.allclose(first.centers, [[0.5, 0.5, 0.5], [1.0, 1.0, 1.0]])  # y - ylo
    assert np.array_equal(first.radii, [0.2, 0.1])
    last = S.read(p)  # default: the last frame
    assert last.timestep == 100 and last.types.tolist() == [1, 3]
    assert np.allclose(last.centers, [[1.0, 1.0, 2.0], [0.5, 1.0, 3.0]])
    assert np.array_equal(last.radii, [0.1, 0.2])
    assert np.array_equal(last.velocity, [[4, 5, 6], [1, 2, 3]])
    assert S.read(p, frame=-2).timestep == 0


def test_yade_text_as_yade_writes_it(tmp_path):
    # export.textExt's own layout: '#format', a '# comment' line, %g with tabs.
    p = tmp_path / "yade.txt"
    p.write_text(
        "#format x_y_z_r\n# cell 0.002 0.002 0.003\n"
        "0.001\t0.0005\t0.0025\t0.0001\n0.0021\t0\t0\t0.00012\n"
    )
    s = S.read(p)
    assert np.array_equal(s.cell, [0.002, 0.002, 0.003])
    assert np.allclose(s.centers[1], [0.0001, 0, 0])  # wrapped into the box
    q = tmp_path / "nocell.txt"
    q.write_text("#format x_y_z_r\n# generated by YADE\n0.001\t0.0005\t0.0025\t0.0001\n")
    assert S.read(q).cell is None
    assert np.array_equal(S.read(q, cell=(1e-2, 1e-2, 1e-2)).cell, [1e-2] * 3)
    with pytest.raises(ValueError, match="cannot write without a periodic cell"):
        S.write(tmp_path / "out.csv", S.read(q))


HEAD = "t\n\n1 atoms\n0 1 xlo xhi\n0 1 ylo yhi\n0 1 zlo zhi\n"
BAD = [
    (
        "x.data",
        HEAD.replace("1 atoms", "2 atoms") + "\nAtoms # sphere\n\n1 1 0.1 2500 0.1 0.1 0.1\n",
        8,
        "has 1 lines",
    ),
    (
        "x.data",
        HEAD + "\nAtoms # sphere\n\n1 1 0.1 2500 0.1 0.1\n",
        10,
        "6 columns",
    ),
    (
        "x.data",
        HEAD + "\nAtoms # atomic\n\n1 1 0.1 0.1 0.1\n",
        8,
        "style 'atomic'",
    ),
    (
        "x.data",
        HEAD + "0.1 0 0 xy xz yz\n\nAtoms\n\n1 1 0.1 1 0 0 0\n",
        7,
        "triclinic",
    ),
    (
        "x.data",
        "t\n\n1 atoms\n0 1 xlo xhi\n0 1 ylo yhi\n1 1 zlo zhi\n\nAtoms\n\n1 1 0.1 1 0 0 0\n",
        6,
        "empty box",
    ),
    (
        "x.data",
        "t\n\n1 atoms\n0 1 xlo xhi\n0 1 ylo yhi\n\nAtoms\n\n1 1 0.1 1 0 0 0\n",
        None,
        "no 'zlo zhi'",
    ),
    (
        "x.data",
        HEAD + "\nAtoms\n\n1 1 -0.1 1 0 0 0\n",
        10,
        "must be > 0",
    ),
    ("x.dump", "hello\n", 1, "not a LAMMPS dump"),
    (
        "x.dump",
        _dump_frame(0, [1], ["id", "x", "y", "z"], [[1, 0, 0, 0]]),
        9,
        "no radius or diameter",
    ),
    (
        "x.dump",
        _dump_frame(0, [1, 2], ["id", "x", "y", "z", "radius"], [[1, 0, 0, 0, 0.1]]),
        9,
        "announces 2",
    ),
    (
        "x.dump",
        _dump_frame(0, [1], ["id", "x", "y", "z", "radius"], [[1, 0, "nan", 0, 0.1]]),
        10,
        "not finite",
    ),
    (
        "x.dump",
        _dump_frame(0, [1], ["id", "x", "y", "z", "radius"], [[1, 0, 0, 0, 0.1]], head="ff pp pp"),
        5,
        "periodic",
    ),
    (
        "x.dump",
        _dump_frame(
            0, [1, 1], ["id", "x", "y", "z", "radius"], [[1, 0, 0, 0, 0.1], [1, 0, 0, 0, 0.1]]
        ),
        9,
        "appears twice",
    ),
    ("x.txt", "#format x_y_z_r_matId\n1 2 3 4 5\n", 1, "only x_y_z_r"),
    ("x.txt", "#format x_y_z_r\n# cell 1 1\n1 2 3 4\n", 2, "three edge lengths"),
    ("x.txt", "#format x_y_z_r\n0 0 0 0.1\n0 0 zero 0.1\n", 3, "'zero' is not a number"),
]


@pytest.mark.parametrize("name,text,line,message", BAD)
def test_malformed_files_named_with_line(tmp_path, name, text, line, message):
    p = tmp_path / name
    p.write_text(text)
    with pytest.raises(S.FormatError, match=message) as info:
        S.read(p)
    assert info.value.path == str(p) and info.value.line == line
    assert str(info.value).startswith(f"{p}:{line}:" if line else f"{p}:")


def test_format_choice(tmp_path):
    sph = make_spheres()
    S.write(tmp_path / "packing.in", sph, format="lammps-data")
    assert np.array_equal(S.read(tmp_path / "packing.in", format="lammps-data").radii, sph.radii)
    with pytest.raises(ValueError, match="cannot tell the format"):
        S.read(tmp_path / "packing.in")
    with pytest.raises(ValueError, match="format: is 'xyz'"):
        S.read(tmp_path / "packing.in", format="xyz")
    with pytest.raises(ValueError, match="no such file"):
        S.read(tmp_path / "missing.data")
    with pytest.raises(S.FormatError, match="write-only"):
        S.read(tmp_path / "packing.in", format="vtu")


def test_convert_command_chain(tmp_path, capsys):
    import pendular

    pk = pendular.Packing.random(n=30, d_min=0.25e-3, d_max=0.30e-3, seed=2)
    pk.save(tmp_path / "a.csv")
    chain = ["a.csv", "b.data", "c.dump", "d.txt", "e.csv"]
    for src, dst in zip(chain, chain[1:], strict=False):
        assert cli(["convert", str(tmp_path / src), str(tmp_path / dst)]) == 0
    back = pendular.Packing.load(tmp_path / "e.csv")
    assert np.array_equal(back.centers, pk.centers) and np.array_equal(back.radii, pk.radii)
    assert np.array_equal(back.cell, pk.cell)
    assert cli(["convert", str(tmp_path / "a.csv"), str(tmp_path / "v.vtu")]) == 0
    assert "<VTKFile" in (tmp_path / "v.vtu").read_text()
    # a cell-less YADE file needs --cell; the message names the input
    lines = (tmp_path / "d.txt").read_text().splitlines()
    (tmp_path / "y.txt").write_text("\n".join(line for line in lines if "cell" not in line))
    capsys.readouterr()
    assert cli(["convert", str(tmp_path / "y.txt"), str(tmp_path / "y.csv")]) == 2
    assert f"{tmp_path / 'y.txt'}: holds no periodic cell" in capsys.readouterr().err
    cell = [str(c) for c in pk.cell]
    assert cli(["convert", str(tmp_path / "y.txt"), str(tmp_path / "y.csv"), "--cell", *cell]) == 0
    assert np.array_equal(pendular.Packing.load(tmp_path / "y.csv").cell, pk.cell)
    assert not (tmp_path / "z.csv").exists()
    assert (
        cli(["convert", str(tmp_path / "y.txt"), str(tmp_path / "z.csv"), "--cell", "1", "1", "-1"])
        == 2
    )
    assert "--cell" in capsys.readouterr().err


def _lammps_runner():
    """A callable running a LAMMPS input file, or None (the Python module first)."""
    try:
        from lammps import lammps

        def run(path, cwd):
            lmp = lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
            try:
                import os

                here = os.getcwd()
                os.chdir(cwd)
                try:
                    lmp.file(str(path))
                finally:
                    os.chdir(here)
            finally:
                lmp.close()

        return run
    except Exception:
        pass
    exe = shutil.which("lmp") or shutil.which("lmp_serial")
    if exe is None:
        return None

    def run(path, cwd):
        subprocess.run(
            [exe, "-in", str(path), "-log", "none", "-screen", "none", "-nocite"],
            cwd=cwd,
            check=True,
            capture_output=True,
            timeout=120,
        )

    return run


@pytest.mark.skipif(_lammps_runner() is None, reason="LAMMPS (python module or lmp) not installed")
def test_lammps_reads_what_pendular_writes_and_back(tmp_path):
    run = _lammps_runner()
    sph = make_spheres(n=60, velocity=True)
    S.write(tmp_path / "pendular.data", sph, density=2650.0)
    (tmp_path / "in.lmp").write_text(
        "units si\natom_style sphere\nboundary p p p\n"
        "read_data pendular.data\n"
        "write_dump all custom lammps.dump id type x y z radius mass vx vy vz "
        "modify format float %.17g\n"
        "write_data lammps.data\n"
    )
    run(tmp_path / "in.lmp", tmp_path)
    # LAMMPS' view of pendular's file (its dump): same spheres and box.
    d = S.read(tmp_path / "lammps.dump")
    assert np.array_equal(d.cell, sph.cell)
    assert np.array_equal(d.radii, sph.radii)
    assert np.array_equal(d.centers, sph.centers)
    assert np.array_equal(d.velocity, sph.velocity)
    # The reverse: LAMMPS' own data file read by pendular.
    back = S.read(tmp_path / "lammps.data")
    assert np.array_equal(back.cell, sph.cell)
    assert np.array_equal(back.radii, sph.radii)
    assert np.array_equal(back.centers, sph.centers)
    assert np.allclose(back.density, 2650.0, rtol=1e-15)


@pytest.mark.skipif(_lammps_runner() is None, reason="LAMMPS (python module or lmp) not installed")
def test_pendular_reads_a_packing_made_by_lammps(tmp_path):
    run = _lammps_runner()
    (tmp_path / "in.lmp").write_text(
        "units si\natom_style sphere\nboundary p p p\n"
        "region box block -1e-3 2e-3 0 2e-3 0 1e-3\ncreate_box 2 box\n"
        "create_atoms 1 random 20 12345 NULL\ncreate_atoms 2 random 10 54321 NULL\n"
        "set type 1 diameter 1e-4\nset type 2 diameter 2e-4\nset type 2 density 3000\n"
        "write_data made.data\n"
        "write_dump all custom made.dump id type xs ys zs diameter modify format float %.17g\n"
    )
    run(tmp_path / "in.lmp", tmp_path)
    a, b = S.read(tmp_path / "made.data"), S.read(tmp_path / "made.dump")
    assert len(a) == 30 and np.array_equal(a.cell, [3e-3, 2e-3, 1e-3])
    assert np.array_equal(a.ids, b.ids) and np.array_equal(a.types, b.types)
    assert np.array_equal(a.radii, np.where(a.types == 1, 5e-5, 1e-4))
    # the dump has scaled xs: xs L + xlo rounds at 1e-19 m; 1e-15 m leaves margin
    assert np.allclose(a.centers, b.centers, rtol=0, atol=1e-15)
    assert np.array_equal(a.density[a.types == 2], np.full(10, 3000.0))


@pytest.mark.skipif(not HAVE_GSD, reason="gsd not installed")
def test_gsd_trajectory_bonds_and_truncate(tmp_path):
    from pendular.io.gsdfile import BOND_TYPES, GsdTrajectory

    sph = make_spheres(n=5)
    contacts = {
        "i": [0, 1],
        "j": [1, 2],
        "shift": [[0, 0, 0], [1, 0, 0]],
        "cell_data": {"force": np.array([[3.0, 4.0, 0.0], [0.0, 0.0, 1.0]])},
    }
    bridges = {
        "i": [0, 3, 2],
        "j": [1, 4, 4],
        "shift": [[0, 0, 0], [0, -1, 0], [0, 0, 1]],
        "cell_data": {
            "force": [1e-4, 2e-4, 3e-4],
            "volume": [1e-13, 2e-13, 3e-13],
            "delta1": [0.1, 0.2, 0.3],
            "delta2": [0.3, 0.2, 0.1],
        },
    }
    traj = GsdTrajectory(tmp_path / "t.gsd")
    for step in (0, 10, 20):
        traj.append(
            step,
            step * 1e-6,
            centers=sph.centers,
            radii=sph.radii,
            cell=sph.cell,
            stress=np.ones((5, 3, 3)) * step,
            contacts=contacts,
            bridges=bridges,
            suction=4000.0,
        )
    assert traj.n_frames() == 3
    with gsd.hoomd.open(tmp_path / "t.gsd", "r") as t:
        f = t[1]
        assert f.configuration.step == 10
        assert list(f.bonds.types) == list(BOND_TYPES) and f.bonds.N == 5
        assert f.bonds.typeid.tolist() == [0, 0, 1, 1, 1]
        assert f.bonds.group.tolist() == [[0, 1], [1, 2], [0, 1], [3, 4], [2, 4]]
        assert np.allclose(f.log["bonds/force"], [5.0, 1.0, 1e-4, 2e-4, 3e-4], rtol=1e-7)
        assert np.allclose(f.log["bonds/volume"], [0, 0, 1e-13, 2e-13, 3e-13], rtol=1e-7)
        assert f.log["bonds/suction"].tolist() == [0, 0, 4000, 4000, 4000]
        assert f.log["bonds/shift"].tolist() == [
            [0, 0, 0],
            [1, 0, 0],
            [0, 0, 0],
            [0, -1, 0],
            [0, 0, 1],
        ]
        assert f.log["particles/stress"].shape == (5, 9) and np.all(f.log["particles/stress"] == 10)
        # HOOMD's box is centred on the origin
        assert np.all(np.abs(f.particles.position) <= 0.5 * sph.cell)
    mid = S.read(tmp_path / "t.gsd", frame=1)  # a trajectory's frame as a packing
    assert mid.timestep == 10 and len(mid) == 5
    assert np.all(np.abs(mid.centers - sph.centers) <= 2.0**-24 * sph.cell)
    with pytest.raises(S.FormatError, match="frame: is 3; the file has 3 frame"):
        S.read(tmp_path / "t.gsd", frame=3)
    traj.truncate(1)
    assert traj.n_frames() == 1
    assert not list(tmp_path.glob(".*tmp"))
    with pytest.raises(ValueError, match="truncate"):
        traj.truncate(2)


YADE = shutil.which("yade")


@pytest.mark.skipif(YADE is None, reason="YADE not installed")
def test_yade_loads_what_pendular_writes_and_back(tmp_path):
    """YADE's own ymport.textExt reads pendular's file into a periodic cell, and its
    export.textExt writes it again; pendular reads that back (to YADE's %g precision)."""
    sph = make_spheres(n=50)
    S.write(tmp_path / "pendular.txt", sph)
    (tmp_path / "y.py").write_text(
        "from yade import ymport, export\n"
        "lines = open('pendular.txt').read().splitlines()\n"
        "cell = [float(v) for v in next(l for l in lines if l.startswith('# cell')).split()[2:]]\n"
        "O.periodic = True\nO.cell.setBox(*cell)\n"
        "O.bodies.append(ymport.textExt('pendular.txt', format='x_y_z_r'))\n"
        "export.textExt('yade.txt', format='x_y_z_r',\n"
        "               comment='cell %r %r %r' % tuple(O.cell.size))\n"
    )
    subprocess.run(
        [YADE, "-n", "-x", "y.py"], cwd=tmp_path, check=True, capture_output=True, timeout=300
    )
    back = S.read(tmp_path / "yade.txt")
    assert np.array_equal(back.cell, sph.cell)  # %r: exact
    # export.textExt writes %g: 6 significant digits, relative error <= 5e-6
    assert np.allclose(back.radii, sph.radii, rtol=5e-6, atol=0)
    # (compared across the periodic boundary: a centre rounded up to L wraps to 0)
    d = np.mod(back.centers - sph.centers + 0.5 * sph.cell, sph.cell) - 0.5 * sph.cell
    assert np.all(np.abs(d) <= 5e-6 * np.abs(sph.centers) + 1e-300)


def test_write_a_simulation_state(tmp_path):
    import pendular

    pk = pendular.Packing.random(n=30, d_min=0.25e-3, d_max=0.30e-3, seed=5)
    sim = pendular.Simulation(pk, pendular.Material(density=2650.0))
    sim.run(5)
    S.write(tmp_path / "s.data", sim)
    back = S.read(tmp_path / "s.data")
    assert np.array_equal(back.centers, np.mod(sim.positions(), sim.cell))
    assert np.array_equal(back.velocity, sim.velocities())
    assert np.all(back.density == 2650.0)
    S.write(tmp_path / "s.dump", sim)
    assert S.read(tmp_path / "s.dump").timestep == sim.step_count == 5


LIGGGHTS = shutil.which("liggghts")


@pytest.mark.skipif(LIGGGHTS is None, reason="LIGGGHTS not installed")
def test_liggghts_reads_what_pendular_writes_and_back(tmp_path):
    """LIGGGHTS 3.8 (atom_style granular) reads pendular's data file; its write_data
    and dump custom outputs read back as the same spheres."""
    sph = make_spheres(n=40)
    S.write(tmp_path / "pendular.data", sph)
    fmt = '"%d %d' + " %.17g" * 5 + '"'
    (tmp_path / "in.liggghts").write_text(
        "atom_style granular\natom_modify map array\nboundary p p p\nnewton off\n"
        "communicate single vel yes\nunits si\nread_data pendular.data\n"
        f"write_dump all custom lig.dump id type x y z radius density modify format {fmt}\n"
        "write_data lig.data\n"
    )
    subprocess.run(
        [LIGGGHTS, "-in", "in.liggghts", "-log", "none", "-echo", "none"],
        cwd=tmp_path,
        check=True,
        capture_output=True,
        timeout=120,
    )
    data = S.read(tmp_path / "lig.data")  # %.16e: exact
    assert np.array_equal(data.cell, sph.cell) and np.array_equal(data.radii, sph.radii)
    assert np.array_equal(data.centers, sph.centers)
    assert np.allclose(data.density, 2500.0, rtol=1e-15, atol=0)  # recomputed from the mass
    dump = S.read(tmp_path / "lig.dump")
    assert np.array_equal(dump.radii, sph.radii)
    # LIGGGHTS prints the dump's box bounds with %g (6 digits)
    assert np.allclose(dump.cell, sph.cell, rtol=5e-6, atol=0)
    d = np.mod(dump.centers - sph.centers + 0.5 * sph.cell, sph.cell) - 0.5 * sph.cell
    assert np.all(np.abs(d) <= 5e-6 * sph.cell)


def test_gsd_frame_of_a_tilted_cell_is_the_same_packing_turned():
    """A tilted cell matrix H becomes HOOMD's upper-triangular box through H = Q R: the
    box's lattice is R, every centre is Q^T x modulo R (a rigid rotation), and an
    orthorhombic H gives the edges' frame exactly."""
    pytest.importorskip("gsd")
    from pendular.io.gsdfile import make_frame

    rng = np.random.default_rng(3)
    h = np.array([[2e-3, 0.7e-3, 0.1e-3], [0.2e-3, 2.1e-3, 0.0], [0.0, 0.3e-3, 2.2e-3]])
    s = rng.random((40, 3))
    x = s @ h.T
    f = make_frame(0, 0.0, x, np.full(40, 1e-4), h)
    lx, ly, lz, xy, xz, yz = f.configuration.box
    r = np.array([[lx, xy * ly, xz * lz], [0.0, ly, yz * lz], [0.0, 0.0, lz]])
    q = h @ np.linalg.inv(r)
    # Q is a rotation (orthogonal, det +1): lengths and the volume are kept.
    assert np.allclose(q.T @ q, np.eye(3), atol=1e-12) and np.linalg.det(q) == pytest.approx(1.0)
    assert np.linalg.det(r) == pytest.approx(np.linalg.det(h), rel=1e-12)
    # Each centre, in the box's lattice (HOOMD's box is centred on the origin), differs
    # from its reduced position by whole cells.
    back = np.linalg.solve(r, np.asarray(f.particles.position, dtype=float).T).T + 0.5
    d = back - s
    assert np.allclose(d, np.rint(d), atol=1e-5)  # single precision positions
    edges = make_frame(0, 0.0, x @ np.eye(3), np.full(40, 1e-4), np.diag([2e-3, 2.1e-3, 2.2e-3]))
    plain = make_frame(0, 0.0, x, np.full(40, 1e-4), [2e-3, 2.1e-3, 2.2e-3])
    assert list(edges.configuration.box) == list(plain.configuration.box)
