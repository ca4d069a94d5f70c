"""A progress bar with ETA for long runs (tqdm underneath).

``Progress(total, desc)`` draws a bar on ``file`` (stderr) when it is a terminal and
``quiet`` is false; otherwise it draws nothing while running. Either way ``close`` (or
leaving the ``with`` block) prints one final line, ``"<desc>: <n>/<total> <unit> in
<elapsed> s"`` (plus ``, interrupted`` when the block raised), so logs of batch runs and
of ``--quiet`` runs still say how far a run got and how long it took.
"""

from __future__ import annotations

import sys
import time
from typing import IO

__all__ = ["Progress"]


def _isatty(f) -> bool:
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
        file: IO | None = None,
        initial: float = 0,
    ):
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

    def update(self, n: float = 1) -> None:
        """Advance by ``n``."""
        self.n += n
        if self._bar is not None:
            self._bar.update(n)

    def set(self, n: float) -> None:
        """Set the count to ``n`` (for progress measured, not counted, e.g. strain)."""
        self.update(n - self.n)

    def set_postfix(self, **values) -> None:
        """Show ``key=value`` pairs after the bar (e.g. the current suction)."""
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
        done = f"{self.n:g}" + (f"/{self.total:g}" if self.total is not None else "")
        tail = ", interrupted" if interrupted else ""
        prefix = f"{self.desc}: " if self.desc else ""
        print(f"{prefix}{done} {self.unit} in {elapsed:.1f} s{tail}", file=self.file, flush=True)

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        self.close(interrupted=exc_type is not None)
