"""A progress bar with ETA for long runs (tqdm underneath).

``Progress(total, desc)`` draws a bar on ``file`` (stderr) when it is a terminal and
``quiet`` is false. When ``file`` is not a terminal (a log), it prints instead one plain
line each time another ``LOG_EVERY_PERCENT`` per cent is done (every ``LOG_EVERY_S``
seconds when the total is unknown): no carriage returns in logs. Either way ``close``
(or leaving the ``with`` block) prints one final line, ``"<desc>: <n>/<total> <unit> in
<elapsed> s"`` (plus ``, interrupted`` when the block raised), so logs of batch runs and
of ``--quiet`` runs still say how far a run got and how long it took. Counts are shown
with 4 significant digits.
"""

from __future__ import annotations

import sys
import time
from types import TracebackType
from typing import IO, Any

__all__ = ["Progress", "LOG_EVERY_PERCENT", "LOG_EVERY_S"]

#: Per cent of the total between two log lines when the output is not a terminal.
LOG_EVERY_PERCENT = 10
#: Seconds between two log lines when the total is unknown and the output is not a terminal.
LOG_EVERY_S = 30.0


def _num(x: float) -> str:
    return f"{x:.4g}"


def _isatty(f: Any) -> bool:
    try:
        return bool(f.isatty())
    except (AttributeError, ValueError):
        return False


class Progress:
    """Progress over ``total`` units (steps, suctions, strain in per-mille ...).

    total: the expected count (> 0), or None when unknown (no ETA then). desc: a short
    label. unit: what is counted. quiet: never draw the bar (the final line is still
    printed). file: where to write (default ``sys.stderr``). initial: the count already
    done (a resumed run starts its bar where the checkpoint was).
    """

    def __init__(
        self,
        total: float | None,
        desc: str = "",
        unit: str = "step",
        quiet: bool = False,
        file: IO[str] | None = None,
        initial: float = 0,
    ) -> None:
        if total is not None and not total > 0:
            raise ValueError(f"Progress: total must be > 0 or None, got {total}")
        self.file = sys.stderr if file is None else file
        self.total = total
        self.desc = desc
        self.unit = unit
        self.n = initial
        self.start = time.monotonic()
        self.closed = False
        self.drawn = not quiet and _isatty(self.file)
        self.logged = not quiet and not self.drawn
        self._postfix: dict[str, object] = {}
        self._next_log = self._log_mark(initial)
        self._last_log_t = self.start
        self._bar = None
        if self.drawn:
            from tqdm import tqdm

            self._bar = tqdm(
                total=total,
                desc=desc,
                unit=unit,
                file=self.file,
                initial=initial,
                dynamic_ncols=True,
                leave=False,
                mininterval=0.5,
            )

    def _log_mark(self, n: float) -> float:
        """The count at which the next log line is due (known totals)."""
        if self.total is None:
            return float("inf")
        step = self.total * LOG_EVERY_PERCENT / 100.0
        return (int(n / step) + 1) * step

    def _line(self) -> str:
        prefix = f"{self.desc}: " if self.desc else ""
        done = _num(self.n) + (f"/{_num(self.total)}" if self.total is not None else "")
        pct = f" ({100.0 * self.n / self.total:.0f} %)" if self.total else ""
        post = "".join(f", {k} {v}" for k, v in self._postfix.items())
        elapsed = time.monotonic() - self.start
        return f"{prefix}{done} {self.unit}{pct}{post}, {elapsed:.1f} s"

    def update(self, n: float = 1) -> None:
        """Advance by ``n``."""
        self.n += n
        if self._bar is not None:
            self._bar.update(n)
        elif self.logged:
            now = time.monotonic()
            due = self.n >= self._next_log and (self.total is None or self.n < self.total)
            if self.total is None and now - self._last_log_t >= LOG_EVERY_S:
                due = True
            if due:
                print(self._line(), file=self.file, flush=True)
                self._next_log = self._log_mark(self.n)
                self._last_log_t = now

    def set(self, n: float) -> None:
        """Set the count to ``n`` (for progress measured, not counted, e.g. strain)."""
        self.update(n - self.n)

    def set_postfix(self, **values: object) -> None:
        """Show ``key=value`` pairs after the bar or in the log lines (e.g. the current
        suction, as strings with their units)."""
        self._postfix = dict(values)
        if self._bar is not None:
            self._bar.set_postfix(values, refresh=False)

    def write(self, message: str) -> None:
        """Print a line without breaking the bar."""
        if self._bar is not None:
            self._bar.write(message, file=self.file)
        else:
            print(message, file=self.file, flush=True)

    def close(self, interrupted: bool = False) -> None:
        """Remove the bar and print the final line (once)."""
        if self.closed:
            return
        self.closed = True
        if self._bar is not None:
            self._bar.close()
        elapsed = time.monotonic() - self.start
        done = _num(self.n) + (f"/{_num(self.total)}" if self.total is not None else "")
        tail = ", interrupted" if interrupted else ""
        prefix = f"{self.desc}: " if self.desc else ""
        print(f"{prefix}{done} {self.unit} in {elapsed:.1f} s{tail}", file=self.file, flush=True)

    def __enter__(self) -> Progress:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:

        self.close(interrupted=exc_type is not None)
