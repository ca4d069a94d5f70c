"""Atomic writes: a failed or killed write leaves the old file whole."""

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
from pendular.io import atomic

# The folder holding the package under test (the installed one, with its compiled
# extension), for the child processes.
PYTHON_DIR = Path(atomic.__file__).resolve().parents[2]


def test_write_and_read_back(tmp_path):
    atomic.write_text(tmp_path / "a.txt", "hello\n")
    atomic.write_bytes(tmp_path / "b.bin", b"\x00\x01")
    atomic.write_json(tmp_path / "c.json", {"x": 1})
    atomic.save_npy(tmp_path / "d.npy", np.arange(5))
    atomic.save_npz(tmp_path / "e.npz", a=np.ones(3))
    assert (tmp_path / "a.txt").read_text() == "hello\n"
    assert (tmp_path / "b.bin").read_bytes() == b"\x00\x01"
    assert np.load(tmp_path / "d.npy").tolist() == [0, 1, 2, 3, 4]
    assert np.load(tmp_path / "e.npz")["a"].sum() == 3
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "a.txt",
        "b.bin",
        "c.json",
        "d.npy",
        "e.npz",
    ]


def test_exception_midway_keeps_old_file_and_leaves_no_temp(tmp_path):
    target = tmp_path / "t.csv"
    target.write_text("old complete content\n")
    with pytest.raises(RuntimeError):
        with atomic.atomic_open(target) as f:
            f.write("new partial")
            raise RuntimeError("interrupted")
    assert target.read_text() == "old complete content\n"
    assert [p.name for p in tmp_path.iterdir()] == ["t.csv"]


def test_json_refuses_nan(tmp_path):
    with pytest.raises(ValueError):
        atomic.write_json(tmp_path / "n.json", {"x": float("nan")})
    assert not (tmp_path / "n.json").exists()


def test_hard_kill_during_write_keeps_old_file(tmp_path):
    """A process that dies (os._exit: no cleanup, like SIGKILL) while writing a large
    file must leave the previous version of the target untouched."""
    target = tmp_path / "big.txt"
    target.write_text("previous\n")
    code = (
        "import os, sys\n"
        f"sys.path.insert(0, {str(PYTHON_DIR)!r})\n"
        "from pendular.io.atomic import atomic_open\n"
        f"with atomic_open({str(target)!r}) as f:\n"
        "    f.write('x' * 5_000_000)\n"
        "    f.flush()\n"
        "    os._exit(9)\n"
    )
    r = subprocess.run([sys.executable, "-c", code])
    assert r.returncode == 9
    assert target.read_text() == "previous\n"


def test_savefig_png(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    atomic.savefig(fig, tmp_path / "f.png")
    plt.close(fig)
    assert (tmp_path / "f.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_permissions_like_plain_open(tmp_path):
    atomic.write_text(tmp_path / "p.txt", "x")
    (tmp_path / "q.txt").write_text("x")
    assert os.stat(tmp_path / "p.txt").st_mode == os.stat(tmp_path / "q.txt").st_mode
