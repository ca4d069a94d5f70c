"""Liquid modes of a Simulation (``set_liquid``): the drained ``suction`` mode as
``set_suction``, the fixed ``water_content`` mode (uniform suction solved so that the
bridges hold the target liquid), the liquid balance, the per-bridge suction column, the
liquid columns of time series, VTK and table rows, and the input checks."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pendular
import pytest
from pendular import Material, Packing, Simulation
from pendular.experiments.common import liquid_columns, vtk_frame

THETA = np.radians(10)
GAMMA = 0.073
REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def packing():
    """The YADE Table 1 packing at 10 kPa (1000 spheres, ~2900 contacts)."""
    return Packing.load(REPO / "benchmarks" / "packings" / "table1_N1000.csv")


@pytest.fixture(scope="module")
def drained_liquid(packing):
    """Liquid [m^3] of the drained contact-rule state at 4 kPa (engine table)."""
    sim = Simulation(packing, Material())
    sim.set_liquid(
        "suction", suction=4e3, surface_tension=GAMMA, contact_angle=THETA, rule="contact"
    )
    return sim.capillary_state(exact=False).liquid_volume


def _water(packing, volume, **kw):
    sim = Simulation(packing, Material())
    out = sim.set_liquid(
        "water_content",
        volume=volume,
        surface_tension=GAMMA,
        contact_angle=THETA,
        rule=kw.pop("rule", "contact"),
        **kw,
    )
    return sim, out


def test_suction_mode_is_set_suction_bit_for_bit(packing):
    a, b = Simulation(packing, Material()), Simulation(packing, Material())
    a.set_suction(4e3, surface_tension=GAMMA, contact_angle=THETA, rule="contact")
    b.set_liquid("suction", suction=4e3, surface_tension=GAMMA, contact_angle=THETA, rule="contact")
    for s in (a, b):
        s.set_axis_control(1, strain_rate=-20.0)
        s.run(50)
    assert np.array_equal(a.positions(), b.positions())
    assert np.array_equal(a.stress(), b.stress())
    assert b.suction() == 4e3
    bal = b.liquid_balance()
    assert bal.total == bal.bridges > 0 and bal.films == 0.0 and bal.error == 0.0


def test_water_content_recovers_the_drained_suction_and_holds_the_target(packing, drained_liquid):
    sim, out = _water(packing, drained_liquid, solve_every=1)
    # The drained 4 kPa state holds this liquid: the solve finds 4 kPa back. Tolerance
    # 1e-3 relative: table volume error (~1e-4 measured) times |d ln V / d ln uc| (~2).
    assert isinstance(out, pendular.simulation.SuctionSolve)
    assert out.suction == pytest.approx(4e3, rel=1e-3)
    assert sim.suction() == out.suction
    assert out.n_merged_menisci == 0 and out.bridges > 2000
    bal = sim.liquid_balance()
    assert bal.total == drained_liquid
    assert abs(bal.error) <= 1e-10 * bal.total and bal.films == 0.0
    # Per-bridge suction column: the uniform solved suction on every bridge.
    st = sim.capillary_state(exact=False)
    assert np.all(st.bridges.suction == sim.suction())
    assert st.liquid_volume == pytest.approx(drained_liquid, rel=1e-9)


def test_water_content_holds_the_liquid_at_every_record_while_shearing(packing, drained_liquid):
    sim, _ = _water(packing, drained_liquid, solve_every=1)
    ts = sim.triaxial(axial_strain=0.002, lateral_stress=10e3, record_every=25)
    total = ts.liquid_total
    assert np.all(total == drained_liquid)
    # Solved every step: the bridges of every record hold the target (tolerance 1e-10).
    assert np.max(np.abs(ts.liquid_bridges / total - 1.0)) <= 1e-10
    assert np.all(ts.liquid_films == 0.0)
    assert np.ptp(ts.suction) > 0.0, "the suction follows the deformation"
    assert ts.n_formed[0] == 0 and np.all(ts.n_formed >= 0)
    assert ts.n_formed.sum() + ts.n_ruptured.sum() > 0, "contacts open and close"
    ev = sim.bridge_events()
    assert ev.formed >= ts.n_formed.sum() and sim.capillary_settings.solves > 100


def test_solve_every_k_bounds_the_drift_between_solves(packing, drained_liquid):
    # Between solves the suction stays and the bridges' liquid follows the distances.
    drift = {}
    for k in (1, 10):
        sim, _ = _water(packing, drained_liquid, solve_every=k)
        ts = sim.triaxial(axial_strain=0.002, lateral_stress=10e3, record_every=7)
        drift[k] = np.max(np.abs(ts.liquid_bridges / ts.liquid_total - 1.0))
    assert drift[1] <= 1e-10
    # Measured 1e-6-order at k = 10 in this quasi-static shear; 1e-4 leaves margin.
    assert 1e-10 < drift[10] < 1e-4, drift


def test_saturation_and_water_content_give_the_same_target(packing, drained_liquid):
    sim, _ = _water(packing, drained_liquid)
    void = sim.capillary_state(exact=False).void_volume
    by_sr = Simulation(packing, Material())
    by_sr.set_liquid(
        "water_content",
        saturation=drained_liquid / void,
        surface_tension=GAMMA,
        contact_angle=THETA,
        rule="contact",
    )
    assert by_sr.liquid_balance().total == pytest.approx(drained_liquid, rel=1e-12)
    solid = float(np.sum(4 / 3 * np.pi * np.asarray(sim.radii()) ** 3))
    w = drained_liquid * 1000.0 / (2650.0 * solid)
    by_w = Simulation(packing, Material())
    by_w.set_liquid(
        "water_content",
        water_content=w,
        solid_density=2650.0,
        surface_tension=GAMMA,
        contact_angle=THETA,
        rule="contact",
    )
    assert by_w.liquid_balance().total == pytest.approx(drained_liquid, rel=1e-12)


def test_outputs_carry_the_liquid(packing, drained_liquid):
    sim, _ = _water(packing, drained_liquid, solve_every=1)
    sim.run(5)
    cols = liquid_columns(sim, sim.capillary_state(exact=False))
    assert cols["liquid_mode"] == "water_content"
    assert cols["suction_Pa"] == sim.suction() and cols["n_merged_menisci"] == 0
    assert cols["liquid_total_m3"] == drained_liquid and "n_formed" in cols
    again = liquid_columns(sim)
    assert again["n_formed"] == 0 and again["n_ruptured"] == 0, "counts since the last row"
    frame = vtk_frame(sim)
    cd = frame["bridges"]["cell_data"]
    assert np.all(cd["suction"] == sim.suction()) and np.all(cd["volume"] > 0)
    assert np.all(cd["force"] > 0)


def test_bad_input_is_named_before_any_work(packing, drained_liquid):
    sim = Simulation(packing, Material())
    kw = dict(surface_tension=GAMMA, contact_angle=THETA)
    cases = [
        (dict(mode="wet"), "^mode: is 'wet'"),
        (dict(mode="water_content", volume=-1e-10), "^volume: is -1e-10 m\\^3; valid range > 0"),
        (dict(mode="water_content", volume=float("nan")), "^volume: is nan"),
        (dict(mode="water_content", saturation=1.2), "^saturation: is 1.2; valid range \\(0, 1\\]"),
        # Above what the pendular bridges hold over the suction range (message gives it).
        (dict(mode="water_content", saturation=0.5), "^saturation: is 0.5; the pendular bridges"),
        (dict(mode="water_content", water_content=0.01), "^solid_density: is None"),
        (dict(mode="water_content"), "give exactly one"),
        (dict(mode="water_content", volume=1e-10, saturation=0.01), "give exactly one"),
        (dict(mode="water_content", volume=1e-10, overlap="geometric"), "^overlap: is 'geometric'"),
        (dict(mode="water_content", volume=1e-10, rule="sometimes"), "^rule: is 'sometimes'"),
        (dict(mode="water_content", volume=1e-10, suction=4e3), "^suction: is 4000.0 Pa; not an"),
        (dict(mode="water_content", volume=1e-10, solve_every=0), "^solve_every: is 0"),
        (dict(mode="water_content", volume=1e-10, suction_range=(5e3, 1e3)), "^suction_range"),
        (dict(mode="suction"), "^suction: is None"),
        (dict(mode="suction", suction=4e3, volume=1e-10), "^volume: is 1e-10; not an input"),
        (dict(mode="bridge_volume", water_content=0.01), "^water_content: not an input"),
    ]
    for args, match in cases:
        mode = args.pop("mode")
        with pytest.raises(ValueError, match=match):
            sim.set_liquid(mode, **kw, **args)
    assert sim.capillary_settings is None, "nothing was set"
    with pytest.raises(ValueError, match="^suction: no liquid"):
        sim.suction()


def test_state_file_keeps_the_water_content_mode(packing, drained_liquid, tmp_path):
    sim, _ = _water(packing, drained_liquid, solve_every=3)
    sim.set_axis_control(1, strain_rate=-20.0)
    sim.run(20)
    sim.take_bridge_events()  # a record: the per-record counts restart here
    sim.run(200)
    sim.save(tmp_path / "w.sim")
    back = pendular.Simulation.load(tmp_path / "w.sim")
    assert back.capillary_settings == sim.capillary_settings
    sim.run(20)
    back.run(20)
    assert np.array_equal(sim.positions(), back.positions())
    assert back.liquid_balance() == sim.liquid_balance()
    # The mark travels with the state: a resumed series counts the same events.
    ev = sim.take_bridge_events()
    assert back.take_bridge_events() == ev and ev.formed > 0
    assert sim.take_bridge_events() == pendular.simulation.BridgeEvents(0, 0)


def test_undrained_triaxial_quick(tmp_path):
    from pendular import config as C
    from pendular.experiments.runner import Runner, get_experiment
    from pendular.io.table import read_table

    cfg = C.load_config(REPO / "experiments" / "undrained_triaxial.toml", quick=True)
    Runner(get_experiment(cfg.experiment)(cfg), tmp_path, quiet=True).run()
    for f in ("undrained_triaxial.png", "summary.json", "timeseries.csv"):
        assert (tmp_path / f).stat().st_size > 0, f
    import json

    s = json.loads((tmp_path / "summary.json").read_text())
    drained, fixed = s["suction 4000"], s["water_content 4000"]
    # Same start: the fixed-liquid run starts at the drained state's suction.
    assert drained["suction_start_Pa"] == drained["suction_end_Pa"] == 4000.0
    assert fixed["suction_start_Pa"] == pytest.approx(4000.0, rel=1e-6)
    # Drained, Sr follows the pores; at fixed liquid the suction moves instead, and the
    # liquid stays at its total (the balance error: the solve's residual, 1e-10, plus the
    # drift between solves, measured ~1e-5 at solve_every = 10).
    assert fixed["suction_end_Pa"] != fixed["suction_start_Pa"]
    assert fixed["liquid_balance_max_rel_error"] <= 1e-9
    t = read_table(tmp_path / "timeseries.csv")
    st = t["stage"].astype(str)
    wc = st == "triaxial_water_content_uc4000Pa"
    assert np.all(t["liquid_total_m3"][wc] == t["liquid_total_m3"][wc][0])
    assert np.max(np.abs(t["liquid_bridges_m3"][wc] / t["liquid_total_m3"][wc] - 1)) < 1e-4
    # Bridge volumes kept: the same start (the drained bridges' liquid), the suction then
    # each bridge's own, the liquid only moved between bridges and films (round-off).
    kept = s["bridge_volume 4000"]
    assert kept["suction_start_Pa"] == pytest.approx(4000.0, rel=1e-3)
    assert kept["liquid_balance_max_rel_error"] <= 1e-12
    bv = st == "triaxial_bridge_volume_uc4000Pa"
    assert t["liquid_total_m3"][bv][0] == pytest.approx(t["liquid_total_m3"][wc][0], rel=1e-12)


def test_merged_menisci_are_reported_not_silently_pendular(packing):
    # Sr = 0.19 on this packing needs ~1 kPa: the caps of neighbouring bridges overlap.
    sim = Simulation(packing, Material())
    with pytest.warns(UserWarning, match="^n_merged_menisci = [1-9]"):
        out = sim.set_liquid(
            "water_content",
            saturation=0.19,
            surface_tension=GAMMA,
            contact_angle=THETA,
            rule="equilibrium",
        )
    assert out.n_merged_menisci > 0
    assert abs(sim.liquid_balance().error) <= 1e-10 * sim.liquid_balance().total


def test_set_liquid_takes_unit_strings_and_the_engine_defaults(packing, drained_liquid):
    a, _ = _water(packing, drained_liquid)
    b = Simulation(packing, Material())
    b.set_liquid(
        "water_content",
        volume=f"{drained_liquid * 1e9!r} mm^3",
        surface_tension="73 mN/m",
        contact_angle="10 deg",
        rule="contact",
        suction_range=("1 kPa", "1 MPa"),
    )
    s, d = b.capillary_settings, pendular._core.DEFAULTS
    assert s.mode == "water_content" and a.capillary_settings.mode == "water_content"
    # mm^3 to m^3 and mN/m to N/m are one multiplication each: rounding only.
    assert s.target == pytest.approx(drained_liquid, rel=1e-15)
    assert s.surface_tension == pytest.approx(GAMMA, rel=1e-15)
    assert s.contact_angle == pytest.approx(THETA, rel=1e-15)
    assert (s.solve_every, s.tolerance, s.suction_range) == (
        d.solve_every,
        d.water_tolerance,
        d.suction_range,
    )
    # Both solves hold the target to 1e-10 relative; |d ln V / d ln uc| ~ 2 turns that
    # into ~1e-10 on the suction, 1e-8 leaves margin for the rounding of the target.
    assert b.suction() == pytest.approx(a.suction(), rel=1e-8)
    dry = Simulation(packing, Material())
    assert dry.capillary_settings is None and dry.bridge_events() is None
    assert a.bridge_events() == pendular.simulation.BridgeEvents(
        a.capillary_settings.formed, a.capillary_settings.ruptured
    )


def test_water_content_through_simple_shear_and_a_cell_flip(packing, drained_liquid):
    """The fixed-water-content mode in the general cell: the suction solves see the same
    pairs across the tilted boundary and through a flip, and the liquid stays at its
    target (the solve's tolerance plus the drift between solves)."""
    sim, _ = _water(packing, drained_liquid, solve_every=10)
    # A fast shear (I = 0.05): this checks the bookkeeping, not the quasi-static response.
    out = sim.simple_shear(0.7, 10e3, inertial_number=0.05)
    assert out["flips"][-1] >= 1
    bal = sim.liquid_balance()
    assert bal.total == drained_liquid
    # At the last solve the bridges held the target to its tolerance (1e-10).
    assert abs(bal.error) <= 1e-9 * bal.total
    ev = sim.bridge_events()
    assert ev.formed > 0 and ev.ruptured > 0
    # The analysis in the tilted cell finds the engine's bridges at the solved suction:
    # their liquid is the target within the drift since the last solve (<= 10 steps of a
    # shear 50 times faster than a quasi-static one: 1.4e-3 measured; 5e-3 bounds it).
    st = sim.capillary_state(exact=False)
    assert st.liquid_volume == pytest.approx(drained_liquid, rel=5e-3)
