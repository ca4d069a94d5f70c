"""Tidy time-series table: format (plain CSV + sidecar JSON; v1 still read), exact
round trip, pandas with no options, refusals, resume truncation."""

import json
import sys
import types

try:
    import pendular._core  # noqa: F401
except ImportError:
    sys.modules.setdefault("pendular._core", types.SimpleNamespace(__version__="0"))

import numpy as np
import pytest
from pendular.io.table import (
    FORMAT,
    FORMAT_LINE,
    TimeSeries,
    read_table,
    sidecar_path,
    write_table,
)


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
    assert lines[0] == "step,time_s,stage,p_Pa,saturation,q_cap_Pa" and len(lines) == 6
    side = json.loads(sidecar_path(tmp_path / "ts.csv").read_text())
    assert side["format"] == FORMAT and side["meta"]["config_sha256"] == "ab12"
    assert side["meta"]["software"] == "pendular 0.1.0"
    assert side["columns"]["p_Pa"]["unit"] == "Pa" and side["columns"]["p_Pa"]["description"]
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
    with pytest.raises(ValueError, match="not a pendular time-series.*no sidecar f.meta.json"):
        read_table(tmp_path / "f.csv")
    (tmp_path / "f.meta.json").write_text('{"format": "something else"}')
    with pytest.raises(ValueError, match="f.meta.json: not a 'pendular-timeseries v2'"):
        read_table(tmp_path / "f.csv")
    (tmp_path / "f.meta.json").write_text('{"format": ')
    with pytest.raises(ValueError, match="f.meta.json:1: not JSON"):
        read_table(tmp_path / "f.csv")
    (tmp_path / "r.csv").write_text(FORMAT_LINE + "\nstep,p_Pa\n1,2\n3\n")
    with pytest.raises(ValueError, match="r.csv:4: data row 1 has 1 fields"):
        read_table(tmp_path / "r.csv")
    (tmp_path / "r2.csv").write_text("step,p_Pa\n1,2\n3,4,5\n")
    (tmp_path / "r2.meta.json").write_text(json.dumps({"format": FORMAT}))
    with pytest.raises(ValueError, match="r2.csv:3: data row 1 has 3 fields"):
        read_table(tmp_path / "r2.csv")


def test_v1_files_still_read(tmp_path):
    (tmp_path / "old.csv").write_text(
        FORMAT_LINE + "\n# software pendular 0.0.9\n# column p_Pa [Pa] mean stress\n"
        "step,stage,p_Pa\n0,iso,1.5\n10,wet,\n"
    )
    t = read_table(tmp_path / "old.csv")
    assert t.meta == {"software": "pendular 0.0.9"}
    assert t["step"].tolist() == [0, 10] and t["p_Pa"][0] == 1.5 and np.isnan(t["p_Pa"][1])
    ts = TimeSeries.open(tmp_path / "old.csv")
    ts.flush()  # a resumed v1 table is rewritten as v2 with the same content
    assert not (tmp_path / "old.csv").read_text().startswith("#")
    again = read_table(tmp_path / "old.csv")
    assert again.meta == t.meta and again["stage"].tolist() == ["iso", "wet"]


def test_pandas_reads_it_with_no_options(tmp_path):
    pd = pytest.importorskip("pandas")
    import pendular.io

    ts = make(tmp_path)
    plain = pd.read_csv(tmp_path / "ts.csv")
    assert list(plain.columns) == ts.columns and len(plain) == 5
    assert plain["step"].tolist() == [0, 10, 20, 30, 40]
    assert np.array_equal(plain["p_Pa"].to_numpy()[:4], ts.to_table()["p_Pa"][:4])
    df = pendular.io.read_table(tmp_path / "ts.csv")
    assert df.attrs["meta"]["config_sha256"] == "ab12" and df.attrs["units"]["p_Pa"] == "Pa"
    assert df["step"].dtype == np.int64 and df["stage"].tolist() == ["iso"] * 4 + ["wet"]
    assert np.array_equal(df["p_Pa"].to_numpy()[:4], ts.to_table()["p_Pa"][:4])
    assert np.isnan(df["q_cap_Pa"].to_numpy()[:4]).all()
    with pytest.raises(ValueError, match="no sidecar"):
        pendular.io.read_table(tmp_path / "ts.meta.json")


def test_parquet_copy(tmp_path):
    pytest.importorskip("pyarrow")
    import pendular.io

    make(tmp_path)
    out = pendular.io.write_parquet(tmp_path / "ts.csv")
    assert out == tmp_path / "ts.parquet"
    a = pendular.io.read_table(tmp_path / "ts.csv")
    b = pendular.io.read_table(out)
    assert list(a.columns) == list(b.columns)
    assert a.equals(b) and b.attrs["meta"]["config_sha256"] == "ab12"
