"""Figures fig04-fig12 from synthetic tidy tables: each is written, is a PNG, is not empty."""

import sys
import types

try:
    import pendular._core  # noqa: F401
except ImportError:
    sys.modules.setdefault("pendular._core", types.SimpleNamespace(__version__="0"))

import numpy as np
import pytest
from pendular import plots
from pendular import quantities as Q
from pendular.io.table import TimeSeries, read_table

PNG = b"\x89PNG\r\n\x1a\n"
GAMMA = 0.073


def hydraulic_table(anisotropy: float):
    """A plausible hydraulic-loading table: microstructure growing as suction drops, a
    deviatoric part proportional to ``anisotropy`` (0 for an isotropic packing)."""
    uc = np.array([1e3, 2e3, 4e3, 10e3, 40e3, 100e3])
    V = 1e-8
    sr = 0.05 * (1e3 / uc) ** 0.7
    ax = np.diag([-0.5, 1.0, -0.5])
    t = {
        "suction_Pa": uc,
        "saturation": sr,
        "volume_m3": np.full(uc.size, V),
        "surface_tension_N_per_m": np.full(uc.size, GAMMA),
    }
    for k, scale in [("vw", 1e-12), ("ssw", 3e-14), ("snw", 4e-9), ("gamma", 2e-9)]:
        m = scale * (1 + 10 * sr)
        aniso = 0 if k in ("vw", "snw") else anisotropy
        T = m[:, None, None] * (np.eye(3) + aniso * ax)
        t.update(Q.flatten_tensor(f"mu_{k}", T))
    t.update(
        Q.flatten_tensor("fabric", np.tile(np.eye(3) / 3 + anisotropy * ax / 3, (uc.size, 1, 1)))
    )
    Q.add_tensor_scalars(t)
    Q.add_capillary_contributions(t, GAMMA)
    t["p_cap_Pa"] = sum(t[f"p_cap_{k}_Pa"] for k in ("vw", "ssw", "snw", "gamma"))
    t["q_cap_Pa"] = sum(t[f"q_cap_{k}_Pa"] for k in ("vw", "ssw", "snw", "gamma"))
    t["p_cap_dem_Pa"] = t["p_cap_Pa"] * (1 + 1e-9)
    return t


def triaxial_table(uc):
    ea = np.linspace(0, 0.3, 40)
    t = {
        "axial_strain": ea,
        "suction_Pa": np.full(ea.size, uc),
        "q_Pa": 2e4 * ea / (0.02 + ea),
        "volumetric_strain": 0.01 * ea - 0.2 * ea**2,
        "p_cap_Pa": np.full(ea.size, -500.0),
        "q_cap_Pa": -100 * np.sin(10 * ea),
        "saturation": 0.03 + 0.005 * ea,
    }
    for name, amp in [("F", 0.1), ("ssw_m3", 0.12), ("snw_m2", 0.01), ("gamma_m2", 0.3)]:
        t[f"m_{name}"] = np.full(ea.size, 1.0 / 3 if name == "F" else 1e-9)
        t[f"t_{name}"] = t[f"m_{name}"] * amp * np.tanh(20 * ea)
    return t


def check_png(path):
    data = path.read_bytes()
    assert data[:8] == PNG
    assert len(data) > 20_000  # a drawn figure with axes, curves and labels, not a blank


@pytest.mark.parametrize(
    "name, make",
    [
        ("fig04", lambda: hydraulic_table(0.0)),
        ("fig05", lambda: hydraulic_table(0.0)),
        ("fig06", lambda: hydraulic_table(0.2)),
        ("fig07", lambda: hydraulic_table(0.2)),
        ("fig09", lambda: hydraulic_table(0.2)),
        ("fig10", lambda: hydraulic_table(0.2)),
    ],
)
def test_hydraulic_figures(tmp_path, name, make):
    out = plots.FIGURES[name](make(), tmp_path / f"{name}.png")
    check_png(out)


def test_fig05_computes_terms_from_a_table_read_back(tmp_path):
    t = hydraulic_table(0.0)
    for k in ("vw", "ssw", "snw", "gamma"):
        del t[f"p_cap_{k}_Pa"], t[f"q_cap_{k}_Pa"]
    del t["p_bishop_Pa"]
    ts = TimeSeries(tmp_path / "ts.csv")
    for i in range(len(t["suction_Pa"])):
        ts.append({k: v[i] for k, v in t.items()})
    ts.flush()
    check_png(plots.fig05(read_table(tmp_path / "ts.csv"), tmp_path / "fig05.png"))


def test_fig08_single_bridge(tmp_path):
    rows = {"uc_star": [], "d_star": [], "m_snw_m2": [], "t_snw_m2": [], "radius_ratio": []}
    for u in (2.0, 20.0, 200.0):
        d = np.linspace(0, 0.3 / u**0.3, 15)
        rows["uc_star"] += [u] * d.size
        rows["d_star"] += d.tolist()
        rows["m_snw_m2"] += [1e-8] * d.size
        rows["t_snw_m2"] += (1e-8 * (-0.5 + 3 * d)).tolist()
        rows["radius_ratio"] += [1.1] * d.size
    check_png(plots.fig08({k: np.array(v) for k, v in rows.items()}, tmp_path / "fig08.png"))


def test_fig09_with_per_bridge_data(tmp_path):
    rng = np.random.default_rng(0)
    uc = np.repeat([4e3, 40e3], 200)
    bridges = {
        "suction_Pa": uc,
        "m_snw_m2": np.full(uc.size, 1e-9),
        "t_snw_m2": rng.normal(0, 3e-10, uc.size),
    }
    check_png(plots.fig09(hydraulic_table(0.2), tmp_path / "fig09.png", bridges=bridges))


@pytest.mark.parametrize("name", ["fig11", "fig12"])
def test_triaxial_figures_dict_and_single_table(tmp_path, name):
    tables = {"$u_c$ = 4 kPa": triaxial_table(4e3), "$u_c$ = 40 kPa": triaxial_table(40e3)}
    check_png(plots.FIGURES[name](tables, tmp_path / f"{name}.png"))
    both = {
        k: np.concatenate([triaxial_table(4e3)[k], triaxial_table(40e3)[k]])
        for k in triaxial_table(4e3)
    }
    assert len(plots.split_by(both)) == 2
    check_png(plots.FIGURES[name](both, tmp_path / f"{name}_single.png"))


def test_missing_column_is_named(tmp_path):
    t = hydraulic_table(0.0)
    del t["m_ssw_m3"]
    with pytest.raises(ValueError, match="fig04: column 'm_ssw_m3' missing"):
        plots.fig04(t, tmp_path / "x.png")
    assert not (tmp_path / "x.png").exists()


def test_figure_inputs_use_registered_names():
    # The synthetic tables carry exactly the columns the figures read; all must be
    # registry names, or the drivers (whose tables are checked) could not feed them.
    for t in (hydraulic_table(0.2), triaxial_table(4e3)):
        Q.check_names(t)
