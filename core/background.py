"""Work overlapped with the caller's: an iterator read ahead, calls run behind, each in one
background thread.

``resect solve-batch`` reads, solves and writes chunk after chunk.  The scanner, the solver and
the row writer are compiled code that releases the GIL, so on two or more cores the next chunk
can be read while this one is solved, and the last one written meanwhile: :func:`ahead` and
:class:`Behind`.  Order is kept (one worker thread each), an exception reaches the caller
where the item or the call would have, and neither leaves a thread running when it returns.
"""

from __future__ import annotations

from collections import deque
from concurrent.futures import ThreadPoolExecutor

_END = object()


def ahead(iterable, depth: int = 2):
    """Yield the items of ``iterable``, read up to ``depth`` items ahead in a background thread.

    An exception raised by the iterable is raised here, in the caller, after the items before
    it.  Stopping early (``close()``, a ``break``) cancels the reads not yet started and waits
    for the one running.

    >>> list(ahead(iter(range(5))))
    [0, 1, 2, 3, 4]
    """
    it = iter(iterable)
    pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="resect-ahead")
    try:
        pending = deque(pool.submit(next, it, _END) for _ in range(max(1, depth)))
        while True:
            item = pending.popleft().result()
            if item is _END:
                return
            pending.append(pool.submit(next, it, _END))
            yield item
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


class Behind:
    """Run ``fn(*args)`` calls in order in a background thread, at most ``depth`` queued.

    :meth:`call` returns at once unless ``depth`` calls are queued (then it waits for the
    oldest); the first exception of a call is raised by the next :meth:`call` or by
    :meth:`close`.  As a context manager it closes on exit: it waits for the queued calls (on an
    exception, without raising theirs over it).

    >>> out = []
    >>> with Behind(out.append) as behind:
    ...     for k in range(3):
    ...         behind.call(k)
    >>> out
    [0, 1, 2]
    """

    def __init__(self, fn, depth: int = 2):
        self.fn, self.depth = fn, max(1, depth)
        self.pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="resect-behind")
        self.pending = deque()

    def call(self, *args):
        while len(self.pending) >= self.depth:
            self.pending.popleft().result()
        self.pending.append(self.pool.submit(self.fn, *args))

    def close(self):
        """Wait for every queued call; raise the first exception among them."""
        try:
            while self.pending:
                self.pending.popleft().result()
        finally:
            self.pool.shutdown(wait=True, cancel_futures=True)

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        if exc_type is None:
            self.close()
        else:
            self.pool.shutdown(wait=True, cancel_futures=True)
        return False


__all__ = ["Behind", "ahead"]
