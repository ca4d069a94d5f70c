"""Registry of recorded quantities and the derived scalars."""

import sys
import types

try:
    import pendular._core  # noqa: F401
except ImportError:
    sys.modules.setdefault("pendular._core", types.SimpleNamespace(__version__="0"))

import numpy as np
import pytest
from pendular import quantities as Q


def test_brief_names_are_registered_with_units():
    for name, unit in [
        ("axial_strain", ""),
        ("volumetric_strain", ""),
        ("void_ratio", ""),
        ("coordination", ""),
        ("saturation", ""),
        ("suction_Pa", "Pa"),
        ("p_Pa", "Pa"),
        ("q_Pa", "Pa"),
        ("p_cap_Pa", "Pa"),
        ("q_cap_Pa", "Pa"),
        ("p_cont_Pa", "Pa"),
        ("sigma_xx_Pa", "Pa"),
        ("sigma_zz_Pa", "Pa"),
        ("m_vw_m3", "m^3"),
        ("t_vw_m3", "m^3"),
        ("m_ssw_m3", "m^3"),
        ("m_snw_m2", "m^2"),
        ("m_gamma_m2", "m^2"),
        ("m_F", ""),
        ("t_F", ""),
        ("n_bridges", ""),
        ("liquid_volume_m3", "m^3"),
        ("time_s", "s"),
        ("step", ""),
    ]:
        assert Q.lookup(name).unit == unit


def test_unknown_name_suggests():
    with pytest.raises(ValueError, match="did you mean 'p_cap_Pa'"):
        Q.lookup("p_cap_pa")


def test_flatten_round_trip_and_scalars():
    rng = np.random.default_rng(3)
    T = rng.normal(size=(5, 3, 3))
    cols = Q.flatten_tensor("sigma_cap", T)
    assert list(cols) == Q.tensor_columns("sigma_cap")
    assert cols["sigma_cap_xy_Pa"][2] == T[2, 0, 1]
    np.testing.assert_array_equal(Q.unflatten_tensor(cols, "sigma_cap"), T)
    Q.add_tensor_scalars(cols)
    np.testing.assert_allclose(cols["p_cap_Pa"], np.trace(T, axis1=1, axis2=2) / 3, rtol=1e-14)
    np.testing.assert_allclose(
        cols["q_cap_Pa"], T[:, 1, 1] - (T[:, 0, 0] + T[:, 2, 2]) / 2, rtol=1e-14
    )
    one = Q.flatten_tensor("fabric", np.diag([0.3, 0.4, 0.3]))
    Q.add_tensor_scalars(one)
    assert one["m_F"] == pytest.approx(1 / 3) and one["t_F"] == pytest.approx(0.1)


def test_flatten_refuses_nan_and_bad_shape():
    with pytest.raises(ValueError, match="non-finite"):
        Q.flatten_tensor("sigma", np.full((3, 3), np.nan))
    with pytest.raises(ValueError, match="shape"):
        Q.flatten_tensor("sigma", np.zeros((3, 2)))
    with pytest.raises(ValueError, match="did you mean 'sigma_cap'"):
        Q.tensor_columns("sigma_cpa")


def test_deviatoric_norm_equals_t_for_axisymmetric_tensors():
    R = np.diag([2.0, 5.0, 2.0])
    assert Q.deviatoric_norm(R) == pytest.approx(Q.deviatoric_scalar(R))  # both 3
    assert Q.deviatoric_norm(-R) == pytest.approx(-3.0)
    # Not axisymmetric: the norm exceeds |t| (here t = 0 but the deviator is not zero).
    A = np.diag([1.0, 2.0, 3.0])
    assert Q.deviatoric_scalar(A) == 0 and Q.deviatoric_norm(A) > 1


def test_capillary_contributions_sum_to_sigma_cap():
    rng = np.random.default_rng(7)
    n = 4
    uc, gamma, V = rng.uniform(1e3, 1e5, n), 0.073, rng.uniform(1e-9, 2e-9, n)
    mu = {
        k: rng.normal(size=(n, 3, 3)) * s
        for k, s in [("vw", 1e-12), ("ssw", 1e-12), ("snw", 1e-8), ("gamma", 1e-8)]
    }
    terms = Q.capillary_contributions(uc, gamma, V, mu)
    total = sum(terms.values())
    row = {"suction_Pa": uc, "volume_m3": V, "saturation": np.full(n, 0.01)}
    for k, T in mu.items():
        row.update(Q.flatten_tensor(f"mu_{k}", T))
    row.update(Q.flatten_tensor("sigma_cap", total))
    Q.add_tensor_scalars(row)
    Q.add_capillary_contributions(row, gamma)
    # Linearity of m and t: the four terms add up to p_cap and q_cap to rounding (1e-12).
    for s in ("p", "q"):
        parts = sum(row[f"{s}_cap_{k}_Pa"] for k in ("vw", "ssw", "snw", "gamma"))
        np.testing.assert_allclose(parts, row[f"{s}_cap_Pa"], rtol=1e-12)
    np.testing.assert_allclose(row["p_bishop_Pa"], -uc * 0.01)
    assert np.all(row["p_cap_vw_Pa"] == -uc / V * row["m_vw_m3"])


def test_trace_identity_residual():
    t = {"p_cap_Pa": np.array([-100.0, 0.0, -50.0]), "p_cap_dem_Pa": np.array([-101.0, 0.0, -50.0])}
    np.testing.assert_allclose(Q.trace_identity_residual(t), [1 / 101, 0, 0])


def test_register_conflict():
    Q.register(Q.Quantity("test_custom_m", "m", "a test length"))
    Q.register(Q.Quantity("test_custom_m", "m", "a test length"))  # same: fine
    with pytest.raises(ValueError, match="already registered"):
        Q.register(Q.Quantity("test_custom_m", "Pa", "other"))


def test_make_row_builds_a_complete_checked_row():
    V, uc, gamma = 2e-9, 4e3, 0.073
    tensors = {
        "sigma": np.diag([10e3, 12e3, 10e3]),
        "sigma_cont": np.diag([10.5e3, 12.6e3, 10.5e3]),
        "mu_vw": 1e-12 * np.eye(3),
        "mu_ssw": np.diag([1e-14, 2e-14, 1e-14]),
        "mu_snw": 1e-8 * np.eye(3),
        "mu_gamma": np.diag([1e-9, 3e-9, 1e-9]),
        "fabric": np.diag([0.3, 0.4, 0.3]),
    }
    row = Q.make_row(
        {"step": 7, "suction_Pa": uc, "volume_m3": V, "saturation": 0.01},
        tensors,
        surface_tension=gamma,
    )
    assert row["q_Pa"] == pytest.approx(2e3) and row["t_F"] == pytest.approx(0.1)
    assert row["q_cont_Pa"] / row["p_cont_Pa"] == pytest.approx(row["stress_ratio_cont"])
    assert row["q_cap_ssw_Pa"] == pytest.approx(-uc / V * 1e-14)
    assert row["p_cap_gamma_Pa"] == pytest.approx(-gamma / V * 5e-9 / 3)
    assert row["p_bishop_Pa"] == pytest.approx(-40.0)
    with pytest.raises(ValueError, match="did you mean 'suction_Pa'"):
        Q.make_row({"suction_pa": 1.0})


def test_from_engine_record():
    n = 3
    rec = {
        "step": np.arange(n),
        "time_s": np.linspace(0, 1e-3, n),
        "axial_strain": np.zeros(n),
        "stress_Pa": np.tile(np.diag([10e3, 15e3, 10e3]), (n, 1, 1)),
        "fabric": np.tile(np.eye(3) / 3, (n, 1, 1)),
        "cell_m": np.ones((n, 3)) * 2e-3,
        "interrupted": False,
    }
    cols = Q.from_engine_record(rec)
    assert cols["q_Pa"].tolist() == [5e3] * 3 and cols["cell_y_m"].tolist() == [2e-3] * 3
    assert "interrupted" not in cols
    Q.check_names(cols)
    with pytest.raises(ValueError, match="'new_output'"):
        Q.from_engine_record({**rec, "new_output": np.zeros(n)})


def test_bridge_mu_snw_trace_and_axis():
    sm, n11, n33 = np.array([3.0, 5.0]), np.array([1.2, 2.0]), np.array([0.6, 1.0])
    Ty = Q.bridge_mu_snw(sm, n11, n33, [[0, 1, 0], [0, 2, 0]])
    np.testing.assert_allclose(np.trace(Ty, axis1=1, axis2=2), 2 * sm, rtol=1e-15)
    np.testing.assert_allclose(Q.deviatoric_scalar(Ty), n11 - n33, rtol=1e-15)
    # Rotating the axis rotates the tensor: R T(e) R^T = T(R e).
    rng = np.random.default_rng(2)
    e = rng.normal(size=3)
    Rm, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    np.testing.assert_allclose(
        Rm @ Q.bridge_mu_snw(3.0, 1.2, 0.6, e) @ Rm.T,
        Q.bridge_mu_snw(3.0, 1.2, 0.6, Rm @ e),
        atol=1e-14,
    )
