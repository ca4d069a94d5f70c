"""Tidy time-series table: format, exact round trip, refusals, resume truncation."""

import sys
import types

try:
    import pendular._core  # noqa: F401
except ImportError:
    sys.modules.setdefault("pendular._core", types.SimpleNamespace(__version__="0"))

import numpy as np
import pytest
from pendular.io.table import FORMAT_LINE, TimeSeries, read_table, write_table


def make(tmp_path):
    ts = TimeSeries(tmp_path / "ts.csv", {"software": "pendular 0.1.0", "config_sha256": "ab12"})
    rng = np.random.default_rng(0)
    for k in range(4):
        ts.append(
            {
                "step": k * 10,
                "time_s": k * 1e-6,
                "stage": "iso",
                "p_Pa": rng.normal() * 1e4,
                "saturation": 0.1 / 3 * k,
            }
        )
    ts.append({"step": 40, "stage": "wet", "q_cap_Pa": -12.5})
    ts.flush()
    return ts


def test_header_and_exact_round_trip(tmp_path):
    ts = make(tmp_path)
    text = (tmp_path / "ts.csv").read_text()
    lines = text.splitlines()
    assert lines[0] == FORMAT_LINE
    assert "# software pendular 0.1.0" in lines and "# config_sha256 ab12" in lines
    assert any(l.startswith("# column p_Pa [Pa] ") for l in lines)
    t = read_table(tmp_path / "ts.csv")
    assert t.meta["config_sha256"] == "ab12"
    assert t["step"].dtype == np.int64 and t["step"].tolist() == [0, 10, 20, 30, 40]
    assert t["stage"].tolist() == ["iso"] * 4 + ["wet"]
    orig = ts.to_table()
    # %.17g round-trips a double exactly: compare bits, not with a tolerance.
    assert np.array_equal(t["p_Pa"][:4], orig["p_Pa"][:4])
    assert np.isnan(t["p_Pa"][4]) and np.isnan(t["q_cap_Pa"][:4]).all()
    assert t["q_cap_Pa"][4] == -12.5
    assert t.n_rows == 5


def test_refuses_unknown_columns_and_non_finite(tmp_path):
    ts = TimeSeries(tmp_path / "x.csv")
    with pytest.raises(ValueError, match="did you mean 'p_cap_Pa'"):
        ts.append({"p_cap_pa": 1.0})
    with pytest.raises(ValueError, match="p_Pa.*non-finite"):
        ts.append({"p_Pa": float("nan")})
    with pytest.raises(ValueError, match="comma"):
        ts.append({"stage": "a,b"})
    with pytest.raises(ValueError, match="one line"):
        ts.set_meta("note", "two\nlines")


def test_reopen_truncate_matches_uninterrupted(tmp_path):
    make(tmp_path)
    full = (tmp_path / "ts.csv").read_text()
    ts = TimeSeries.open(tmp_path / "ts.csv")
    assert len(ts) == 5
    ts.truncate(3)
    ts.append(
        {
            "step": 30,
            "time_s": 3e-6,
            "stage": "iso",
            "p_Pa": read_table(tmp_path / "ts.csv")["p_Pa"][3],
            "saturation": 0.1 / 3 * 3,
        }
    )
    ts.append({"step": 40, "stage": "wet", "q_cap_Pa": -12.5})
    ts.flush()
    assert (tmp_path / "ts.csv").read_text() == full


def test_truncate_drops_columns_only_later_rows_had(tmp_path):
    ts = make(tmp_path)
    ts.truncate(4)
    assert "q_cap_Pa" not in ts.columns
    with pytest.raises(ValueError, match="n_rows"):
        ts.truncate(9)


def test_write_table_whole(tmp_path):
    write_table(
        tmp_path / "w.csv",
        {"d_star": np.linspace(0, 1, 3), "uc_star": np.ones(3)},
        {"software": "x"},
    )
    t = read_table(tmp_path / "w.csv")
    assert t["d_star"].tolist() == [0, 0.5, 1] and t.meta["software"] == "x"
    with pytest.raises(ValueError, match="different lengths"):
        write_table(tmp_path / "bad.csv", {"d_star": [1, 2], "uc_star": [1]})


def test_rejects_foreign_and_ragged_files(tmp_path):
    (tmp_path / "f.csv").write_text("a,b\n1,2\n")
    with pytest.raises(ValueError, match="not a pendular time-series"):
        read_table(tmp_path / "f.csv")
    (tmp_path / "r.csv").write_text(FORMAT_LINE + "\nstep,p_Pa\n1,2\n3\n")
    with pytest.raises(ValueError, match="row 1 has 1 fields"):
        read_table(tmp_path / "r.csv")
