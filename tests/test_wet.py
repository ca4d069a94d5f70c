"""Python API of the wet engine: pendular.capillary_state, CapillaryState, and the
suction of a Simulation (contract names, arrays, identities, errors, files)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pendular
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pendular import Material, Packing, Simulation, capillary
from pendular import quantities as Q

D_MIN, D_MAX = 0.25e-3, 0.30e-3
THETA = np.radians(10)
REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def loose():
    """1000 Table 1 spheres, random, no overlaps: hundreds of distant bridges."""
    return Packing.random(n=1000, d_min=D_MIN, d_max=D_MAX, seed=3)


@pytest.fixture()
def cache(tmp_path_factory):
    return tmp_path_factory.getbasetemp() / "tables"


def test_contract_names_shapes_and_units(loose):
    st_ = pendular.capillary_state(
        loose, suction=4e3, surface_tension=0.073, contact_angle=THETA, rule="equilibrium"
    )
    assert isinstance(st_, pendular.CapillaryState)
    assert st_.n_bridges > 200 and st_.n_bridges == st_.n_contact_bridges + st_.n_distant_bridges
    for name in ("mu_vw", "mu_ssw", "mu_snw", "mu_gamma", "sigma_cap", "sigma_cap_dem", "fabric"):
        a = getattr(st_, name)
        assert a.shape == (3, 3) and a.dtype == np.float64, name
    assert st_.overlap == "zero" and st_.rule == "equilibrium" and st_.exact
    assert st_.sigma_cont is None and st_.sigma is None
    # Vw I (to rounding); Sr = Vw / V_void; liquid volume is the sum of the bridge volumes.
    assert np.allclose(
        st_.mu_vw, st_.liquid_volume * np.eye(3), rtol=0, atol=1e-14 * st_.liquid_volume
    )
    assert st_.saturation == pytest.approx(st_.liquid_volume / st_.void_volume, rel=1e-15)
    assert st_.liquid_volume == pytest.approx(st_.bridges.volume.sum(), rel=1e-12)
    assert st_.void_volume == pytest.approx(np.prod(loose.cell) - loose.solid_volume(), rel=1e-12)
    b = st_.bridges
    n = st_.n_bridges
    for k in (
        "i",
        "j",
        "gap",
        "distance",
        "delta1",
        "delta2",
        "volume",
        "force",
        "area",
        "wetted_area1",
        "wetted_area2",
        "contact_line1",
        "contact_line2",
        "nn11",
        "nn33",
        "neck_radius",
        "at_contact",
    ):
        assert getattr(b, k).shape == (n,), k
    assert b.shift.shape == (n, 3) and b.branch.shape == (n, 3)
    assert np.all(b.i < b.j) and np.all(b.force > 0) and np.all(b.gap > 0)
    # Branch vectors are the periodic images of the packing's centres.
    c = loose.centers
    lvec = c[b.j] + b.shift * loose.cell - c[b.i]
    assert np.allclose(lvec, b.branch, rtol=0, atol=1e-15)


def test_trace_and_full_tensor_identity_hundreds_of_bridges(loose):
    # No overlaps: bridge by bridge the microstructure sum equals F |l| e e, so the sample
    # tensors agree in full to the solver's precision (1e-8 relative; measured ~1e-11).
    for uc in (1e3, 2e3, 10e3):
        s = pendular.capillary_state(loose, uc, surface_tension=0.073, contact_angle=THETA)
        assert s.n_bridges > 200
        scale = abs(np.trace(s.sigma_cap_dem))
        assert abs(np.trace(s.sigma_cap) - np.trace(s.sigma_cap_dem)) < 1e-8 * scale
        assert np.max(np.abs(s.sigma_cap - s.sigma_cap_dem)) < 1e-8 * scale
        # The four contributions of Fig. 5 add up to sigma_cap (rounding only).
        total = sum(s.contributions.values())
        assert np.allclose(total, s.sigma_cap, rtol=0, atol=1e-12 * scale)
        assert s.p_bishop == pytest.approx(-uc * s.saturation)
        assert s.p_cap < 0


def test_row_uses_registered_names(loose):
    s = pendular.capillary_state(loose, 4e3, surface_tension=0.073, contact_angle=THETA)
    row = s.row()
    Q.check_names(row)
    for k in (
        "p_cap_Pa",
        "q_cap_Pa",
        "p_cap_dem_Pa",
        "m_ssw_m3",
        "t_snw_m2",
        "saturation",
        "p_bishop_Pa",
        "p_cap_vw_Pa",
        "p_cap_gamma_Pa",
        "liquid_volume_m3",
        "overlap_rule",
        "n_contact_bridges",
        "mu_ssw_yy_m3",
    ):
        assert k in row, k
    parts = sum(row[f"p_cap_{k}_Pa"] for k in ("vw", "ssw", "snw", "gamma"))
    assert parts == pytest.approx(row["p_cap_Pa"], rel=1e-12)
    assert row["overlap_rule"] == "zero"


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(suction=-1.0), "suction"),
        (dict(suction=float("nan")), "suction"),
        (dict(surface_tension=0.0), "surface_tension"),
        (dict(contact_angle=2.0), "contact_angle"),
        (dict(rule="touching"), "rule"),
        (dict(overlap="none"), "overlap"),
    ],
)
def test_bad_input_names_the_parameter(loose, kwargs, name):
    args = dict(suction=4e3, surface_tension=0.073, contact_angle=THETA, rule="equilibrium")
    args.update(kwargs)
    with pytest.raises(ValueError, match=name):
        pendular.capillary_state(loose, **args)
    sim = Simulation(Packing.random(n=20, d_min=D_MIN, d_max=D_MAX, seed=1), Material())
    with pytest.raises(ValueError, match=name):
        sim.set_suction(**args)


def test_rules_and_overlap_conventions():
    # Inflate radii of a loose packing: many overlaps, i.e. contact bridges.
    pk = Packing.random(n=400, d_min=D_MIN, d_max=D_MAX, seed=4)
    pk = Packing.from_arrays(pk.centers, pk.radii * 1.12, pk.cell, overlap_tolerance=0.5)
    eq = pendular.capillary_state(
        pk, 10e3, surface_tension=0.073, contact_angle=THETA, rule="equilibrium"
    )
    co = pendular.capillary_state(
        pk, 10e3, surface_tension=0.073, contact_angle=THETA, rule="contact"
    )
    geo = pendular.capillary_state(
        pk,
        10e3,
        surface_tension=0.073,
        contact_angle=THETA,
        rule="equilibrium",
        overlap="geometric",
    )
    assert co.n_bridges == co.n_contact_bridges == eq.n_contact_bridges == eq.n_contacts > 0
    assert eq.n_distant_bridges > 0 and co.n_distant_bridges == 0
    assert np.all(co.bridges.distance == 0.0) and np.all(co.bridges.gap <= 0)
    assert geo.overlap == "geometric" and np.all(geo.bridges.distance[geo.bridges.at_contact] < 0)
    # Lenses counted in the void volume.
    assert eq.overlap_volume > 0
    assert eq.void_volume == pytest.approx(
        eq.volume - eq.solid_volume + eq.overlap_volume, rel=1e-14
    )
    # 'zero': contact bridges enter sigma_cap with R1+R2 but sigma_cap_dem with |l|.
    res = abs(np.trace(eq.sigma_cap) - np.trace(eq.sigma_cap_dem)) / abs(np.trace(eq.sigma_cap_dem))
    assert 0 < res <= eq.max_overlap_ratio


def test_table_option_agrees_with_exact(loose, cache):
    a = pendular.capillary_state(loose, 4e3, surface_tension=0.073, contact_angle=THETA)
    b = pendular.capillary_state(
        loose, 4e3, surface_tension=0.073, contact_angle=THETA, exact=False, cache_dir=cache
    )
    assert not b.exact and a.n_bridges == b.n_bridges
    # Table force and volume within 5e-4 relative (measured at build).
    assert b.saturation == pytest.approx(a.saturation, rel=5e-4)
    assert np.allclose(
        b.sigma_cap_dem, a.sigma_cap_dem, rtol=0, atol=5e-4 * np.abs(a.sigma_cap_dem).max()
    )


@settings(max_examples=5, deadline=None)
@given(seed=st.integers(0, 10_000), shift=st.tuples(*[st.floats(-1, 1)] * 3))
def test_invariant_under_periodic_shift_and_reordering(seed, shift):
    pk = Packing.random(n=300, d_min=D_MIN, d_max=D_MAX, seed=seed)
    a = pendular.capillary_state(pk, 2e3, surface_tension=0.073, contact_angle=THETA)
    perm = np.random.default_rng(seed).permutation(len(pk))
    pk2 = Packing.from_arrays(pk.centers[perm] + np.array(shift) * pk.cell, pk.radii[perm], pk.cell)
    b = pendular.capillary_state(pk2, 2e3, surface_tension=0.073, contact_angle=THETA)
    assert a.n_bridges == b.n_bridges
    # Each solve stops within its distance tolerance; shifted centres round distances
    # differently, so agreement is to solver precision (1e-9), not to the last bit.
    assert b.saturation == pytest.approx(a.saturation, rel=1e-9)
    for k in ("sigma_cap", "sigma_cap_dem", "mu_ssw", "mu_snw", "mu_gamma"):
        x, y = getattr(a, k), getattr(b, k)
        assert np.allclose(x, y, rtol=0, atol=1e-9 * np.abs(x).max()), k


def test_simulation_suction_api(cache, tmp_path):
    pk = Packing.random(n=300, d_min=D_MIN, d_max=D_MAX, seed=5)
    sim = Simulation(pk, Material())
    assert sim.capillary_settings is None
    with pytest.raises(ValueError, match="part"):
        sim.stress(part="capillary")
    with pytest.raises(ValueError, match="suction"):
        sim.capillary_state()
    sim.set_suction(
        4e3, surface_tension=0.073, contact_angle=THETA, rule="equilibrium", cache_dir=cache
    )
    cs = sim.capillary_settings
    assert cs.rule == "equilibrium" and cs.overlap == "zero" and cs.suction == 4e3
    assert cs.table_force_error < 5e-4 and cs.max_rupture_distance > 0
    assert "capillary" in sim.part_names()
    static = pendular.capillary_state(pk, 4e3, surface_tension=0.073, contact_angle=THETA)
    assert cs.n_bridges == static.n_bridges
    cap = sim.stress(part="capillary")
    assert np.allclose(cap, static.sigma_cap_dem, rtol=0, atol=1e-3 * np.abs(cap).max())
    assert np.allclose(sim.stress(), sim.stress("contact") + cap, rtol=0, atol=1e-12)
    s = sim.capillary_state()
    assert s.n_bridges == static.n_bridges and s.sigma_cont.shape == (3, 3)
    assert np.allclose(s.sigma, s.sigma_cont + s.sigma_cap_dem)
    sim.run(100)
    # Wet state files: the capillary law comes back (table from the cache or rebuilt).
    sim.set_suction(10e3, contact_angle=THETA, rule="contact")
    p = tmp_path / "wet.state"
    sim.save(p)
    back = Simulation.load(p)
    assert back.capillary_settings.rule == "contact"
    sim.run(20)
    back.run(20)
    assert np.array_equal(sim.positions(), back.positions())
    assert sim.remove_suction() and not sim.remove_suction()
    assert sim.capillary_settings is None


def test_reference_point_yade_table1_packing():
    """Sr and p_cap on the 1000-sphere Table 1 packing made by YADE (branch peers,
    e = 0.624, 10 kPa) against the issue's YADE 2023.02a reference (e = 0.6165: another
    packing, so a few per cent apart; measured 1-3 %, bound 6 %)."""
    path = REPO / "benchmarks" / "packings" / "table1_N1000.csv"
    if not path.exists():
        pytest.skip(f"{path} not in this checkout (branch peers)")
    pk = Packing.load(path)
    ref = {1e3: 0.208, 2e3: 0.101, 4e3: 0.041, 10e3: 0.0099, 40e3: 0.0009}
    for uc, sr in ref.items():
        s = pendular.capillary_state(pk, uc, surface_tension=0.073, contact_angle=THETA)
        tol = 0.06 if uc < 40e3 else 0.12  # 0.0009 is given to one digit
        assert s.saturation == pytest.approx(sr, rel=tol), uc
        assert -1.0e3 <= s.p_cap <= -0.92e3, (uc, s.p_cap)


def test_capillary_state_command(tmp_path, capsys):
    from pendular import cli
    from pendular.io.table import read_table

    pk = Packing.random(n=200, d_min=D_MIN, d_max=D_MAX, seed=6)
    f = tmp_path / "pk.csv"
    pk.save(f)
    out = tmp_path / "state.csv"
    rc = cli.main(
        [
            "capillary-state",
            str(f),
            "--suction",
            "2000",
            "20000",
            "--theta-deg",
            "10",
            "--out",
            str(out),
        ]
    )
    assert rc == 0 and "Sr =" in capsys.readouterr().out
    t = read_table(out)
    ref = pendular.capillary_state(pk, 2000.0, surface_tension=0.073, contact_angle=THETA)
    assert t["saturation"][0] == ref.saturation and list(t["overlap_rule"]) == ["zero", "zero"]
    assert t["saturation"][1] < t["saturation"][0]
    assert cli.main(["capillary-state", str(f), "--suction", "-1"]) == 2
    assert "suction" in capsys.readouterr().err


def _three_spheres(alpha):
    """Sphere 0 touched by spheres 1 and 2 whose axes make the angle alpha [rad]."""
    r, big = 1e-4, 2e-3
    c = np.full(3, big / 2)
    centers = np.array(
        [
            c,
            c + 2 * r * np.array([1.0, 0, 0]),
            c + 2 * r * np.array([np.cos(alpha), np.sin(alpha), 0]),
        ]
    )
    return pendular.Packing.from_arrays(centers, np.full(3, r), np.full(3, big))


def test_merged_menisci_when_caps_meet_on_a_shared_sphere():
    """Two contact bridges on one sphere: their caps (half-angle delta each, from the
    solver at d = 0) meet when the angle between the axes is below 2 delta. At 1 kPa,
    delta = 0.676 rad for equal 0.1 mm spheres (theta = 10 deg): 70 deg < 2 delta, 100 deg > it."""
    delta = capillary.solve(
        1e-4, 1e-4, 0.0, suction=1e3, surface_tension=0.073, contact_angle=np.radians(10)
    ).delta1
    for deg, merged in ((70, 1), (100, 0), (180, 0)):
        assert (np.radians(deg) < 2 * delta) == bool(merged)
        st = pendular.capillary_state(
            _three_spheres(np.radians(deg)), suction=1e3, contact_angle=np.radians(10)
        )
        assert st.n_bridges == 2 and st.n_merged_menisci == merged, deg


def test_merged_menisci_count_matches_a_pair_loop():
    pk = pendular.Packing.random(n=150, d_min=0.25e-3, d_max=0.30e-3, seed=4)
    sim = pendular.Simulation(pk, pendular.Material())
    sim.compress_isotropic(stress=10e3)
    st = pendular.capillary_state(sim.packing(), suction=1e3, contact_angle=np.radians(10))
    b = st.bridges
    ends = []  # (sphere, unit axis, cap half-angle) for both ends of every bridge
    for k in range(len(b.i)):
        e = np.asarray(b.branch[k]) / np.linalg.norm(b.branch[k])
        ends.append((int(b.i[k]), e, b.delta1[k]))
        ends.append((int(b.j[k]), -e, b.delta2[k]))
    count = sum(
        1
        for x in range(len(ends))
        for y in range(x + 1, len(ends))
        if ends[x][0] == ends[y][0]
        and np.arccos(np.clip(ends[x][1] @ ends[y][1], -1, 1)) < ends[x][2] + ends[y][2]
    )
    assert count > 0  # 1 kPa is near the funicular limit: some caps meet
    assert st.n_merged_menisci == count
