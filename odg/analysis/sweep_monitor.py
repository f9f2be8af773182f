"""One progress line for a running sweep, printed by a daemon thread of the main process.

The thread polls the sweep dir (:func:`odg.analysis.sweep_progress.count_progress`) every
``poll_s``. On a terminal it redraws one line in place (``\\r``, the cursor left at its start, so
a worker's printed line simply overwrites it and the next poll draws it again below); elsewhere
(a log file, a pipe, Slurm's output) it writes a new line when the counts changed and
``log_every_s`` passed since the last one, so logs stay readable. :meth:`SweepMonitor.stop`
prints the final line. The ETA's rate counts episodes run in this session from the first one
that ended (resumed and failed ones, and the start-up, are not in it).
"""

from __future__ import annotations

import sys
import threading
import time
from pathlib import Path
from typing import TextIO

from odg.analysis.sweep_progress import Progress, count_progress, progress_line


class SweepMonitor:
    """Polls ``sweep_dir`` for the job outcomes of ``session`` and prints the line to ``stream``
    (stderr); ``tty`` None: in place when the stream is a terminal."""

    def __init__(self, sweep_dir: str | Path, session: str | None, total: int | None, stream: TextIO | None = None,
                 poll_s: float = 2.0, log_every_s: float = 30.0, tty: bool | None = None):
        self.sweep_dir = Path(sweep_dir)
        self.session, self.total = session, total
        self.stream = stream if stream is not None else sys.stderr
        self.poll_s, self.log_every_s = float(poll_s), float(log_every_s)
        isatty = getattr(self.stream, "isatty", None)
        self.tty = bool(isatty and isatty()) if tty is None else tty
        self._cache: dict = {}
        self._stop = threading.Event()
        self._lock = threading.Lock()
        self._thread: threading.Thread | None = None
        self._t0 = time.monotonic()
        self._last: tuple[Progress | None, float] = (None, -float("inf"))
        self._stopped = False
        self._first_done: tuple[float, int] | None = None  # (elapsed, done) when episodes first ended

    def poll(self) -> Progress:
        return count_progress(self.sweep_dir, self.session, self.total, cache=self._cache)

    def start(self) -> "SweepMonitor":
        self._t0 = time.monotonic()
        self._tick()
        self._thread = threading.Thread(target=self._loop, name="odg-sweep-progress", daemon=True)
        self._thread.start()
        return self

    def _loop(self) -> None:
        while not self._stop.wait(self.poll_s):
            try:
                self._tick()
            except Exception:  # noqa: BLE001 - a progress line is never worth failing a sweep for
                pass

    def _tick(self, final: bool = False) -> None:
        with self._lock:
            try:
                p = self.poll()
            except OSError:  # the sweep dir on a flaky filesystem: try again at the next poll
                return
            now = time.monotonic()
            if self._first_done is None and p.done:
                self._first_done = (now - self._t0, p.done)
            text = progress_line(p, now - self._t0, self._first_done)
            if self.tty:
                out = "\r\033[K" + text + ("\n" if final else "\r")
            elif final or self._last[0] is None or (p != self._last[0] and now - self._last[1] >= self.log_every_s
                                                    and p.finished != p.total):  # all ended: the final line follows
                out = text + "\n"
            else:
                return
            self._last = (p, now)
            try:
                self.stream.write(out)
                self.stream.flush()
            except (OSError, ValueError):  # stream closed at interpreter exit
                pass

    def stop(self) -> None:
        """Stop polling and print the final line (once; later calls do nothing)."""
        if self._stopped:
            return
        self._stopped = True
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5.0)
        self._tick(final=True)
