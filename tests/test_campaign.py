"""Campaigns (pendular.campaign): expansion and checks of campaign files, the shipped
retention campaign on a 2-worker LocalCluster, failed runs, a campaign killed and
resumed, a worker killed mid-run, the SLURM cluster spec, the command line."""

from __future__ import annotations

import concurrent.futures as cf
import json
import math
import multiprocessing
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pendular.campaign as pc
import pytest
from pandas.testing import assert_frame_equal
from pendular import cli
from pendular import config as C
from pendular.campaign.results import MACHINERY, flatten_summary
from pendular.io.table import read_table

ROOT = Path(__file__).resolve().parent.parent
BASE = ROOT / "experiments" / "isotropic_hydraulic.toml"
RETENTION = ROOT / "campaigns" / "retention.toml"


def _spec(**kw) -> dict:
    return {"base": str(BASE), "quick": True, **kw}


def _results(table: pd.DataFrame) -> pd.DataFrame:
    """The summary without the columns that say how a run went (wall time, attempts)."""
    return table.drop(columns=list(MACHINERY)).sort_values("run").reset_index(drop=True)


# ----------------------------------------------------------------- expansion, checks
def test_grid_zip_runs_and_repeats_expand_to_their_product():
    camp = pc.parse_campaign(
        _spec(
            repeats=2,
            grid={
                "capillary": {"contact_angle": ["0 deg", "10 deg"]},
                "loading.stress": [1e4, 2e4],
            },
            zip={"packing.n": [100, 120], "material.damping": [0.1, 0.2]},
            runs=[{"material.kt_over_kn": 0.2}, {"material.kt_over_kn": 0.3}],
        )
    )
    assert len(camp.runs) == 2 * 2 * 2 * 2 * 2
    assert camp.varied == [
        "capillary.contact_angle",
        "loading.stress",
        "packing.n",
        "material.damping",
        "material.kt_over_kn",
        "packing.seed",
    ]
    assert camp.columns[:3] == ["capillary.contact_angle_rad", "loading.stress_Pa", "packing.n"]
    combos = {tuple(r.parameters.values()) for r in camp.runs}
    assert len(combos) == len(camp.runs)
    for r in camp.runs:
        p = r.parameters
        assert p["capillary.contact_angle"] in (0.0, math.radians(10))  # SI: rad
        assert p["packing.seed"] in (1, 2)
        # zip: taken together
        assert (p["packing.n"], p["material.damping"]) in ((100, 0.1), (120, 0.2))
        # the folder name is the resolved config's hash, as load_config computes it
        cfg = C.load_config(BASE, quick=True, overrides=r.overrides)
        assert r.config_sha256 == cfg.sha256 and r.run_id == cfg.sha256[:12]
        assert cfg.values["packing"]["n"] == p["packing.n"]


def test_explicit_seeds_and_a_key_varied_by_runs_only_in_some():
    camp = pc.parse_campaign(
        _spec(seeds=[7, 9], runs=[{"material.damping": 0.1}, {"loading.stress": "20 kPa"}])
    )
    assert sorted({r.parameters["packing.seed"] for r in camp.runs}) == [7, 9]
    # every run carries every varied key, at the base's value where its entry omits it
    for r in camp.runs:
        assert set(r.parameters) == {"material.damping", "loading.stress", "packing.seed"}
    stresses = sorted({r.parameters["loading.stress"] for r in camp.runs})
    assert stresses == [10e3, 20e3]


@pytest.mark.parametrize(
    "spec, message",
    [
        (_spec(grid={"capillary.contact_angel": ["0 deg"]}), "did you mean 'contact_angle'"),
        (_spec(grid={"capillary.contact_angle": ["10 kPa"]}), "wrong unit"),
        (_spec(grid={"capillary.contact_angle": [20]}), 'write "20 deg"'),
        (_spec(grid={"capilary.contact_angle": ["0 deg"]}), "did you mean 'capillary'"),
        (_spec(grid={"loading.stress": "10 kPa"}), "non-empty list"),
        (_spec(zip={"packing.n": [100, 200], "packing.seed": [1]}), "one length"),
        (
            _spec(grid={"packing.n": [100]}, zip={"packing.n": [200]}),
            "already varied in [grid]",
        ),
        (_spec(grid={"packing.seed": [1, 2]}, repeats=2), "already varied"),
        (_spec(repeats=0), "integer >= 1"),
        (_spec(seeds=[1, 1]), "distinct"),
        (_spec(repeats=3, seeds=[1, 2]), "give one of them"),
        (_spec(runs=[{"packing.n": 100}, {"packing.n": 100}]), "same configuration"),
        (_spec(grid={"packing.d_min": ["0.4 mm"]}), "exceeds d_max"),
        ({"base": "nowhere.toml"}, "cannot read"),
        (_spec(repeat=3), "did you mean 'repeats'"),
    ],
)
def test_bad_campaigns_are_refused_with_the_config_messages(spec, message):
    with pytest.raises(C.ConfigError) as err:
        pc.parse_campaign(spec)
    assert message in str(err.value)


def test_a_typo_in_run_37_stops_the_campaign_before_anything_runs(tmp_path):
    runs = "".join(f"[[runs]]\npacking.n = {100 + k}\n" for k in range(36))
    runs += '[[runs]]\npacking.n = 200\ncapillary.contact_angel = "5 deg"\n'
    f = tmp_path / "c.toml"
    f.write_text(f'base = "{BASE}"\nquick = true\n{runs}')
    with pytest.raises(C.ConfigError) as err:
        pc.load_campaign(f)
    msg = str(err.value)
    assert str(f) in msg and "run 37 of 37" in msg and "did you mean 'contact_angle'" in msg
    # the command says the same and leaves nothing behind
    out = tmp_path / "out"
    assert cli.main(["campaign", str(f), "--out", str(out)]) == 2
    assert not out.exists()


def test_thread_budget(monkeypatch):
    pc.check_budget(2, 1, cores=2)
    with pytest.raises(ValueError, match=r"--workers 2 x --threads-per-run 2 = 4 threads exceeds"):
        pc.check_budget(2, 2, cores=2)
    with pytest.raises(ValueError, match="--threads-per-run: is 0"):
        pc.check_budget(1, 0, cores=2)
    assert pc.default_workers(1) == pc.available_cores()
    assert pc.default_workers(pc.available_cores()) == 1


def test_dry_run_lists_the_runs_and_runs_nothing(tmp_path, capsys):
    out = tmp_path / "out"
    rc = cli.main(["campaign", str(RETENTION), "--quick", "--out", str(out), "--dry-run"])
    assert rc == 0
    text = capsys.readouterr().out
    camp = pc.load_campaign(RETENTION, quick=True)
    assert text.startswith(f"6 runs of isotropic_hydraulic ({BASE}, quick)")
    for r in camp.runs:
        assert r.run_id in text
    assert not out.exists()


def test_flatten_summary():
    flat = flatten_summary({"a": {"b": 1.5, "c": None}, "h": [{"x": 1, "v": [2, 3]}], "s": "t"})
    assert flat["a.b"] == 1.5 and math.isnan(flat["a.c"])
    assert flat == {"a.b": 1.5, "a.c": flat["a.c"], "h.0.x": 1, "h.0.v.0": 2, "h.0.v.1": 3}


def test_figures_of_per_suction_records_at_the_top_level(tmp_path):
    """The wet triaxial's summary keys its records by suction at the top level; the
    figure code finds them there too (a synthetic table: no runs)."""
    from pendular.campaign.results import CampaignTables, draw_figures

    rows = []
    for seed in (1, 2):
        for angle in (0.0, 0.2):
            s = {
                f"{uc:g}": {"suction_Pa": uc, "q_peak_Pa": 5e3 + seed + uc / 10}
                for uc in (4e3, 4e4)
            }
            rows.append(
                {"capillary.contact_angle_rad": angle, "packing.seed": seed, "status": "ok"}
                | flatten_summary(s)
            )
    params = ["capillary.contact_angle_rad", "packing.seed"]
    tables = CampaignTables(pd.DataFrame(rows), None, params, "wet_triaxial", tmp_path)
    assert draw_figures(tables) == [tmp_path / "figures" / "summary_vs_suction.png"]


def test_slurm_cluster_job_script():
    """The job script of the documented SLURM set-up: one job = 4 runs of 2 threads."""
    pytest.importorskip("dask_jobqueue")
    cluster = pc.slurm_cluster(
        threads_per_run=2,
        runs_per_job=4,
        memory="16GB",
        walltime="02:00:00",
        queue="compute",
        account="granular",
        scheduler_options={"dashboard_address": ":0"},
    )
    try:
        script = cluster.job_script()
    finally:
        cluster.close()
    assert "#SBATCH -p compute" in script
    assert "#SBATCH -A granular" in script
    assert "#SBATCH --cpus-per-task=8" in script
    assert "#SBATCH --mem=15G" in script  # dask-jobqueue writes GiB, rounded down
    assert "#SBATCH -t 02:00:00" in script
    assert "export RAYON_NUM_THREADS=2" in script
    assert "--nworkers 4" in script and "--nthreads 1" in script
    with pytest.raises(ValueError, match="runs_per_job: is 0"):
        pc.slurm_cluster(runs_per_job=0)


# ----------------------------------------------------------------- real campaigns
@pytest.fixture(scope="module")
def cluster():
    """A 2-worker LocalCluster (one run at a time per worker), shared by the tests."""
    from distributed import Client

    if pc.available_cores() < 2:
        pytest.skip("a 2-worker cluster of one thread each needs 2 cores (the thread budget)")
    with pc.local_cluster(2, 1, dashboard_address=":0") as lc, Client(lc) as client:
        yield client


@pytest.fixture(scope="module")
def retention(tmp_path_factory, cluster):
    """The shipped retention campaign, quick, on the 2-worker LocalCluster."""
    out = tmp_path_factory.mktemp("retention")
    table = pc.run(RETENTION, out, cluster, quick=True, quiet=True)
    return out, table


def test_retention_campaign_quick(retention):
    out, table = retention
    camp = pc.load_campaign(RETENTION, quick=True)
    assert len(table) == 6 and (table["status"] == "ok").all()
    assert (table["error"] == "").all() and (table["attempts"] == 1).all()
    assert list(table.columns[:3]) == ["run", "capillary.contact_angle_rad", "packing.seed"]
    assert sorted(table["run"]) == sorted(r.run_id for r in camp.runs)
    res = pc.load(out)
    assert_frame_equal(res.summary, table)
    assert res.parameters == ["capillary.contact_angle_rad", "packing.seed"]
    for _, row in table.iterrows():
        folder = out / row["folder"]
        angle, seed = row["capillary.contact_angle_rad"], row["packing.seed"]
        sp = json.loads((folder / "statepoint.json").read_text())
        assert sp["parameters"] == {"capillary.contact_angle": angle, "packing.seed": seed}
        assert sp["config_sha256"][:12] == row["run"] == folder.name
        # the summary row holds the run's own summary.json numbers
        own = flatten_summary(json.loads((folder / "summary.json").read_text()))
        for k, v in own.items():
            assert row[k] == v, k
        # and the long table its time series, parameters added
        ts = read_table(folder / "timeseries.csv")
        mine = res.timeseries[res.timeseries["run"] == row["run"]]
        assert len(mine) == ts.n_rows
        np.testing.assert_array_equal(mine["p_Pa"].to_numpy(), ts["p_Pa"])
        assert (mine["packing.seed"] == seed).all()
        assert (mine["capillary.contact_angle_rad"] == angle).all()
    # The preparation is dry: the same seed gives the same packing at either angle.
    piv = table.pivot(index="packing.seed", columns="capillary.contact_angle_rad")
    vr = piv["isotropic.void_ratio"]
    np.testing.assert_array_equal(vr.iloc[:, 0], vr.iloc[:, 1])
    assert vr.iloc[:, 0].nunique() == 3  # and different seeds, different packings
    # A smaller contact angle holds more water at the same suction (same packing).
    sr = piv["hydraulic.0.saturation"]
    assert (sr.iloc[:, 0] > sr.iloc[:, 1]).all()
    for name in ("capillary.contact_angle_rad.png", "hydraulic_vs_suction.png"):
        assert (out / "figures" / name).stat().st_size > 10_000


def test_tables_read_as_runs_finish_equal_those_read_from_the_folders(retention):
    """``run`` reads each run's rows as it finishes (while the others run); gathering the
    same campaign folder afresh from disk gives the same tables, bit for bit."""
    out, table = retention
    camp = pc.load_campaign(RETENTION, quick=True)
    before = pc.load(out)
    again = pc.finish(camp, out, figures=False)
    assert_frame_equal(again.summary, table)
    assert_frame_equal(again.timeseries, before.timeseries)


def test_local_cluster_workers_are_forked_from_the_preloaded_forkserver(cluster):
    """The local cluster's workers are children of a forkserver (not of this process),
    which imported ``WORKER_PRELOAD`` before forking them: a worker has the run's modules
    without importing them itself; RAYON_NUM_THREADS is still the thread budget."""
    import psutil

    def probe():
        return (
            os.getppid(),
            all(m in sys.modules for m in pc.WORKER_PRELOAD),
            os.environ.get("RAYON_NUM_THREADS"),
        )

    info = cluster.run(probe)
    assert len(info) == 2
    for ppid, preloaded, rayon in info.values():
        assert ppid != os.getpid()
        assert "forkserver" in " ".join(psutil.Process(ppid).cmdline())
        assert preloaded and rayon == "1"


def test_submit_all_reports_each_result_and_the_first_idle_slot(monkeypatch):
    """``on_result`` sees every finished task as it comes; ``on_idle`` is called once,
    as soon as fewer tasks are left than the executor runs at once (here 2 slots:
    after the 4th of 5 results; with 1 task, before its result)."""
    import pendular.campaign.execute as E

    def fake(task):
        time.sleep(0.01 * int(task.run_id[1:]))
        return E.RunResult(task.run_id, "ok", 0.0)

    monkeypatch.setattr(E, "run_task", fake)
    for n, idle_after in ((5, 4), (1, 0)):
        tasks = [E.RunTask("b", True, {}, ".", f"r{k}", "") for k in range(n)]
        seen: list[tuple[str, str]] = []
        idle_at: list[int] = []

        def on_result(t, r, seen=seen):
            seen.append((t.run_id, r.run_id))

        def on_idle(seen=seen, idle_at=idle_at):
            idle_at.append(len(seen))

        with cf.ThreadPoolExecutor(max_workers=2) as ex:
            res = E.submit_all(ex, tasks, quiet=True, on_result=on_result, on_idle=on_idle)

        assert sorted(seen) == [(t.run_id, t.run_id) for t in tasks]
        assert set(res) == {t.run_id for t in tasks}
        assert idle_at == [idle_after]


def test_rerun_without_resume_is_refused(retention, capsys):
    out, _ = retention
    rc = cli.main(["campaign", str(RETENTION), "--quick", "--out", str(out)])
    assert rc == 2
    assert "already holds 6 of this campaign's 6 runs; pass --resume" in capsys.readouterr().err


def test_failed_runs_are_recorded_and_the_others_go_on(tmp_path):
    """One run exceeds its step budget; it is recorded with its exception and traceback
    (through a plain concurrent.futures executor) and the other finishes; a list-valued
    key (the suctions) is a parameter too."""
    spec = _spec(
        runs=[{"equilibrium.max_steps": 50}, {"packing.n": 60, "capillary.suctions": ["4 kPa"]}]
    )
    with cf.ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as ex:
        table = pc.run(spec, tmp_path, ex, quiet=True, figures=False)
    failed = table[table["status"] == "failed"]
    ok = table[table["status"] == "ok"]
    assert len(failed) == 1 and len(ok) == 1
    assert failed["equilibrium.max_steps"].item() == 50
    assert "max_steps" in failed["error"].item() or "steps" in failed["error"].item()
    tb = failed["traceback"].item()
    assert tb.startswith("Traceback") and "run_task" in tb
    folder = tmp_path / failed["folder"].item()
    assert (folder / "error.txt").read_text() == tb
    assert json.loads((folder / "status.json").read_text())["status"] == "failed"
    assert pc.failures(table) == 1
    assert not np.isnan(ok["isotropic.void_ratio"].item())
    assert list(ok["capillary.suctions_Pa"].item()) == [4e3]
    assert list(failed["capillary.suctions_Pa"].item()) == [2e3, 10e3, 40e3]  # the quick base


def test_the_command_exit_code_counts_the_failures(tmp_path):
    f = tmp_path / "c.toml"
    f.write_text(
        f'base = "{BASE}"\nquick = true\n[grid]\nequilibrium.max_steps = [40, 50]\n'
        "packing.n = [60]\n"
    )
    r = subprocess.run(
        [sys.executable, "-m", "pendular.cli", "campaign", str(f), "--out", str(tmp_path / "o")],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 2, r.stderr
    assert "0 of 2 runs ok, 2 failed" in r.stderr
    assert "Dask dashboard at" in r.stderr


def _wait(cond, timeout: float, what: str, step: float = 0.02):
    t0 = time.monotonic()
    while not cond():
        if time.monotonic() - t0 > timeout:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(step)


def _marker(folder: Path):
    try:
        return json.loads((folder / "state" / "checkpoint.json").read_text())
    except (OSError, ValueError):
        return None


def test_killed_campaign_resumes_to_the_same_tables(tmp_path, retention):
    """Kill `pendular campaign` (its whole process group: command, scheduler, workers)
    while one run is done and another is between checkpoints; --resume ends with the
    tables of the uninterrupted campaign (the retention campaign's three runs at 0 deg:
    the same configurations, so the same folders and tables)."""
    ref_out, ref = retention
    f = tmp_path / "part.toml"
    f.write_text(
        f'base = "{BASE}"\nquick = true\nrepeats = 3\n[grid]\ncapillary.contact_angle = ["0 deg"]\n'
    )
    ids = [r.run_id for r in pc.load_campaign(f).runs]
    assert set(ids) <= set(ref["run"])
    out = tmp_path / "killed"
    proc = subprocess.Popen(
        [sys.executable, "-m", "pendular.cli", "campaign", str(f)]
        + ["--out", str(out), "--workers", "2", "--quiet"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    runs = out / "runs"

    def done_and_midway():
        if not runs.exists():
            return False
        states = [pc.run_state(f) for f in runs.iterdir()]
        midway = [
            m
            for f in runs.iterdir()
            if pc.run_state(f) == "interrupted" and (m := _marker(f)) and not m["finished"]
        ]
        return "ok" in states and bool(midway)

    try:
        _wait(done_and_midway, 240, "a finished run and one between checkpoints")
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(30)
    before = {f.name: pc.run_state(f) for f in runs.iterdir()}
    assert "ok" in before.values() and "interrupted" in before.values()
    table = pc.run(f, out, resume=True, workers=2, quiet=True)
    assert (table["status"] == "ok").all() and len(table) == 3
    assert_frame_equal(_results(table), _results(ref[ref["run"].isin(ids)]))
    res, ref_ts = pc.load(out), pc.load(ref_out).timeseries
    ref_ts = ref_ts[ref_ts["run"].isin(ids)].reset_index(drop=True)
    assert_frame_equal(res.timeseries, ref_ts)
    # the finished runs were not run again, the interrupted ones resumed from a checkpoint
    for f in runs.iterdir():
        attempts = json.loads((f / "status.json").read_text())["attempts"]
        if before.get(f.name) == "ok":
            assert len(attempts) == 1
        elif before.get(f.name) == "interrupted" and _marker(f) is not None:
            assert len(attempts) == 2
    resumed = [
        a["resumed_from_step"]
        for f in runs.iterdir()
        for a in json.loads((f / "status.json").read_text())["attempts"][1:]
    ]
    assert any(s is not None and s > 0 for s in resumed)


def test_killed_worker_run_is_retried_and_resumes_from_its_checkpoint(tmp_path, retention, cluster):
    """SIGKILL the worker process doing a run once it has a mid-run checkpoint: Dask
    reschedules the task, which resumes from that checkpoint and ends with the same
    table as the uninterrupted retention run of the same configuration."""
    ref_out, ref = retention
    spec = _spec(grid={"capillary.contact_angle": ["0 deg"]}, seeds=[2])
    camp = pc.parse_campaign(spec)
    (run_id,) = [r.run_id for r in camp.runs]
    assert run_id in set(ref["run"])  # the same resolved config as a retention run
    folder = tmp_path / "runs" / run_id
    box = {}
    th = threading.Thread(
        target=lambda: box.update(table=pc.run(camp, tmp_path, cluster, quiet=True)),
        daemon=True,
    )
    th.start()

    def midway():
        m = _marker(folder)
        return m is not None and not m["finished"] and m["step"] > 0

    _wait(midway, 120, "a mid-run checkpoint")
    first = json.loads((folder / "status.json").read_text())["attempts"][0]
    killed_step = _marker(folder)["step"]
    os.kill(int(first["worker"].rsplit(":", 1)[1]), signal.SIGKILL)
    th.join(240)
    assert not th.is_alive()
    table = box["table"]
    assert table["status"].tolist() == ["ok"]
    attempts = json.loads((folder / "status.json").read_text())["attempts"]
    assert len(attempts) == 2 and attempts[1]["worker"] != first["worker"]
    assert attempts[1]["resumed_from_step"] >= killed_step > 0
    mine = read_table(folder / "timeseries.csv")
    theirs = read_table(ref_out / "runs" / run_id / "timeseries.csv")
    assert mine.keys() == theirs.keys()
    for k in mine:
        np.testing.assert_array_equal(mine[k], theirs[k], err_msg=k)
    ref_row = ref[ref["run"] == run_id].drop(columns=list(MACHINERY)).reset_index(drop=True)
    assert_frame_equal(table.drop(columns=list(MACHINERY)), ref_row)


def test_scheduler_address_runs_on_that_cluster(tmp_path, cluster, capsys):
    """--scheduler sends the runs to a running scheduler (here the shared LocalCluster's)."""
    f = tmp_path / "c.toml"
    f.write_text(f'base = "{BASE}"\nquick = true\nseeds = [4]\n[grid]\npacking.n = [60]\n')
    address = cluster.scheduler.address
    assert cli.main(["campaign", str(f), "--scheduler", address, "--workers", "2"]) == 2
    assert "--workers: sets the local cluster's size" in capsys.readouterr().err
    before = set(cluster.scheduler_info()["workers"])
    rc = cli.main(["campaign", str(f), "--out", str(tmp_path / "o"), "--scheduler", address])
    assert rc == 0
    err = capsys.readouterr().err
    assert "1 runs of isotropic_hydraulic" in err
    assert f"Dask dashboard at {cluster.dashboard_link}" in err
    status = json.loads(next((tmp_path / "o" / "runs").glob("*/status.json")).read_text())
    assert status["status"] == "ok"
    # it ran in one of that cluster's worker processes
    pids = set(cluster.run(os.getpid).values())
    assert int(status["attempts"][0]["worker"].rsplit(":", 1)[1]) in pids
    assert set(cluster.scheduler_info()["workers"]) == before
