"""Progress bars for long calls: ``progress=True`` of :meth:`mikp.Robot.solve_batch` and
:meth:`mikp.Robot.plan` becomes a :class:`Bar` (a tqdm bar on stderr, from the ``viz`` extra);
the bindings call :func:`callback` to turn the keyword into a ``(done, total)`` callable."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from typing import Any


class Bar:
    """A ``(done, total)`` callback drawing a tqdm bar, made at the first call (when the total
    is known) and closed when ``done`` reaches it or :meth:`close` is called."""

    def __init__(self, desc: str, unit: str, *, delay: float = 0.0, optional: bool = False) -> None:
        """``delay``: seconds from now before the bar appears (work done sooner shows none;
        counted from here, not from the first call, which comes after the first piece of work:
        a one-step plan of ten seconds shows its bar); ``optional``: without tqdm, show nothing
        instead of raising ``ImportError``."""
        self.desc, self.unit, self.delay, self.optional = desc, unit, delay, optional
        self._made = time.monotonic()
        self._bar: Any = None
        self._closed = False

    def __call__(self, done: int, total: int) -> None:
        if self._closed:
            return
        if self._bar is None:
            try:
                from tqdm import tqdm  # type: ignore[import-untyped]
            except ImportError as exc:
                if self.optional:
                    self._closed = True
                    return
                raise ImportError("progress=True needs tqdm: pip install 'mikp[viz]'") from exc
            left = max(0.0, self.delay - (time.monotonic() - self._made))
            self._bar = tqdm(total=total, desc=self.desc, unit=self.unit, file=sys.stderr, dynamic_ncols=True, delay=left)
        self._bar.update(done - self._bar.n)
        if done >= total:
            self.close()

    def close(self) -> None:
        """Ends the bar (where it got to: a plan that failed early stops short)."""
        if self._bar is not None and not self._closed:
            self._bar.close()
        self._closed = True


def callback(progress: object, desc: str, unit: str) -> Callable[[int, int], object] | None:
    """The ``(done, total)`` callable for a ``progress`` keyword: ``None`` or ``False`` for
    none, ``True`` for a :class:`Bar`, a callable as it is; anything else is a TypeError."""
    if progress is None or progress is False:
        return None
    if progress is True:
        return Bar(desc, unit)
    if callable(progress):
        return progress
    raise TypeError(f"progress must be True, False, None or a callable (done, total), got {type(progress).__name__}")
