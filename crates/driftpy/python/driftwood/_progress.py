"""The text progress bar of ``Simulation.run(progress=True)``."""

from __future__ import annotations

import sys
import time
from typing import TextIO

from ._core import Progress


class TextBar:
    """Progress of a run on ``stream`` (default stderr).

    On a terminal: one line ``[#####.....]  t = 12.00 / 60.00 s  340 steps/s  ETA 3 s``,
    redrawn at most every ``interval`` seconds and ended when the run reaches its end.
    Otherwise (a log file, a notebook's captured stream): a plain line every 10 % of the run
    or every 5 s, as the CLI prints.
    """

    def __init__(self, stream: TextIO | None = None, width: int = 30, interval: float = 0.1) -> None:
        self.stream = stream if stream is not None else sys.stderr
        self.width = width
        self.interval = interval
        isatty = getattr(self.stream, "isatty", None)
        self.tty = bool(isatty and isatty())
        self._last_draw = float("-inf")
        self._last_fraction = float("-inf")

    def __call__(self, p: Progress) -> None:
        now = time.monotonic()
        done = p.fraction >= 1.0
        if self.tty:
            due = now - self._last_draw >= self.interval
        else:
            due = now - self._last_draw >= 5.0 or p.fraction - self._last_fraction >= 0.1
        if not (done or due):
            return
        self._last_draw, self._last_fraction = now, p.fraction
        # The rate and the ETA of this run, from the steps and the wall time the run itself
        # counts (right from the first line).
        wall = p.run_wall_time
        rate = f"{p.steps_per_s:.0f} steps/s" if wall > 0 else "- steps/s"
        eta = f"{wall * (1.0 - p.fraction) / p.fraction:.0f} s" if p.fraction > 0 else "-"
        status = f"t = {p.time:.2f} / {p.end_time:.2f} s  {rate}  ETA {eta}"
        if self.tty:
            filled = int(round(p.fraction * self.width))
            self.stream.write(f"\r[{'#' * filled}{'.' * (self.width - filled)}]  {status} ")
            if done:
                self.stream.write("\n")
        else:
            self.stream.write(status + "\n")
        self.stream.flush()
