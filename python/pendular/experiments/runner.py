"""A staged runner for long experiments: output folder, checkpoints, ``--resume``.

An experiment driver is a subclass of ``Experiment``::

    class IsotropicHydraulic(Experiment):
        name = "isotropic_hydraulic"                 # the config's ``experiment``

        def stages(self):                            # fixed, ordered stage names
            return ["prepare", "hydraulic"]

        def create(self, ctx):                       # the initial simulation
            return pendular.Simulation(...)

        def load(self, path):                        # a simulation from sim.save(path)
            return pendular.Simulation.load(path)

        def run_stage(self, name, sim, ctx):         # advance sim through one stage
            k = ctx.state.get("k", 0)                # loop state survives a resume
            suctions = self.config.capillary.suctions
            while k < len(suctions):
                ... sim.run(n) ...                   # n from sim's own step counter
                ctx.record({"step": sim.step, "suction_Pa": suctions[k], ...})
                k += 1
                ctx.state["k"] = k
                ctx.tick(sim, sim.step)              # checkpoint / VTK when due

        def vtk_data(self, sim):                     # optional: kwargs of VtkSeries.frame
            return {"centers": ..., "radii": ..., "cell": ..., "bridges": {...}}

        def finish(self, sim, ctx):                  # optional: figures from ctx.table()
            plots.fig04(ctx.table(), ctx.out / "fig04.png")

``Runner(experiment, out, resume=False, quiet=False).run()`` does the rest.

The simulation object needs ``save(path)`` (write its full state to the file ``path``),
a step counter ``step_count`` (as ``pendular.Simulation`` has; or ``step``) and the
driver's ``load(path)`` to rebuild it (``pendular.Simulation.load``); everything that decides the rest of the
trajectory (positions, velocities, histories, bridges, RNG state, step counter) must be
in that state, plus the small JSON-able ``ctx.state`` dict for the driver's own loop
counters. Chunk boundaries (how many steps each ``sim.run`` call does) must follow from
the simulation's step counter or ``ctx.state``, never from how many chunks this process
ran: then a resumed run gives exactly the same table and final state as an
uninterrupted one.

Output folder::

    config.toml            the config file, verbatim
    config.resolved.toml   every value in SI after --quick overrides (as run)
    version.txt            software versions, platform, command line, config hash
    timeseries.csv         the tidy table (pendular.io.table), rewritten atomically
    state/checkpoint.json  marker: the last complete checkpoint (written last)
    state/ckpt-<seq>.sim   checkpoints; the two newest are kept
    state/snap-<name>.sim  named snapshots (``ctx.save_snapshot``): e.g. the prepared
                           isotropic state both wet triaxials start from
    final.sim              the final state
    vtk/*.vtu, *.vtp, *.pvd  ParaView series (pendular.io.vtk)
    trajectory.gsd         with ``[output] gsd``: the VTK frames as GSD (pendular.io.gsdfile)
    *.parquet              with ``[output] parquet``: the tables as Parquet, at the end
    fig*.png               figures (``finish``)
    run.json               wall time of each stage and of the run, steps, finish time

A checkpoint is taken every ``[output] checkpoint_every`` steps (at the first ``tick``
past each multiple) and at the end of every stage. It flushes the table, saves the
simulation to a temporary name, renames it, and only then rewrites the marker, so a
kill at any instant leaves the previous checkpoint valid. ``--resume`` reads the marker,
drops the table rows and VTK frames recorded after it, reloads the simulation and the
stage's ``ctx.state``, and continues in the stage it was in. A run started without
``--resume`` refuses a folder that already holds one, and any run refuses a non-empty
folder that is not a pendular run folder unless ``force`` (``--force``) is given. At each
start, the temporary files interrupted atomic writes left in the run folder (``.*.tmp``,
``.*.partial``, ``.*.tmp-<pid>`` of a dead process) are removed.
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
import platform
import re
import shlex
import shutil
import sys
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from .. import config as C
from ..io.atomic import fsync_dir, write_json, write_text
from ..io.table import Table, TimeSeries
from ..io.vtk import VtkSeries
from ..progress import Progress

__all__ = [
    "Experiment",
    "StageContext",
    "Runner",
    "get_experiment",
    "add_run_arguments",
    "run_command",
    "software_version",
]

MARKER = "checkpoint.json"
KEEP_CHECKPOINTS = 2
#: Names of the temporary files of atomic writes: ``io.atomic`` (``.<name>.<random>.tmp``),
#: the runner (``.<name>.partial``) and the engine (``.<name>.tmp-<pid>``).
_TEMPORARY = re.compile(r"^\..+(\.tmp|\.partial|\.tmp-(?P<pid>\d+))$")


def is_run_folder(folder: Path) -> bool:
    """Whether ``folder`` holds a pendular run (a checkpoint marker, or the files every
    run writes first)."""
    return (folder / "state" / MARKER).exists() or (
        (folder / "version.txt").exists() and (folder / "config.resolved.toml").exists()
    )


def remove_orphan_temporaries(folder: Path) -> list[Path]:
    """Remove the temporary files interrupted atomic writes left in a run folder (and its
    ``state/`` and ``vtk/``); an engine temporary whose process still runs is kept.
    Returns the files removed."""
    removed = []
    for d in (folder, folder / "state", folder / "vtk"):
        if not d.is_dir():
            continue
        for p in d.iterdir():
            m = _TEMPORARY.match(p.name)
            if not m or not p.is_file():
                continue
            pid = m.group("pid")
            if pid is not None and _alive(int(pid)):
                continue
            p.unlink()
            removed.append(p)
    return removed


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


class RunInterrupted(KeyboardInterrupt):
    """Ctrl-C during a run (still a KeyboardInterrupt): where it stopped."""


def software_version() -> str:
    """The pendular version: the compiled extension's, else the installed package's."""
    try:
        from .. import _core

        return str(_core.__version__)
    except Exception:  # the extension may be missing in a pure-Python checkout
        try:
            from importlib.metadata import version

            return version("pendular")
        except Exception:
            return "unknown"


#: What a driver advances through its stages: a ``pendular.Simulation``, or a driver's
#: own state object with ``save(path)`` (and ``step_count`` or ``step`` for the
#: checkpoints' step numbers). Duck-typed: each driver knows its own.
Sim = Any


class Experiment:
    """Base class of experiment drivers; see the module docstring for the contract.

    config: the checked ``pendular.config.Config`` of the run.
    """

    #: The ``experiment`` name of the configs this driver runs.
    name: str = ""

    def __init__(self, config: C.Config) -> None:
        self.config = config

    def stages(self) -> list[str]:
        """The ordered stage names (identifiers; they appear in the table's ``stage``)."""
        raise NotImplementedError

    def create(self, ctx: StageContext) -> Sim:
        """Build the initial simulation (called once, on a fresh run)."""
        raise NotImplementedError

    def load(self, path: Path) -> Sim:
        """Rebuild a simulation from a file written by its ``save(path)``."""
        raise NotImplementedError

    def run_stage(self, name: str, sim: Sim, ctx: StageContext) -> Sim | None:
        """Advance ``sim`` through stage ``name``; may return a replacement simulation
        (e.g. one loaded from a snapshot), else None."""
        raise NotImplementedError

    def vtk_data(self, sim: Sim) -> dict[str, Any] | None:
        """Keyword arguments of ``VtkSeries.frame`` (centers, radii, cell, ...) for the
        current state, or None for no VTK output (the default)."""
        return None

    def finish(self, sim: Sim, ctx: StageContext) -> None:
        """After the last stage: draw the figures (``ctx.table()``, ``ctx.out``)."""


class StageContext:
    """What a stage sees of the runner.

    out: the output folder. config: the run's Config. stage: the current stage name.
    state: the stage's JSON-able loop state (restored on resume; reset to {} at a new
    stage). resumed: whether this stage continues from a mid-stage checkpoint.
    """

    def __init__(self, runner: Runner) -> None:
        self._r = runner
        self.out: Path = runner.out
        self.config = runner.experiment.config
        self.stage: str = ""
        self.state: dict[str, Any] = {}
        self.resumed = False

    def record(self, row: Mapping[str, object]) -> None:
        """Append one row to the time-series table (``stage`` is added)."""
        self._r.table.append({"stage": self.stage, **row})

    def table(self) -> Table:
        """The table recorded so far, as a ``Table`` of numpy arrays."""
        return self._r.table.to_table()

    def tick(self, sim: Sim, step: int) -> None:
        """Call after each chunk of steps: checkpoints and writes VTK frames when a
        multiple of ``checkpoint_every`` / ``vtk_every`` has been passed since the last."""
        self._r._tick(sim, int(step))

    def vtk(self, sim: Sim) -> None:
        """Write a VTK frame of the current state now (e.g. at each equilibrium of a
        hydraulic loading), whatever ``vtk_every`` says; none if the driver has no
        ``vtk_data``. Like every frame, it is dropped on resume if it came after the last
        checkpoint (the resumed run writes it again)."""
        self._r._vtk_frame(sim, _sim_step(sim, self._r.last_vtk_step))

    def progress(
        self, total: float | None, desc: str = "", unit: str = "step", initial: float = 0
    ) -> Progress:
        """A progress bar (quiet if the runner is); ``initial`` for a resumed stage."""
        return Progress(total, desc or self.stage, unit, quiet=self._r.quiet, initial=initial)

    @property
    def checkpoint_every(self) -> int:
        """``[output] checkpoint_every`` [steps]; 0: checkpoints only at stage ends."""
        return self._r.checkpoint_every

    def checkpoint(self, sim: Sim) -> None:
        """Write a mid-stage checkpoint now (e.g. right after saving a snapshot that
        ``state`` now names, so that the marker never names a snapshot not yet written)."""
        self._r._sim = sim
        self._r.checkpoint(sim, _sim_step(sim, self._r.last_ckpt_step), stage_complete=False)

    def save_snapshot(self, name: str, sim: Sim) -> None:
        """Save ``sim`` as the named snapshot (atomically); it survives resumes."""
        self._r._save_sim(sim, self._r.state_dir / f"snap-{name}.sim")
        self._r.snapshots = sorted(set(self._r.snapshots) | {name})

    def load_snapshot(self, name: str) -> Sim:
        """The simulation saved as snapshot ``name``."""
        if name not in self._r.snapshots:
            raise ValueError(f"no snapshot {name!r} (saved: {self._r.snapshots})")
        return self._r.experiment.load(self._r.state_dir / f"snap-{name}.sim")

    def log(self, message: str) -> None:
        """Print a line for the user (stderr) unless quiet."""
        if not self._r.quiet:
            print(message, file=sys.stderr, flush=True)


class Runner:
    """Runs an Experiment's stages in ``out`` with checkpoints; ``resume`` continues.

    out: output folder (created; checked writable). resume: continue from the last
    checkpoint (a fresh start if there is none). quiet: no progress bars or messages.
    argv: the command line, recorded in version.txt. force: accept a non-empty folder
    that is not a pendular run (its run files are then overwritten).
    """

    def __init__(
        self,
        experiment: Experiment,
        out: str | os.PathLike[str] | None,
        resume: bool = False,
        quiet: bool = False,
        argv: list[str] | None = None,
        force: bool = False,
    ) -> None:
        self.experiment = experiment
        cfg = experiment.config
        self.out = C.prepare_output_dir(cfg, out)
        self.force = force
        if is_run_folder(self.out):
            remove_orphan_temporaries(self.out)
        elif not force and any(self.out.iterdir()):
            raise C.ConfigError(
                f"{cfg.path}: output folder {str(self.out)!r} is not empty and holds no "
                "pendular run; choose an empty or new folder, or pass --force to write "
                "into it anyway (config.toml, summary.json, figures and state/ in it would "
                "be overwritten)"
            )
        self.resume = resume
        self.quiet = quiet
        self.argv = list(sys.argv if argv is None else argv)
        self.state_dir = self.out / "state"
        o = cfg.values["output"]
        self.checkpoint_every = int(o.get("checkpoint_every", 0))
        self.vtk_every = int(o.get("vtk_every", 0))
        self.vtk_encoding = o.get("vtk_encoding", "binary")
        self.table = TimeSeries(
            self.out / "timeseries.csv",
            {
                "software": f"pendular {software_version()}",
                "experiment": cfg.experiment,
                "config_sha256": cfg.sha256,
            },
        )
        self.vtk: VtkSeries | None = None
        self.gsd = None
        if o.get("gsd", False):
            try:
                import gsd.hoomd  # noqa: F401
            except ImportError:
                raise C.ConfigError(
                    f"{cfg.path}: [output] gsd = true needs the gsd package (pip install gsd)"
                ) from None
            from ..io.gsdfile import GsdTrajectory

            self.gsd = GsdTrajectory(self.out / "trajectory.gsd")
        if o.get("parquet", False):
            try:
                import pandas  # noqa: F401
                import pyarrow  # noqa: F401
            except ImportError:
                raise C.ConfigError(
                    f"{cfg.path}: [output] parquet = true needs pandas and pyarrow "
                    "(pip install pandas pyarrow)"
                ) from None
        self.seq = 0
        self.last_ckpt_step = 0
        self.last_vtk_step = 0
        self.snapshots: list[str] = []
        self.wall: dict[str, float] = {}
        self.ctx = StageContext(self)
        self._stage_index = 0
        self._stage_t0: float | None = None
        self._sim = None

    # ----------------------------------------------------------------- checkpoints
    def _save_sim(self, sim: Sim, path: Path) -> None:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f".{path.name}.partial")
        sim.save(str(tmp))
        with open(tmp, "rb") as f:  # the simulation's own writer may not fsync
            os.fsync(f.fileno())
        os.replace(tmp, path)
        fsync_dir(path.parent)

    def _vtk_series(self) -> VtkSeries:
        if self.vtk is None:
            self.vtk = VtkSeries(self.out / "vtk", self.vtk_encoding)
        return self.vtk

    def _vtk_frame(self, sim: Sim, step: int) -> None:
        data = self.experiment.vtk_data(sim)
        if data is None:
            return
        data = dict(data)
        time_s = float(data.pop("time", step))
        series = self._vtk_series()
        series.frame(series.n_frames(), time_s, **data)
        if self.gsd is not None:
            self.gsd.append(step, time_s, suction=_suction(sim), **data)
        self.last_vtk_step = step

    def checkpoint(self, sim: Sim, step: int, stage_complete: bool) -> None:
        """Write a checkpoint now (the table, the simulation, then the marker)."""
        self.state_dir.mkdir(exist_ok=True)
        self.table.flush()
        self.seq += 1
        name = f"ckpt-{self.seq:06d}.sim"
        self._save_sim(sim, self.state_dir / name)
        write_json(
            self.state_dir / MARKER,
            {
                "seq": self.seq,
                "file": name,
                "step": step,
                "stage_index": self._stage_index,
                "stage": self.ctx.stage,
                "stage_complete": stage_complete,
                "stage_state": self.ctx.state,
                "table_rows": len(self.table),
                "vtk_frames": self._vtk_series().n_frames() if self.vtk is not None else 0,
                "gsd_frames": self.gsd.n_frames() if self.gsd is not None else 0,
                "last_vtk_step": self.last_vtk_step,
                "snapshots": self.snapshots,
                "wall_s": self._wall_now(stage_complete),
                "config_sha256": self.experiment.config.sha256,
                "finished": False,
            },
        )
        self.last_ckpt_step = step
        for old in sorted(self.state_dir.glob("ckpt-*.sim"))[:-KEEP_CHECKPOINTS]:
            old.unlink()

    def _wall_now(self, stage_complete: bool) -> dict[str, float]:
        """Wall times so far, with the running stage's time up to now (so that a resumed
        run's run.json counts the time spent before the interruption's checkpoint)."""
        wall = dict(self.wall)
        if not stage_complete and self._stage_t0 is not None:
            name = self.ctx.stage
            wall[name] = wall.get(name, 0.0) + time.monotonic() - self._stage_t0
        return wall

    def _tick(self, sim: Sim, step: int) -> None:
        self._sim = sim
        if self.vtk_every and step // self.vtk_every > self.last_vtk_step // self.vtk_every:
            self._vtk_frame(sim, step)
        if (
            self.checkpoint_every
            and step // self.checkpoint_every > self.last_ckpt_step // self.checkpoint_every
        ):
            self.checkpoint(sim, step, stage_complete=False)

    # ----------------------------------------------------------------- set-up
    def _write_run_files(self) -> None:
        cfg = self.experiment.config
        shutil.copyfile(cfg.path, self.out / ".config.toml.partial")
        os.replace(self.out / ".config.toml.partial", self.out / "config.toml")
        write_text(self.out / "config.resolved.toml", cfg.to_toml())
        import numpy

        write_text(
            self.out / "version.txt",
            "".join(
                f"{k}: {v}\n"
                for k, v in [
                    ("pendular", software_version()),
                    ("git_commit", _git_commit()),
                    ("python", sys.version.split()[0]),
                    ("numpy", numpy.__version__),
                    ("platform", platform.platform()),
                    ("command", " ".join(self.argv)),
                    ("config", str(cfg.path)),
                    ("config_sha256", cfg.sha256),
                    ("quick", cfg.quick),
                ]
            ),
        )

    def _fresh(self) -> tuple[Sim, int]:
        # Whatever a run that died before its first checkpoint left (VTK frames, a
        # table) is not part of any valid state: start from an empty series.
        if (self.out / "timeseries.csv").exists():
            (self.out / "timeseries.csv").unlink()
        if (self.out / "vtk").exists():
            self._vtk_series().truncate(0)
        if (self.out / "trajectory.gsd").exists():
            (self.out / "trajectory.gsd").unlink()
        self._write_run_files()
        return self.experiment.create(self.ctx), 0

    def _start(self) -> tuple[Sim, int]:
        """(sim, first stage index) for a fresh or resumed run."""
        cfg = self.experiment.config
        marker_path = self.state_dir / MARKER
        has_run = marker_path.exists() or (self.out / "timeseries.csv").exists()
        if not self.resume:
            if has_run:
                raise C.ConfigError(
                    f"{cfg.path}: output folder {str(self.out)!r} already "
                    "holds a run; pass --resume to continue it or choose "
                    "another --out"
                )
            return self._fresh()
        if not marker_path.exists():
            self.ctx.log(f"{self.out}: no checkpoint to resume from; starting from the beginning")
            return self._fresh()
        m = json.loads(marker_path.read_text())
        if m["config_sha256"] != cfg.sha256:
            raise C.ConfigError(
                f"{cfg.path}: the configuration differs from the one the run in "
                f"{str(self.out)!r} was started with (see its config.resolved.toml); "
                "resume with the same config and --quick setting, or choose another --out"
            )
        self.seq = m["seq"]
        self.last_ckpt_step = m["step"]
        self.last_vtk_step = m["last_vtk_step"]
        self.snapshots = list(m["snapshots"])
        self.wall = dict(m["wall_s"])
        self.table = TimeSeries.open(self.out / "timeseries.csv")
        self.table.truncate(m["table_rows"])
        if (self.out / "vtk").exists():
            self._vtk_series().truncate(m["vtk_frames"])
        if self.gsd is not None:
            self.gsd.truncate(min(m.get("gsd_frames", 0), self.gsd.n_frames()))
        index = m["stage_index"]
        stages = list(self.experiment.stages())
        if index >= len(stages) or stages[index] != m["stage"]:
            raise C.ConfigError(
                f"{cfg.path}: the checkpoint in {str(self.out)!r} is at "
                f"stage {m['stage']!r}, which this driver's stages "
                f"{stages} do not have at position {index}"
            )
        sim = self.experiment.load(self.state_dir / m["file"])
        if m.get("finished"):
            return sim, len(self.experiment.stages())
        if m["stage_complete"]:
            return sim, index + 1
        self.ctx.stage = m["stage"]
        self.ctx.state = dict(m["stage_state"])
        self.ctx.resumed = True
        self.ctx.log(f"resuming stage {m['stage']!r} from step {m['step']}")
        return sim, index

    # ----------------------------------------------------------------- run
    def run(self) -> Sim:
        """Run (or resume) every stage, then ``finish``; returns the final simulation.
        Ctrl-C raises :class:`RunInterrupted` with where the run stopped."""
        try:
            return self._run()
        except KeyboardInterrupt:
            step = _sim_step(self._sim, self.last_ckpt_step) if self._sim is not None else None
            where = f"stage {self.ctx.stage!r}" if self.ctx.stage else "set-up"
            at = f" at step {step}" if step is not None else ""
            ckpt = (
                f"the last checkpoint is at step {self.last_ckpt_step}"
                if self.seq
                else "no checkpoint yet (a resume starts from the beginning)"
            )
            raise RunInterrupted(f"interrupted in {where}{at}; {ckpt}") from None

    def _run(self) -> Sim:
        sim, first = self._start()
        self._sim = sim
        stages = list(self.experiment.stages())
        for k in range(first, len(stages)):
            name = stages[k]
            self._stage_index = k
            if self.ctx.stage != name or not self.ctx.resumed:
                self.ctx.stage, self.ctx.state, self.ctx.resumed = name, {}, False
            self.ctx.log(f"[{k + 1}/{len(stages)}] stage {name}")
            self._stage_t0 = time.monotonic()
            replaced = self.experiment.run_stage(name, sim, self.ctx)
            if replaced is not None:
                sim = replaced
                self._sim = sim
            self.wall[name] = self.wall.get(name, 0.0) + time.monotonic() - self._stage_t0
            self._stage_t0 = None
            step = _sim_step(sim, self.last_ckpt_step)
            if not (self.vtk is not None and self.vtk.n_frames() and step == self.last_vtk_step):
                self._vtk_frame(sim, step)  # unless the stage just wrote this very state
            self.checkpoint(sim, step, stage_complete=True)
            self.ctx.resumed = False
        t_fin = time.monotonic()
        self._save_sim(sim, self.out / "final.sim")
        self.table.flush()
        if self.experiment.config.values["output"].get("figures", True):
            self.experiment.finish(sim, self.ctx)
        if self.experiment.config.values["output"].get("parquet", False):
            from ..io.dataframe import write_parquet
            from ..io.table import sidecar_path

            for csv in sorted(self.out.glob("*.csv")):
                if sidecar_path(csv).exists():
                    write_parquet(csv)
        # Replaced, not added: re-running finish on a finished run (--resume) redraws the
        # figures; it is not more work of the run.
        self.wall["finish"] = time.monotonic() - t_fin
        # The sum over stages, not this process's time: a resumed run counts the time
        # spent before its checkpoint too (the time after it, recomputed, is not counted).
        self.wall["total"] = sum(v for k, v in self.wall.items() if k != "total")
        marker = self.state_dir / MARKER
        if marker.exists():
            m = json.loads(marker.read_text())
            m.update(finished=True, wall_s=self.wall)
            write_json(marker, m)
        write_json(
            self.out / "run.json",
            {
                "experiment": self.experiment.config.experiment,
                "stages": stages,
                "wall_s": self.wall,
                "rows": len(self.table),
                "finished_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
            },
        )
        self.ctx.log(f"done: {self.out}")
        return sim


def _git_commit() -> str:
    """The commit of the source tree pendular was imported from (``+dirty`` if it has
    uncommitted changes), or ``unknown`` outside a git checkout."""
    import subprocess

    here = Path(__file__).resolve().parent
    try:
        head = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=here, capture_output=True, text=True, timeout=10
        )
        if head.returncode != 0:
            return "unknown"
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=here,
            capture_output=True,
            text=True,
            timeout=10,
        )
        return head.stdout.strip() + ("+dirty" if dirty.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def _suction(sim: Sim) -> float | None:
    """The simulation's suction [Pa], or None when dry (or not a pendular.Simulation)."""
    settings = getattr(sim, "capillary_settings", None)
    if settings is None:
        return None
    v = (
        settings.get("suction")
        if isinstance(settings, dict)
        else getattr(settings, "suction", None)
    )
    return None if v is None else float(v)


def _sim_step(sim: Sim, default: int) -> int:
    """The simulation's step counter (``pendular.Simulation.step_count``, or ``step``)."""
    for name in ("step_count", "step"):
        v = getattr(sim, name, None)
        if isinstance(v, (int,)) or (v is not None and hasattr(v, "__index__")):
            return int(v)
    return default


# --------------------------------------------------------------------- command line
def get_experiment(name: str) -> type[Experiment]:
    """The driver class for experiment ``name``: ``pendular.experiments.<name>`` must
    define ``EXPERIMENT`` (an Experiment subclass)."""
    try:
        module = importlib.import_module(f"pendular.experiments.{name}")
    except ModuleNotFoundError as exc:
        if exc.name == f"pendular.experiments.{name}":
            raise ValueError(
                f"experiment {name!r} has no driver in this build "
                f"(pendular.experiments.{name} is missing)"
            ) from None
        raise
    cls = getattr(module, "EXPERIMENT", None)
    if not (isinstance(cls, type) and issubclass(cls, Experiment)):
        raise ValueError(f"pendular.experiments.{name} defines no EXPERIMENT driver class")
    return cls


def add_run_arguments(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """The ``pendular run`` arguments: config, --out, --quick, --resume, --quiet."""
    parser.add_argument(
        "config", help="experiment config file (TOML), e.g. experiments/isotropic_hydraulic.toml"
    )
    parser.add_argument("--out", help="output folder (default: the config's [output] dir)")
    parser.add_argument(
        "--quick",
        action="store_true",
        help="apply the config's [quick] overrides: a small run in minutes",
    )
    parser.add_argument(
        "--resume",
        action="store_true",
        help="continue the run in the output folder from its last checkpoint",
    )
    parser.add_argument("--quiet", action="store_true", help="no progress bars")
    parser.add_argument(
        "--force",
        action="store_true",
        help="write into a non-empty folder that is not a pendular run (overwrites its run files)",
    )
    return parser


def resume_command(args: argparse.Namespace, out: Path) -> str:
    """The ``pendular run ... --resume`` command line that continues this run."""
    words = ["pendular", "run", args.config, "--out", str(out), "--resume"]
    if args.quick:
        words.append("--quick")
    if args.quiet:
        words.append("--quiet")
    return shlex.join(words)


def run_command(args: argparse.Namespace) -> int:
    """``pendular run``: check the config and the output folder, then run or resume.
    Ctrl-C prints where the run stopped and the command that resumes it (exit 130)."""
    cfg = C.load_config(args.config, quick=args.quick)
    driver = get_experiment(cfg.experiment)
    runner = Runner(
        driver(cfg),
        args.out,
        resume=args.resume,
        quiet=args.quiet,
        force=getattr(args, "force", False),
    )
    try:
        runner.run()
    except RunInterrupted as exc:
        print(
            f"pendular run: {exc}. Resume with: {resume_command(args, runner.out)}",
            file=sys.stderr,
        )
        return 130
    return 0
