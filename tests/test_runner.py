"""The staged runner: layout, checkpoints, and resume == uninterrupted, with a fake,
deterministic simulation (a seeded random walk) that has save/load."""

import json
import os
import subprocess
import sys
import types
from pathlib import Path

try:
    import pendular._core  # noqa: F401
except ImportError:
    sys.modules.setdefault("pendular._core", types.SimpleNamespace(__version__="0"))

import numpy as np
import pytest
from pendular import config as C
from pendular.experiments.runner import Experiment, Runner, get_experiment
from pendular.io.table import read_table

HERE = Path(__file__).resolve().parent
# The child processes below import pendular from where this process found it.
import pendular as _pendular  # noqa: E402

PENDULAR_ROOT = str(Path(_pendular.__file__).resolve().parent.parent)

# A test experiment schema: a packing seed, a list of "suctions", and the output section.
C.SCHEMAS.setdefault(
    "fake_walk",
    C.Schema(
        "fake_walk",
        "test only",
        {
            "packing": {
                "seed": C.Key("seed", "int", "seed", 1, lo=0),
                "n": C.Key("n", "int", "walkers", 4, lo=1),
            },
            "capillary": {
                "suctions": C.Key("suctions", "floats", "levels", [1e3, 2e3, 4e3], "pressure", lo=0)
            },
            "output": C._output("fake_walk"),
        },
    ),
)


class FakeSim:
    """n walkers doing a seeded random walk; every step draws from the generator, so
    the trajectory depends on the generator state being saved and restored exactly."""

    def __init__(self, seed, n):
        self.rng = np.random.default_rng(seed)
        self.x = np.zeros((n, 3))
        self.step = 0
        self.level = 0.0

    def run(self, n, fail_at=None):
        for _ in range(n):
            self.x += self.rng.normal(size=self.x.shape) * (1 + self.level / 1e3)
            self.step += 1
            if fail_at is not None and self.step == fail_at:
                raise KeyboardInterrupt(f"injected interruption at step {self.step}")

    def save(self, path):
        with open(path, "w") as f:
            json.dump(
                {
                    "rng": self.rng.bit_generator.state,
                    "x": self.x.tolist(),
                    "step": self.step,
                    "level": self.level,
                },
                f,
            )

    @classmethod
    def load(cls, path):
        d = json.loads(Path(path).read_text())
        sim = cls(0, len(d["x"]))
        sim.rng.bit_generator.state = d["rng"]
        sim.x = np.array(d["x"])
        sim.step, sim.level = d["step"], d["level"]
        return sim


class FakeWalk(Experiment):
    name = "fake_walk"
    fail_at = None  # inject an interruption at this step
    kill_at = None  # hard-kill the process (no cleanup) at this step

    def stages(self):
        return ["prepare", "hydraulic"]

    def create(self, ctx):
        return FakeSim(self.config.packing.seed, self.config.packing.n)

    def load(self, path):
        return FakeSim.load(path)

    def _run(self, sim, n):
        if self.kill_at is not None and sim.step < self.kill_at <= sim.step + n:
            sim.run(self.kill_at - sim.step)
            os._exit(17)
        sim.run(n, self.fail_at)

    def run_stage(self, name, sim, ctx):
        if name == "prepare":
            while sim.step < 100:
                self._run(sim, 10 - sim.step % 10)  # chunks keyed on sim.step
                ctx.record({"step": sim.step, "p_Pa": float(sim.x[:, 0].mean())})
                ctx.tick(sim, sim.step)
            ctx.save_snapshot("prepared", sim)
            return None
        levels = self.config.capillary.suctions
        k = ctx.state.get("k", 0)
        while k < len(levels):
            sim.level = levels[k]
            # 30 steps per level; the end step lives in ctx.state, not in a local loop
            # counter, so a checkpoint in the middle of a level resumes at the same point.
            end = ctx.state.setdefault("end", sim.step + 30)
            while sim.step < end:
                self._run(sim, 10)
                ctx.record(
                    {
                        "step": sim.step,
                        "suction_Pa": levels[k],
                        "q_Pa": float(sim.x[:, 1].mean()),
                        "saturation": float(abs(sim.x[:, 2].mean()) / 100),
                    }
                )
                ctx.tick(sim, sim.step)
            k += 1
            ctx.state["k"] = k
            del ctx.state["end"]
        assert ctx.load_snapshot("prepared").step == 100

    def vtk_data(self, sim):
        return {
            "time": sim.step * 1e-6,
            "centers": np.mod(sim.x, 10),
            "radii": np.ones(len(sim.x)),
            "cell": [10.0, 10.0, 10.0],
        }

    def finish(self, sim, ctx):
        t = ctx.table()
        assert t.n_rows > 0
        (ctx.out / "finished.txt").write_text(str(sim.step))


CONFIG = """experiment = "fake_walk"
[packing]
seed = 5
[output]
checkpoint_every = 25
vtk_every = 40
"""


def make_config(tmp_path):
    p = tmp_path / "fake.toml"
    p.write_text(CONFIG)
    return C.load_config(p)


def run(tmp_path, out, resume=False, fail_at=None):
    exp = FakeWalk(make_config(tmp_path))
    exp.fail_at = fail_at
    return Runner(exp, tmp_path / out, resume=resume, quiet=True, argv=["test"]).run()


def snapshot(folder):
    """Everything that must not depend on interruptions: table, final state, VTK."""
    files = {"timeseries.csv", "timeseries.meta.json", "final.sim"}
    files |= {f"vtk/{p.name}" for p in (folder / "vtk").iterdir()}
    return {f: (folder / f).read_bytes() for f in files}


def test_layout(tmp_path):
    sim = run(tmp_path, "a")
    out = tmp_path / "a"
    for f in [
        "config.toml",
        "config.resolved.toml",
        "version.txt",
        "timeseries.csv",
        "final.sim",
        "run.json",
        "state/checkpoint.json",
        "vtk/spheres.pvd",
        "finished.txt",
    ]:
        assert (out / f).exists(), f
    assert sim.step == 190
    t = read_table(out / "timeseries.csv")
    assert t.n_rows == 10 + 9 and set(t["stage"]) == {"prepare", "hydraulic"}
    assert t.meta["experiment"] == "fake_walk" and len(t.meta["config_sha256"]) == 64
    assert len(list((out / "state").glob("ckpt-*.sim"))) == 2  # older ones removed
    assert (out / "state" / "snap-prepared.sim").exists()
    assert json.loads((out / "run.json").read_text())["wall_s"]["total"] > 0
    # VTK every 40 steps (40, 80, 120, 160) plus one frame at each stage end.
    assert len(list((out / "vtk").glob("spheres_*.vtu"))) == 6
    assert "config_sha256" in (out / "version.txt").read_text()


@pytest.mark.parametrize("fail_at", [37, 100, 125, 143, 170, 189])
def test_resume_equals_uninterrupted(tmp_path, fail_at):
    run(tmp_path, "ref")
    with pytest.raises(KeyboardInterrupt):
        run(tmp_path, "cut", fail_at=fail_at)
    assert not (tmp_path / "cut" / "final.sim").exists()
    run(tmp_path, "cut", resume=True)
    assert snapshot(tmp_path / "cut") == snapshot(tmp_path / "ref")


def test_hard_kill_then_resume(tmp_path):
    """The process dies without any cleanup (os._exit) mid-stage: the files left are the
    last checkpoint's, and a resume reproduces the uninterrupted run byte for byte."""
    run(tmp_path, "ref")
    code = (
        f"import sys; sys.path.insert(0, {str(HERE)!r}); sys.path.insert(0, "
        f"{PENDULAR_ROOT!r})\n"
        "import test_runner as T\nfrom pathlib import Path\n"
        f"tmp = Path({str(tmp_path)!r})\n"
        "exp = T.FakeWalk(T.make_config(tmp)); exp.kill_at = 143\n"
        "T.Runner(exp, tmp / 'killed', quiet=True, argv=['t']).run()\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 17, r.stderr
    marker = json.loads((tmp_path / "killed" / "state" / "checkpoint.json").read_text())
    assert marker["step"] == 130  # first tick past 125 and marker["stage"] == "hydraulic"
    run(tmp_path, "killed", resume=True)
    assert snapshot(tmp_path / "killed") == snapshot(tmp_path / "ref")


def test_refuses_existing_run_and_changed_config(tmp_path):
    run(tmp_path, "a")
    with pytest.raises(C.ConfigError, match="already holds a run"):
        run(tmp_path, "a")
    p = tmp_path / "other.toml"
    p.write_text(CONFIG.replace("seed = 5", "seed = 6"))
    with pytest.raises(C.ConfigError, match="differs"):
        Runner(FakeWalk(C.load_config(p)), tmp_path / "a", resume=True, quiet=True).run()


def test_resume_without_checkpoint_starts_fresh(tmp_path):
    run(tmp_path, "ref")
    run(tmp_path, "new", resume=True)
    assert snapshot(tmp_path / "new") == snapshot(tmp_path / "ref")


def test_resume_of_a_finished_run_changes_nothing(tmp_path):
    run(tmp_path, "a")
    before = snapshot(tmp_path / "a")
    run(tmp_path, "a", resume=True)
    assert snapshot(tmp_path / "a") == before


def test_get_experiment_errors():
    with pytest.raises(ValueError, match="no driver"):
        get_experiment("no_such_experiment")


def test_rerun_after_death_before_first_checkpoint(tmp_path):
    """Killed before any checkpoint (only stage ends checkpoint here) after two VTK
    frames: neither a fresh start nor --resume may keep those stale frames."""
    p = tmp_path / "late.toml"
    p.write_text(CONFIG.replace("checkpoint_every = 25", "checkpoint_every = 0"))
    Runner(FakeWalk(C.load_config(p)), tmp_path / "ref", quiet=True, argv=["t"]).run()
    code = (
        f"import sys; sys.path.insert(0, {str(HERE)!r}); sys.path.insert(0, "
        f"{PENDULAR_ROOT!r})\n"
        "import test_runner as T\nfrom pathlib import Path\nfrom pendular import config as C\n"
        f"exp = T.FakeWalk(C.load_config({str(p)!r})); exp.kill_at = 90\n"
        f"T.Runner(exp, Path({str(tmp_path / 'dead')!r}), quiet=True, argv=['t']).run()\n"
    )
    for resume in (False, True):
        r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
        assert r.returncode == 17, r.stderr
        assert len(list((tmp_path / "dead" / "vtk").glob("spheres_*.vtu"))) == 2
        assert not (tmp_path / "dead" / "state" / "checkpoint.json").exists()
        Runner(FakeWalk(C.load_config(p)), tmp_path / "dead", resume=resume, quiet=True).run()
        assert snapshot(tmp_path / "dead") == snapshot(tmp_path / "ref")
        import shutil

        shutil.rmtree(tmp_path / "dead")


def test_run_command_end_to_end(tmp_path, monkeypatch):
    import argparse

    from pendular.experiments import runner as R

    monkeypatch.setitem(
        sys.modules, "pendular.experiments.fake_walk", types.SimpleNamespace(EXPERIMENT=FakeWalk)
    )
    parser = R.add_run_arguments(argparse.ArgumentParser())
    (tmp_path / "fake.toml").write_text(CONFIG)
    args = parser.parse_args([str(tmp_path / "fake.toml"), "--out", str(tmp_path / "o"), "--quiet"])
    assert R.run_command(args) == 0
    wall = json.loads((tmp_path / "o" / "run.json").read_text())["wall_s"]
    assert set(wall) == {"prepare", "hydraulic", "finish", "total"}
    assert wall["total"] == pytest.approx(sum(v for k, v in wall.items() if k != "total"))
    args = parser.parse_args([str(tmp_path / "fake.toml"), "--out", str(tmp_path / "o")])
    with pytest.raises(C.ConfigError, match="already holds a run"):
        R.run_command(args)
