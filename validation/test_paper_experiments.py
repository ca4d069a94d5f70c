"""The paper's experiments at full size, against its numbers (opt-in: --run-validation).

Tolerances are wide on purpose and each says why: the paper does not give its sample
size, strain rate or damping, our sample (1000 spheres) is small, and several of its
numbers are read from the text of a figure caption (11 %, Sr ranges).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from pendular import config as C
from pendular.experiments.runner import Runner, get_experiment
from pendular.io.table import read_table

pytestmark = pytest.mark.validation
ROOT = Path(__file__).resolve().parent.parent


def _run(name: str, runs_dir: Path) -> Path:
    """Run (or resume, or reuse when finished) the full experiment into runs/<name>."""
    cfg = C.load_config(ROOT / "experiments" / f"{name}.toml")
    out = runs_dir / name
    Runner(get_experiment(cfg.experiment)(cfg), out, resume=True, quiet=False).run()
    return out


def _eq(t, stage):
    m = (t["stage"] == stage) & (t["equilibrium"] == 1)
    return {k: np.asarray(v)[m] for k, v in t.items()}


def _trace_identity(t):
    a, b = t["p_cap_Pa"], t["p_cap_dem_Pa"]
    assert np.all(np.abs(a - b) <= (t["max_overlap_ratio"] + 1e-6) * np.abs(b))


def test_single_bridge(runs_dir):
    out = _run("single_bridge", runs_dir)
    s = json.loads((out / "summary.json").read_text())
    # Fig. 8: a single meniscus is deviatoric; it becomes more negative toward rupture
    # at every suction (the meniscus flattens as the spheres separate).
    for c in s["curves"]:
        assert c["t_over_m_rupture"] < c["t_over_m_contact"]
        assert max(abs(c["t_over_m_min"]), abs(c["t_over_m_max"])) > 0.05


def test_isotropic_hydraulic(runs_dir):
    out = _run("isotropic_hydraulic", runs_dir)
    t = read_table(out / "timeseries.csv")
    prep, wet = _eq(t, "prepare"), _eq(t, "hydraulic")
    # e = 0.61 (Table 1): the compaction stops at the first state at or below it.
    assert 0.60 < prep["void_ratio"][-1] <= 0.61
    # Total stress at 10 kPa on every axis (the equilibrium tolerance, 1e-3, doubled).
    for a in ("xx", "yy", "zz"):
        np.testing.assert_allclose(wet[f"sigma_{a}_Pa"], 10e3, rtol=2e-3)
    # Sr vs the YADE reference for a 1000-sphere packing: 30 %, since the packings
    # differ (ours e = 0.6095 vs 0.6165, another random draw) and Sr at low suction is
    # set by the few widest gaps that still hold a bridge.
    ref = {1e3: 0.208, 2e3: 0.101, 4e3: 0.041, 10e3: 0.0099, 40e3: 0.0009}
    for uc, sr in ref.items():
        k = np.flatnonzero(wet["suction_Pa"] == uc)
        assert k.size == 1, f"suction {uc} Pa not in the run"
        assert wet["saturation"][k[0]] == pytest.approx(sr, rel=0.3)
    # p_cap: the trace identity with the DEM stress (to the largest overlap ratio, the
    # d = 0 convention's effect, plus 1e-6 for the solver), more negative than Bishop's
    # -uc Sr (Fig. 5(b)), and in the reference's band [-1.0, -0.94] kPa widened by 15 %
    # for the packing difference.
    _trace_identity(wet)
    assert np.all(wet["p_cap_Pa"] < -wet["suction_Pa"] * wet["saturation"])
    sel = np.isin(wet["suction_Pa"], list(ref))
    assert np.all((wet["p_cap_Pa"][sel] > -1.15e3) & (wet["p_cap_Pa"][sel] < -0.8e3))


def test_critical_state(runs_dir):
    out = _run("critical_state", runs_dir)
    t = read_table(out / "timeseries.csv")
    tri = t["stage"] == "triaxial"
    assert t["axial_strain"][tri][-1] >= 0.45
    wet = _eq(t, "hydraulic")
    k = int(np.flatnonzero(wet["suction_Pa"] == 40e3)[0])
    ssw = wet["t_ssw_m3"][k] / wet["m_ssw_m3"][k]
    fab = wet["t_F"][k] / wet["m_F"][k]
    # Fig. 7: within 11 % at 40 kPa in the paper; 25 % here for a 1000-sphere fabric
    # (t_F fluctuates by ~10 % along the critical state of such a sample).
    assert abs(ssw - fab) / abs(fab) < 0.25
    # Sr ~ 0.063 % at 40 kPa: within a factor 2 (a sheared, looser packing than the
    # paper's, unknown size).
    assert 0.063e-2 / 2 < wet["saturation"][k] < 2 * 0.063e-2
    # Fig. 10: q_cap non-zero and negative (Eq. 47) at every suction; Fig. 9(b): mu_Snw
    # nearly spherical at the sample scale (|t/m| < 0.05, against ~0.1-0.3 per bridge).
    assert np.all(wet["q_cap_Pa"] < 0)
    assert np.all(np.abs(wet["t_snw_m2"] / wet["m_snw_m2"]) < 0.05)
    _trace_identity(wet)


def test_wet_triaxial(runs_dir):
    out = _run("wet_triaxial", runs_dir)
    s = json.loads((out / "summary.json").read_text())
    # Sr ranges: the paper's [2.8, 3.6] % at 4 kPa and [0.06, 0.09] % at 40 kPa; ours
    # must overlap each widened by a factor 1.5 on both ends (packing differences).
    for key, (lo, hi) in {"4000": (0.028, 0.036), "40000": (0.0006, 0.0009)}.items():
        r = s[key]
        assert r["saturation_max"] > lo / 1.5 and r["saturation_min"] < hi * 1.5, r
        # Lateral total stress held at 10 kPa along the path, past the servo's start-up
        # transient (first 1 % of strain): 3 %.
        assert r["lateral_stress_max_rel_error_after_1pct"] < 0.03
        # Deviatoric capillary stress arises along the path (Fig. 11(b)).
        assert max(abs(r["q_cap_min_Pa"]), abs(r["q_cap_max_Pa"])) > 0.01 * abs(r["p_cap_min_Pa"])
    # Similar stress paths (Fig. 11(a)): peak q within 20 % of each other.
    assert s["4000"]["q_peak_Pa"] == pytest.approx(s["40000"]["q_peak_Pa"], rel=0.2)
