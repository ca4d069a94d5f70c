"""The ``bridge_volume`` liquid mode: constant-volume bridges with per-particle films
(``Simulation.set_liquid("bridge_volume", ...)``): the initial distributions, the
migration rules worked by hand on three spheres, rupture at the constant-volume rupture
distance, exact conservation with the same bits for any thread count and across
save/load, the per-bridge capillary state, and the input checks."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from pendular import Material, Packing, Simulation
from pendular import capillary as cap
from pendular.experiments.common import liquid_columns, vtk_frame

THETA = np.radians(10)
GAMMA = 0.073
REPO = Path(__file__).resolve().parents[1]
R = 1e-4


@pytest.fixture(scope="module")
def packing():
    """The YADE Table 1 packing at 10 kPa (1000 spheres, ~2900 contacts)."""
    return Packing.load(REPO / "benchmarks" / "packings" / "table1_N1000.csv")


def _drained(packing, threads=None):
    sim = Simulation(packing, Material(), threads=threads)
    sim.set_liquid(
        "suction", suction=4e3, surface_tension=GAMMA, contact_angle=THETA, rule="contact"
    )
    return sim


def _extension(sim):
    """Lateral 10 kPa total stress, axial extension: contacts open, bridges rupture."""
    for a in (0, 2):
        sim.set_axis_control(a, stress=10e3)
    sim.set_axis_control(1, strain_rate=50.0)


def test_current_bridges_keep_their_liquid(packing):
    sim = _drained(packing)
    drained = sim.capillary_state(exact=False)
    assert sim.set_liquid("bridge_volume", surface_tension=GAMMA, contact_angle=THETA) is None
    s = sim.capillary_settings
    assert s.mode == "bridge_volume" and s.rule == "contact" and s.overlap == "zero"
    assert s.n_bridges == len(drained.bridges)
    bal = sim.liquid_balance()
    # The bridges' volumes are the engine table's at 4 kPa, summed in another order.
    assert bal.total == pytest.approx(drained.liquid_volume, rel=1e-12)
    assert bal.films == 0.0 and bal.error == 0.0
    assert np.all(sim.film_volumes() == 0.0)
    # Each bridge's suction from its volume: 4 kPa back, within the two tables' errors
    # (volume table suction error plus |d ln uc / d ln V| (~0.5) times the suction
    # table's volume error: 1e-3 covers both with margin).
    assert sim.suction() == pytest.approx(4e3, rel=1e-3)
    st = sim.capillary_state()
    assert len(st.bridges) == s.n_bridges
    assert np.allclose(st.bridges.suction, 4e3, rtol=2e-3)
    # Solved exactly at their own volumes: the analysis holds the stored liquid (the
    # solver's volume precision, 1e-9, times a sum).
    assert st.liquid_volume == pytest.approx(bal.bridges, rel=1e-8)


def test_liquid_is_conserved_with_the_same_bits_for_any_thread_count(packing):
    runs = []
    for threads in (1, 2, 3):
        sim = _drained(packing, threads)
        sim.set_liquid("bridge_volume", surface_tension=GAMMA, contact_angle=THETA)
        _extension(sim)
        worst = 0.0
        for _ in range(8):
            sim.run(500)
            bal = sim.liquid_balance()
            worst = max(worst, abs(bal.error) / bal.total)
        ev = sim.bridge_events()
        # The test means something only if liquid moved: bridges broke and formed.
        assert ev.ruptured > 100 and ev.formed > 20
        assert bal.films > 0.0
        # Liquid is moved, never made: round-off of a few additions per event and of the
        # audit's sums (60 000 terms): 1e-12 relative is the bound (measured
        # 3.5e-15).
        assert worst <= 1e-12
        runs.append((sim.positions(), sim.film_volumes(), sim.stress(), sim.suction()))
    for other in runs[1:]:
        for a, b in zip(runs[0], other, strict=True):
            assert np.array_equal(a, b)
    # Eq. 25 summed bridge by bridge, each with its own suction (they now spread over
    # hundreds of Pa), equals Eq. 32 up to the zero-overlap convention, whose bound is the
    # largest overlap ratio (``max_overlap_ratio``, 3.3e-4 here; measured 6e-5); the
    # volume-weighted mean suction in place of each bridge's misses by 3e-2.
    st = sim.capillary_state()
    assert np.ptp(st.bridges.suction) > 500.0
    gap = np.linalg.norm(st.sigma_cap - st.sigma_cap_dem) / np.linalg.norm(st.sigma_cap)
    assert gap <= st.max_overlap_ratio


def test_films_spread_by_surface_then_shared_by_the_contacts(packing):
    sim = Simulation(packing, Material())
    # Small enough that no contact's shares reach the largest bridge volume (0.05 R_min^3).
    v = 3e-11
    sim.set_liquid("bridge_volume", volume=v, surface_tension=GAMMA, contact_angle=THETA)
    bal = sim.liquid_balance()
    # The audit sums ~3000 bridges and 1000 films: N eps ~ 5e-13 bounds its rounding.
    assert bal.total == v and abs(bal.error) <= 5e-13 * v
    r = np.asarray(sim.radii())
    film0 = v * r**2 / np.sum(r**2)
    c = sim.interactions("contact")
    i, j = np.asarray(c.i), np.asarray(c.j)
    touching = np.asarray(c.gap) <= 0.0
    z = np.bincount(i[touching], minlength=len(r)) + np.bincount(j[touching], minlength=len(r))
    films = sim.film_volumes()
    # A particle with contacts gave its film to them (to the last ulps); one without kept
    # its share of the surface.
    assert np.all(films[z > 0] <= 1e-12 * film0[z > 0])
    assert np.allclose(films[z == 0], film0[z == 0], rtol=1e-15, atol=0.0)
    st = sim.capillary_state()
    want = film0[i[touching]] / z[i[touching]] + film0[j[touching]] / z[j[touching]]
    assert len(st.bridges) == touching.sum()
    assert np.sort(st.bridges.volume) == pytest.approx(np.sort(want), rel=1e-8)


def _three_in_a_row(chi=1.0, v_max=None):
    """Spheres A, B, C of radius R touching along x in a 1 mm cell, the liquid V spread
    by the initial rule: films R^2-uniform (V/3 each), z = (1, 2, 1), so bridges AB and
    BC get V/3 + V/6 = V/2 each and the films are empty."""
    v = 2e-3 * R**3
    x = 0.5e-3 + np.array([-2 * R, 0.0, 2 * R]) * (1 - 1e-6)
    pk = Packing.from_arrays(
        np.column_stack([x, np.full(3, 0.5e-3), np.full(3, 0.5e-3)]), np.full(3, R), [1e-3] * 3
    )
    sim = Simulation(pk, Material(), damping=0.0)
    kw = {} if v_max is None else {"max_bridge_volume": v_max}
    sim.set_liquid(
        "bridge_volume",
        volume=v,
        surface_tension=GAMMA,
        contact_angle=THETA,
        distribution=chi,
        min_bridge_volume=1e-5 * R**3,
        **kw,
    )
    return sim, v


def _pull_c(sim, speed, until):
    """Hold A and B still and move C along x at `speed` [m/s] until `until(sim)`; the
    surface gap B-C [m] at each step."""
    gaps = []
    for _ in range(20000):
        sim.set_velocities([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [speed, 0.0, 0.0]])
        sim.run(1)
        x = sim.positions()
        gaps.append(float(np.linalg.norm(x[2] - x[1]) - 2 * R))
        if until(sim):
            return gaps
    raise AssertionError("the condition was never reached")


@pytest.mark.parametrize(
    ("chi", "v_max", "ab", "film_b"),
    [
        # distribution 1: B's half of BC (V/4) all to AB.
        (1.0, None, 0.75, 0.0),
        # distribution 1/2: V/8 to AB, V/8 to B's film.
        (0.5, None, 0.625, 0.125),
        # capped: AB takes up to 0.6 V, the excess 0.15 V to B's film.
        (1.0, 0.6, 0.6, 0.15),
    ],
)
def test_rupture_splits_the_liquid_by_the_rules(chi, v_max, ab, film_b):
    sim, v = _three_in_a_row(chi, None if v_max is None else v_max * 2e-3 * R**3)
    st = sim.capillary_state()
    assert np.allclose(st.bridges.volume, v / 2, rtol=1e-8)
    assert np.all(sim.film_volumes() == 0.0)
    gaps = _pull_c(sim, 0.5, lambda s: s.bridge_events().ruptured == 1)
    films = sim.film_volumes()
    # C has no other bridge: its half is its film. Exact up to the rounding of a half.
    assert films[2] == pytest.approx(v / 4, rel=1e-15)
    assert films[1] == pytest.approx(film_b * v, rel=1e-14, abs=1e-30)
    assert films[0] == 0.0
    st = sim.capillary_state()
    assert len(st.bridges) == 1 and st.bridges.volume[0] == pytest.approx(ab * v, rel=1e-8)
    assert abs(sim.liquid_balance().error) <= 1e-15 * v
    # Rupture at the constant-volume rupture distance. The pass of the step that found BC
    # beyond it is the next to last (the exchange of the last step moved the liquid), so
    # the exact distance lies between the gaps of the two steps before, widened by the
    # table's rupture-distance error (2e-3 relative bounds its measured error with margin).
    d_r = cap.rupture_distance_volume(R, R, v / 2, surface_tension=GAMMA, contact_angle=THETA)
    assert gaps[-3] * (1 - 2e-3) <= d_r <= gaps[-2] * (1 + 2e-3)


def test_a_new_contact_forms_its_bridge_from_the_two_films():
    sim, v = _three_in_a_row(1.0)
    _pull_c(sim, 0.5, lambda s: s.bridge_events().ruptured == 1)
    film_c = sim.film_volumes()[2]
    # Back to contact: B's film is empty, so the new bridge is C's film.
    _pull_c(sim, -0.5, lambda s: s.bridge_events().formed == 1)
    sim.run(1)
    films = sim.film_volumes()
    assert films[1] == 0.0 and films[2] == 0.0
    st = sim.capillary_state()
    vols = np.sort(st.bridges.volume)
    assert vols == pytest.approx(np.sort([film_c, 0.75 * v]), rel=1e-8)
    assert abs(sim.liquid_balance().error) <= 1e-15 * v


def test_save_load_resumes_bit_for_bit(packing, tmp_path):
    a = _drained(packing)
    a.set_liquid("bridge_volume", surface_tension=GAMMA, contact_angle=THETA)
    _extension(a)
    a.run(1500)
    path = tmp_path / "bv.state"
    a.save(path)
    b = Simulation.load(path)
    assert b.capillary_settings == a.capillary_settings
    assert np.array_equal(b.film_volumes(), a.film_volumes())
    for s in (a, b):
        s.run(1500)
    assert np.array_equal(a.positions(), b.positions())
    assert np.array_equal(a.film_volumes(), b.film_volumes())
    assert a.liquid_balance() == b.liquid_balance()
    assert a.bridge_events() == b.bridge_events()


def test_time_series_columns_and_vtk_fields(packing):
    sim = _drained(packing)
    sim.set_liquid("bridge_volume", surface_tension=GAMMA, contact_angle=THETA)
    _extension(sim)
    sim.run(2500)
    cols = liquid_columns(sim)
    assert cols["liquid_mode"] == "bridge_volume"
    assert cols["n_ruptured"] > 0 and cols["liquid_films_m3"] > 0.0
    assert liquid_columns(sim)["n_ruptured"] == 0  # counts since the previous call
    frame = vtk_frame(sim)
    assert np.array_equal(frame["point_data"]["film_volume"], sim.film_volumes())
    cd = frame["bridges"]["cell_data"]
    assert len(cd["volume"]) == sim.capillary_settings.n_bridges
    # Suctions are each bridge's own: stretched ones near rupture go negative (the
    # constant-volume meniscus flattens); every bridge still pulls.
    assert np.all(np.isfinite(cd["suction"])) and np.ptp(cd["suction"]) > 100.0
    assert np.all(cd["force"] > 0.0)


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        (dict(rule="equilibrium"), "^rule: is 'equilibrium'; mode 'bridge_volume' needs"),
        (dict(overlap="geometric"), "^overlap: is 'geometric'"),
        (dict(volume=1e-10, distribution=1.5), r"^distribution: is 1.5; valid range \[0, 1\]"),
        (dict(volume=1e-10, max_bridge_volume=1e-20), "^max_bridge_volume: is 1e-20"),
        (dict(volume=-1e-10), "^volume"),
        (dict(volume=1.0), "^volume: is 1.0; .* exceeds what the .* contacts"),
        (dict(saturation=1e-3, volume=1e-10), "give exactly one"),
        (dict(volume=1e-10, spread="even"), "^spread: is 'even'; not an input"),
        (dict(solve_every=3), "^solve_every: is 3; not an input of mode 'bridge_volume'"),
    ],
)
def test_bad_input_is_refused_before_any_work(packing, kw, match):
    sim = Simulation(packing, Material())
    with pytest.raises(ValueError, match=match):
        sim.set_liquid("bridge_volume", surface_tension=GAMMA, contact_angle=THETA, **kw)
    assert sim.capillary_settings is None


def test_a_dry_state_needs_an_amount(packing):
    sim = Simulation(packing, Material())
    with pytest.raises(ValueError, match="none given and the state holds no bridges"):
        sim.set_liquid("bridge_volume")
    with pytest.raises(ValueError, match="film_volumes: the liquid mode is not"):
        sim.film_volumes()


def test_tensile_strength_quick(tmp_path):
    """The tension tests of experiments/tensile_strength.toml, quick variant: a tensile
    peak at each saturation, the liquid held at its target, Rumpf's estimate beside."""
    import json

    from pendular import config as C
    from pendular.experiments.runner import Runner, get_experiment
    from pendular.io.table import read_table

    cfg = C.load_config(REPO / "experiments" / "tensile_strength.toml", quick=True)
    Runner(get_experiment(cfg.experiment)(cfg), tmp_path, quiet=True).run()
    assert (tmp_path / "tensile_strength.png").stat().st_size > 0
    s = json.loads((tmp_path / "summary.json").read_text())
    pts = s["points"]
    assert [p["saturation_target"] for p in pts] == cfg.capillary.saturations
    for p in pts:
        # A free-standing wet sample fails in tension: a peak of axial tension, of the
        # order of Rumpf's estimate (same order: it assumes every bond at its contact
        # force and an isotropic bond network).
        assert p["tensile_strength_Pa"] > 0.0
        assert 0.1 < p["tensile_strength_Pa"] / p["rumpf_Pa"] < 3.0
        # The relaxed state holds the liquid it was given: Sr changes only with the
        # void volume (the relaxation from 10 kPa moves it by about 1 %).
        assert p["saturation_start"] == pytest.approx(p["saturation_target"], rel=0.05)
    # Less liquid, higher suction: the suction falls as Sr rises.
    assert pts[0]["suction_start_Pa"] > pts[-1]["suction_start_Pa"]
    t = read_table(tmp_path / "timeseries.csv")
    tens = np.char.startswith(t["stage"].astype(str), "tension_")
    err = np.abs(t["liquid_error_m3"][tens] / t["liquid_total_m3"][tens])
    assert np.max(err) < 1e-4  # the water-content drift between solves (20 steps)


def test_liquid_is_conserved_through_simple_shear_and_cell_flips(packing):
    """Bridges across the tilted cell's boundary and through flips (the cell re-mapped
    past half an edge of tilt) keep their liquid; the exchange sees the same pairs."""
    sim = _drained(packing)
    sim.set_liquid("bridge_volume", surface_tension=GAMMA, contact_angle=THETA)
    total = sim.liquid_balance().total
    # A fast shear (I = 0.05): this checks bookkeeping, not the quasi-static response.
    out = sim.simple_shear(0.7, 10e3, inertial_number=0.05)
    assert out["flips"][-1] >= 1
    bal = sim.liquid_balance()
    assert bal.total == total and abs(bal.error) <= 1e-12 * total
    assert sim.bridge_events().ruptured > 100
    # The analysis in the tilted cell finds the engine's bridges (each solved exactly at
    # its volume, 1e-9): their liquid is the balance's (no bridge is pending rupture at
    # the end of this deterministic run; a pending one holds liquid the analysis skips).
    st = sim.capillary_state()
    assert st.liquid_volume == pytest.approx(bal.bridges, rel=1e-6)


def test_merged_menisci_are_reported(packing):
    """At the default largest bridge (0.05 R_min^3, filling angles up to 28 deg) no
    menisci of this packing meet; with three times that (up to 38 deg) those of contacts
    closer than twice the filling angle do, which the mode reports (it still solves them
    as pendular bridges)."""
    sim = Simulation(packing, Material())
    r3 = float(np.min(sim.radii())) ** 3
    sim.set_liquid("bridge_volume", volume=2800 * 0.05 * r3, contact_angle=THETA)
    assert sim.capillary_state().n_merged_menisci == 0
    with pytest.warns(UserWarning, match="^n_merged_menisci = [1-9]"):
        sim.set_liquid(
            "bridge_volume",
            volume=2800 * 0.15 * r3,
            max_bridge_volume=0.15 * r3,
            contact_angle=THETA,
        )
