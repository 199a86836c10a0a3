"""A call repeated in a thread of its own while a block of code runs: the progress that
long commands print and that worker processes report."""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager


@contextmanager
def ticking(seconds: float, tick: Callable[[], None]) -> Iterator[None]:
    """Call `tick()` every `seconds` while the block runs (not at its start, and never
    after it has ended: the block's end waits for a tick in progress)."""
    stop = threading.Event()

    def repeat() -> None:
        while not stop.wait(seconds):
            tick()

    thread = threading.Thread(target=repeat, daemon=True)
    thread.start()
    try:
        yield
    finally:
        stop.set()
        thread.join()
