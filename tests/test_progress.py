"""Progress bar: drawn with an ETA on a terminal, silent otherwise, final line always."""

import io
import sys
import types

try:
    import pendular._core  # noqa: F401
except ImportError:
    sys.modules.setdefault("pendular._core", types.SimpleNamespace(__version__="0"))

import pytest
from pendular.progress import LOG_EVERY_PERCENT, Progress


class FakeTTY(io.StringIO):
    def isatty(self):
        return True


def test_not_a_tty_prints_a_line_every_few_per_cent_and_the_final_line():
    f = io.StringIO()
    with Progress(100, "prepare", file=f) as p:
        for _ in range(100):
            p.update(1)
    text = f.getvalue()
    lines = text.splitlines()
    assert "\r" not in text
    # One line each LOG_EVERY_PERCENT (10 %) below 100 %, then the final line.
    assert len(lines) == 100 // LOG_EVERY_PERCENT
    assert lines[0].startswith("prepare: 10/100 step (10 %)")
    assert lines[-1].startswith("prepare: 100/100 step in ")


def test_counts_are_rounded():
    f = io.StringIO()
    with Progress(10.0, "shear", unit="%", file=f) as p:
        p.set(2.703115742530604)
    assert f.getvalue().splitlines()[-1].startswith("shear: 2.703/10 % in ")


def test_tty_draws_bar_with_eta_and_final_line():
    f = FakeTTY()
    with Progress(50, "shear", unit="step", file=f) as p:
        p.update(25)
        p.set_postfix(uc="4 kPa")
        p.update(25)
    out = f.getvalue()
    assert "shear" in out and "<" in out  # tqdm's [elapsed<remaining] ETA field
    assert out.rstrip().splitlines()[-1].startswith("shear: 50/50 step in ")


def test_quiet_on_a_tty_and_interrupted_final_line():
    f = FakeTTY()
    with pytest.raises(KeyboardInterrupt):
        with Progress(10, "wet", file=f, quiet=True, initial=4) as p:
            p.update(2)
            raise KeyboardInterrupt
    assert f.getvalue().strip().endswith("interrupted")
    assert f.getvalue().startswith("wet: 6/10")


def test_unknown_total_and_bad_total():
    f = io.StringIO()
    p = Progress(None, "run", file=f)
    p.set(3.5)
    p.close()
    p.close()  # once only
    assert f.getvalue().count("\n") == 1 and f.getvalue().startswith("run: 3.5 step")
    with pytest.raises(ValueError, match="total"):
        Progress(0)
