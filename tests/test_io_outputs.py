"""The runner's optional outputs: ``[output] gsd`` (a GSD trajectory beside the VTK
frames, resumed like them) and ``[output] parquet`` (Parquet copies of the tables)."""

import numpy as np
import pytest
from pendular import config as C
from pendular.experiments.runner import Runner
from test_runner import CONFIG, FakeWalk

gsd_hoomd = pytest.importorskip("gsd.hoomd")


def _run(tmp_path, out, extra, resume=False, fail_at=None):
    p = tmp_path / "fake.toml"
    p.write_text(CONFIG + extra)
    exp = FakeWalk(C.load_config(p))
    exp.fail_at = fail_at
    return Runner(exp, tmp_path / out, resume=resume, quiet=True, argv=["t"]).run()


def _frames(path):
    with gsd_hoomd.open(path, "r") as t:
        return [(f.configuration.step, np.array(f.particles.position)) for f in t]


@pytest.mark.parametrize("fail_at", [125, 170])
def test_gsd_trajectory_follows_vtk_and_resumes(tmp_path, fail_at):
    _run(tmp_path, "ref", "gsd = true\n")
    ref = _frames(tmp_path / "ref" / "trajectory.gsd")
    # one GSD frame per VTK frame: every 40 steps plus the two stage ends
    assert len(ref) == len(list((tmp_path / "ref" / "vtk").glob("spheres_*.vtu"))) == 6
    assert [s for s, _ in ref] == [40, 80, 100, 120, 160, 190]
    with pytest.raises(KeyboardInterrupt):
        _run(tmp_path, "cut", "gsd = true\n", fail_at=fail_at)
    _run(tmp_path, "cut", "gsd = true\n", resume=True)
    cut = _frames(tmp_path / "cut" / "trajectory.gsd")
    assert [s for s, _ in cut] == [s for s, _ in ref]
    assert all(np.array_equal(a, b) for (_, a), (_, b) in zip(ref, cut, strict=True))


def test_parquet_copies(tmp_path):
    pytest.importorskip("pyarrow")
    import pendular.io

    _run(tmp_path, "p", "parquet = true\n")
    a = pendular.io.read_table(tmp_path / "p" / "timeseries.csv")
    b = pendular.io.read_table(tmp_path / "p" / "timeseries.parquet")
    assert a.equals(b) and b.attrs["meta"]["experiment"] == "fake_walk"


def test_unknown_output_key_still_refused(tmp_path):
    p = tmp_path / "fake.toml"
    p.write_text(CONFIG + "gsdd = true\n")
    with pytest.raises(C.ConfigError, match="gsd"):
        C.load_config(p)


def test_gsd_frame_of_a_wet_simulation(tmp_path):
    """A real wet state: one bond per contact and per bridge, bridge volumes and forces
    those of the engine, the suction on every bridge, positions in HOOMD's centred box."""
    import pendular
    from pendular.experiments.common import vtk_frame
    from pendular.io.gsdfile import GsdTrajectory

    pk = pendular.Packing.random(n=200, d_min=0.25e-3, d_max=0.30e-3, seed=4, solid_fraction=0.35)
    sim = pendular.Simulation(pk, pendular.Material())
    sim.set_suction(4e3, surface_tension=0.073, contact_angle=np.radians(10), rule="equilibrium")
    sim.run(20)
    data = vtk_frame(sim)
    time_s = data.pop("time")
    GsdTrajectory(tmp_path / "w.gsd").append(sim.step_count, time_s, suction=4e3, **data)
    st = sim.capillary_state(exact=False)
    n_c = len(data["contacts"]["i"])
    n_b = len(data["bridges"]["i"])
    assert n_b == st.n_bridges > 0
    with gsd_hoomd.open(tmp_path / "w.gsd", "r") as t:
        f = t[0]
    assert f.bonds.N == n_c + n_b and f.particles.N == 200
    bridge = f.bonds.typeid == 1
    assert bridge.sum() == n_b
    assert np.array_equal(f.bonds.group[bridge, 0], data["bridges"]["i"])
    np.testing.assert_allclose(
        f.log["bonds/volume"][bridge], data["bridges"]["cell_data"]["volume"], rtol=1e-6
    )
    assert np.all(f.log["bonds/suction"][bridge] == 4e3)
    assert np.all(f.log["bonds/volume"][~bridge] == 0)
    assert np.all(f.log["bonds/delta1"][bridge] > 0)
    np.testing.assert_allclose(
        np.asarray(f.particles.position) + 0.5 * sim.cell,
        np.mod(sim.positions(), sim.cell),
        rtol=0,
        atol=1e-6 * sim.cell.max(),  # float32
    )


def test_ovito_reads_the_bonds(tmp_path):
    """OVITO itself (its Python module, when installed: pip install ovito) reads the
    bond types, the log/bonds properties, and finds each bond's periodic image equal to
    pendular's shift."""
    ovito_io = pytest.importorskip("ovito.io")
    import pendular
    from pendular.experiments.common import vtk_frame
    from pendular.io.gsdfile import GsdTrajectory

    pk = pendular.Packing.random(n=200, d_min=0.25e-3, d_max=0.30e-3, seed=4, solid_fraction=0.35)
    sim = pendular.Simulation(pk, pendular.Material())
    sim.set_suction(4e3, surface_tension=0.073, contact_angle=np.radians(10), rule="equilibrium")
    sim.run(20)
    data = vtk_frame(sim)
    time_s = data.pop("time")
    GsdTrajectory(tmp_path / "w.gsd").append(sim.step_count, time_s, suction=4e3, **data)
    frame = ovito_io.import_file(str(tmp_path / "w.gsd")).compute(0)
    bonds = frame.particles.bonds
    types = {t.id: t.name for t in bonds["Bond Type"].types}
    assert types == {0: "contact", 1: "bridge"}
    kind = np.asarray(bonds["Bond Type"])
    assert (kind == 1).sum() == len(data["bridges"]["i"]) > 0
    for name in ("force", "volume", "suction", "delta1", "delta2", "shift"):
        assert name in bonds, name
    assert np.array_equal(np.asarray(bonds["Periodic Image"]), np.asarray(bonds["shift"]))
    np.testing.assert_allclose(
        np.asarray(frame.particles["Radius"]), sim.radii(), rtol=2.0**-23, atol=0
    )
