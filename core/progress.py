"""Progress of long stages: a tqdm bar (count, rate, ETA) on a terminal, plain lines otherwise.

``progress(items, total=..., desc=...)`` wraps an iterable (or is used as a context manager
with ``update()``); on a terminal (stderr is a TTY) it draws a tqdm bar that a heartbeat
thread refreshes every second, so a long single step still shows the elapsed time; when
stderr is not a terminal (CI, a log file) it prints a plain line ``[desc] 3/10 (30 %),
12 s, ETA 28 s`` whenever nothing at all (no log line, no other stage) was written for
``PLAIN_EVERY`` seconds, and, if it printed anything, a last line when done: no stage stays
silent for longer than ``PLAIN_EVERY`` seconds, and a quick stage prints nothing. ``stage(desc)`` is the same for work without a count.

Log lines written while a bar is shown go through :func:`write` (``tqdm.write``) so that
they do not break the bar. ``SHADEBENCH_PROGRESS=plain`` forces plain lines,
``SHADEBENCH_PROGRESS=off`` silences the bars (log lines stay).
"""
from __future__ import annotations

import os
import sys
import threading
import time

PLAIN_EVERY = 8.0  # seconds between plain progress lines
_last_output = [time.perf_counter()]  # when anything was last written (log line or progress)
_active: list = []  # the progress displays now shown, innermost last (only it beats)
_lock = threading.Lock()


def _mode() -> str:
    env = os.environ.get("SHADEBENCH_PROGRESS", "").lower()
    if env in ("plain", "off", "bar"):
        return env
    try:
        return "bar" if sys.stderr.isatty() else "plain"
    except (AttributeError, ValueError):
        return "plain"


def write(msg: str) -> None:
    """Print a log line to stderr without breaking a progress bar that is being drawn."""
    if _mode() == "bar":
        from tqdm import tqdm
        tqdm.write(msg, file=sys.stderr)
    else:
        with _lock:  # not in the middle of a heartbeat line
            print(msg, file=sys.stderr, flush=True)
    _last_output[0] = time.perf_counter()


def _clock(seconds: float) -> str:
    s = int(round(seconds))
    return f"{s // 60}:{s % 60:02d}" if s >= 60 else f"{s} s"


class _Plain:
    """Plain-line progress: a heartbeat line at most every PLAIN_EVERY seconds."""

    def __init__(self, total, desc, unit):
        self.total, self.desc, self.unit, self.n = total, desc, unit, 0
        self.t0 = time.perf_counter()
        self.printed = False
        self.note = ""

    def line(self) -> str:
        el = time.perf_counter() - self.t0
        if self.total:
            eta = el / self.n * (self.total - self.n) if self.n else None
            return (f"[{self.desc}] {self.n}/{self.total} {self.unit} ({100 * self.n / self.total:.0f} %),"
                    f" {_clock(el)}" + (f", ETA {_clock(eta)}" if eta is not None else "")
                    + (f" - {self.note}" if self.note else ""))
        done = f"{self.n} {self.unit}, " if self.n else "running, "
        return f"[{self.desc}] {done}{_clock(el)}" + (f" - {self.note}" if self.note else "")

    def beat(self):
        print(self.line(), file=sys.stderr, flush=True)
        self.printed = True
        _last_output[0] = time.perf_counter()

    def update(self, n=1):
        self.n += n

    def set_postfix_str(self, s, refresh=True):
        self.note = s

    def refresh(self):
        pass

    def close(self):
        if self.printed:
            el = time.perf_counter() - self.t0
            what = f"{self.n} {self.unit} " if self.n else ""
            with _lock:
                print(f"[{self.desc}] done: {what}in {_clock(el)}", file=sys.stderr, flush=True)
                _last_output[0] = time.perf_counter()


class Progress:
    """A progress display over ``iterable`` or driven by :meth:`update`; see the module."""

    def __init__(self, iterable=None, *, total=None, desc: str, unit: str = "items"):
        if total is None and iterable is not None and hasattr(iterable, "__len__"):
            total = len(iterable)
        self.iterable, self.mode = iterable, _mode()
        if self.mode == "bar":
            from tqdm import tqdm
            self.bar = tqdm(total=total, desc=desc, unit=f" {unit}", file=sys.stderr,
                            dynamic_ncols=True, leave=False)
        else:
            self.bar = _Plain(total, desc, unit)
        self._stop = threading.Event()
        self._thread = None
        with _lock:
            _active.append(self)
        if self.mode != "off":
            self._thread = threading.Thread(target=self._heartbeat, daemon=True)
            self._thread.start()

    def _heartbeat(self):
        """Bar: redraw every second (the elapsed time moves during a long step). Plain: a line
        when nothing at all was written for PLAIN_EVERY seconds (counting log lines and
        other stages), so consecutive quiet stages do not add up to a long silence."""
        last = time.perf_counter()
        while not self._stop.wait(0.25):
            now = time.perf_counter()
            try:
                if self.mode == "bar" and now - last >= 1.0:
                    last = now
                    self.bar.refresh()
                elif self.mode == "plain":
                    with _lock:  # one line at a time, from the innermost stage only
                        if _active and _active[-1] is self and now - _last_output[0] >= PLAIN_EVERY:
                            self.bar.beat()
            except Exception:  # a closed stream must not kill the work
                return

    def update(self, n: int = 1, note: str | None = None) -> None:
        if note is not None:
            self.bar.set_postfix_str(note, refresh=False)
        self.bar.update(n)

    def __iter__(self):
        try:
            for item in self.iterable:
                yield item
                self.update()
        finally:
            self.close()

    def close(self):
        with _lock:
            if self not in _active:  # already closed
                return
            _active.remove(self)
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=1)
            self._thread = None
        self.bar.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def progress(iterable=None, *, total=None, desc: str, unit: str = "items") -> Progress:
    """A :class:`Progress` display over ``iterable`` (or driven by ``update`` towards
    ``total``), labelled ``desc`` and counting ``unit``."""
    return Progress(iterable, total=total, desc=desc, unit=unit)


def stage(desc: str) -> Progress:
    """A stage without a count: ``with stage("kernel benchmark"): ...`` shows the elapsed time."""
    return Progress(None, total=None, desc=desc, unit="steps")
