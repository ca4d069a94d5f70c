"""The API's conventions (README "API conventions"): units as values, bare angles in
radians, one source of defaults (the engine's), keyword-only physical arguments, typed
results, and the deprecated spellings that still work for one release."""

from __future__ import annotations

import inspect
import math
import warnings

import numpy as np
import pendular
import pytest
from pendular import Material, Packing, Simulation, _core, capillary
from pendular.config import SCHEMAS

D = _core.DEFAULTS
R1, R2, GAP = 1.25e-4, 1.5e-4, 2e-6


def test_engine_defaults_are_table_1():
    assert (D.kn_over_d, D.kt_over_kn, D.density) == (10e6, 0.21, 2500.0)
    assert D.friction_angle == math.radians(20.0)
    assert D.contact_angle == math.radians(10.0)
    assert (D.surface_tension, D.rule, D.overlap) == (0.073, "equilibrium", "zero")
    assert (D.damping, D.dt_safety, D.density_scaling) == (0.2, 0.3, 1.0)
    assert (D.axial_strain, D.lateral_stress, D.inertial_number) == (0.45, 10e3, 1e-3)


def test_config_defaults_come_from_the_engine():
    # The package's experiments (other tests add toy schemas to SCHEMAS).
    for name in ("isotropic_hydraulic", "critical_state", "wet_triaxial", "single_bridge"):
        schema = SCHEMAS[name]
        mat = schema.sections.get("material")
        if mat:
            assert mat["friction_angle"].default == D.friction_angle, name
            assert mat["damping"].default == D.damping, name
            assert mat["kn_over_d"].default == D.kn_over_d, name
        cap = schema.sections.get("capillary") or schema.sections.get("bridge")
        if cap:
            assert cap["contact_angle"].default == D.contact_angle, name
            assert cap["surface_tension"].default == D.surface_tension, name
            if "overlap" in cap:
                assert cap["overlap"].default == D.overlap, name
        eq = schema.sections.get("equilibrium")
        if eq:
            assert eq["dt_safety"].default == D.dt_safety, name


def test_python_signatures_leave_defaults_to_the_engine():
    """No physical default is written in a Python signature: None means the engine's."""
    for f in (
        capillary.solve,
        capillary.rupture_distance,
        capillary.profile,
        capillary.solve_volume,
        capillary.rupture_distance_volume,
        capillary.VolumeTable.__init__,
        capillary.VolumeTable.lookup,
        pendular.capillary_state,
        Simulation.set_suction,
        Simulation.compress_isotropic,
        Simulation.triaxial,
        Simulation.__init__,
        Material.__init__,
    ):
        for p in inspect.signature(f).parameters.values():
            if p.default is not inspect.Parameter.empty and isinstance(p.default, float):
                pytest.fail(f"{f.__qualname__}: {p.name} = {p.default} written in Python")


def test_default_contact_angle_is_ten_degrees_everywhere(tmp_path):
    a = capillary.solve(R1, R2, GAP, suction=4000.0)
    b = capillary.solve(R1, R2, GAP, suction=4000.0, contact_angle=np.radians(10))
    zero = capillary.solve(R1, R2, GAP, suction=4000.0, contact_angle=0.0)
    assert a.force == b.force and a.volume == b.volume
    assert zero.force != a.force  # the default is not perfect wetting
    pk = Packing.random(n=60, d_min=0.25e-3, d_max=0.30e-3, seed=2)
    assert pendular.capillary_state(pk, 4000.0).contact_angle == D.contact_angle
    sim = Simulation(pk, Material())
    sim.set_suction(4000.0, cache_dir=tmp_path)
    s = sim.capillary_settings
    assert s is not None and s.contact_angle == D.contact_angle
    assert (s.surface_tension, s.rule, s.overlap) == (0.073, "equilibrium", "zero")


def test_units_as_values_give_the_same_bits():
    ref = capillary.solve(R1, R2, GAP, suction=4000.0, contact_angle=np.radians(10))
    got = capillary.solve(
        "0.125 mm",
        "150 um",
        "2 um",
        suction="4 kPa",
        surface_tension="73 mN/m",
        contact_angle="10 deg",
    )
    for k in ("force", "volume", "delta1", "delta2", "area"):
        assert getattr(got, k) == getattr(ref, k), k
    d_ref = capillary.rupture_distance(R1, R2, suction=4000.0)
    assert capillary.rupture_distance(R1, R2, suction="4 kPa") == d_ref
    a = Material(friction_angle="20 deg", kn_over_d="10 MPa", density="2500 kg/m^3")
    assert a.friction_deg == 20.0 and a.kn_over_d == 10e6 and a.density == 2500.0
    assert a.friction_angle == math.radians(20.0)


@pytest.mark.parametrize(
    "call, name, text",
    [
        (lambda: capillary.solve(R1, R2, GAP, suction="4 kg"), "suction", "wrong unit"),
        (lambda: capillary.solve(R1, R2, GAP, suction="four"), "suction", "cannot read"),
        (lambda: capillary.solve(R1, R2, "2 Pa", suction=4e3), "distance", "wrong unit"),
        (lambda: Material(friction_angle=20), "friction_angle", '"20 deg"'),
        (lambda: Material(friction_angle="1.6 rad"), "friction_angle", "valid range"),
        (lambda: Material(density="1 m"), "density", "wrong unit"),
        (
            lambda: Packing.random(n=5, d_min="0.25 kPa", d_max=3e-4, seed=1),
            "d_min",
            "wrong unit",
        ),
    ],
)
def test_bad_units_name_the_argument(call, name, text):
    with pytest.raises(ValueError, match=name) as e:
        call()
    assert text in str(e.value)


def test_bare_angles_are_radians():
    deg = capillary.solve(R1, R2, GAP, suction=4e3, contact_angle="30 deg")
    rad = capillary.solve(R1, R2, GAP, suction=4e3, contact_angle=math.radians(30))
    assert deg.force == rad.force
    with pytest.raises(ValueError, match="contact_angle"):
        capillary.solve(R1, R2, GAP, suction=4e3, contact_angle=30)  # 30 rad: out of range


def test_old_positional_and_keyword_forms_warn_and_agree(tmp_path):
    new = capillary.solve(R1, R2, GAP, suction=4e3, surface_tension=0.073, contact_angle=0.2)
    with pytest.warns(DeprecationWarning, match="by keyword"):
        old = capillary.solve(R1, R2, GAP, 4e3, 0.073, 0.2)
    assert old.force == new.force
    with pytest.warns(DeprecationWarning, match="friction_angle"):
        m = Material(friction_deg=17.3)
    assert m.friction_deg == 17.3  # read exactly, not through radians
    pk = Packing.random(n=60, d_min=0.25e-3, d_max=0.30e-3, seed=2)
    with pytest.warns(DeprecationWarning, match="by keyword"):
        st_old = pendular.capillary_state(pk, 4e3, 0.073, 0.2, "contact")
    st_new = pendular.capillary_state(
        pk, 4e3, surface_tension=0.073, contact_angle=0.2, rule="contact"
    )
    assert st_old.saturation == st_new.saturation and st_old.rule == "contact"
    with pytest.raises(TypeError, match="not both"):
        Material(friction_deg=20.0, friction_angle=0.3)
    with pytest.warns(DeprecationWarning):
        old_m = Material(10e6, 0.21, 20.0, 2500.0)  # 0.1.0's positional form, in degrees
    assert old_m.friction_deg == 20.0 and old_m.density == 2500.0


def test_results_are_typed_and_old_keys_warn(tmp_path):
    pk = Packing.random(n=60, d_min=0.25e-3, d_max=0.30e-3, seed=4)
    sim = Simulation(pk, Material())
    seen = []
    rep = sim.compress_isotropic(
        "5 kPa", max_steps=400, check_every=200, callback=lambda p: seen.append(p) and None
    )
    assert isinstance(rep, _core.IsotropicReport) and rep.stress.shape == (3, 3)
    assert seen and isinstance(seen[0], _core.Progress) and seen[0].fraction is None
    assert seen[0].friction_angle == pytest.approx(math.radians(20.0), rel=1e-15)
    with pytest.warns(DeprecationWarning, match=r"\.stress"):
        assert np.array_equal(rep["stress_Pa"], rep.stress)
    with pytest.warns(DeprecationWarning):
        assert rep["compaction_friction_deg"] == math.degrees(rep.compaction_friction_angle)
    with pytest.raises(KeyError):
        rep["nope"]
    with pytest.raises(AttributeError):
        rep.steps = 3  # type: ignore[misc]
    sim.set_suction("4 kPa", contact_angle="10 deg", cache_dir=tmp_path)
    st = sim.capillary_state()
    assert isinstance(st, pendular.CapillaryState) and len(st.bridges) == st.n_bridges
    with pytest.warns(DeprecationWarning):
        assert np.array_equal(st.bridges["i"], st.bridges.i)
    settings = sim.capillary_settings
    assert isinstance(settings, _core.CapillarySettings)
    with pytest.warns(DeprecationWarning):
        assert settings["suction"] == 4000.0


def test_config_old_keys_warn_and_map(tmp_path):
    from pendular.config import load_config

    f = tmp_path / "old.toml"
    f.write_text(
        'experiment = "wet_triaxial"\n[capillary]\noverlap_as_touching = false\n'
        "[equilibrium]\ntimestep_safety = 0.25\nunbalanced_force = 2e-3\n"
        "stress_tolerance = 3e-3\n"
    )
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        cfg = load_config(f)
    assert sum(issubclass(x.category, DeprecationWarning) for x in w) == 4
    assert cfg.capillary.overlap == "geometric" and cfg.equilibrium.dt_safety == 0.25
    assert cfg.equilibrium.unbalanced_tol == 2e-3 and cfg.equilibrium.stress_tol == 3e-3
