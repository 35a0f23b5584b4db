"""A small thread pool for independent numba kernels that release the GIL (``nogil``).

Results never depend on the thread count: work is split into a fixed number of parts
whatever the pool's size, and the parts are combined in their order. ``NUMBA_NUM_THREADS=1``
(or one CPU) runs the parts one after the other in the calling thread.
"""

from __future__ import annotations

import os

_POOL: list = []


def threads() -> int:
    """Worker threads: 2 at most, 1 with ``NUMBA_NUM_THREADS=1`` or one CPU."""
    import numba

    return max(1, min(2, int(numba.config.NUMBA_NUM_THREADS), os.cpu_count() or 1))


def map_ordered(func, items, n_threads: int | None = None) -> list:
    """``[func(x) for x in items]``, on up to :func:`threads` threads, in order."""
    n = threads() if n_threads is None else n_threads
    items = list(items)
    if n < 2 or len(items) < 2:
        return [func(x) for x in items]
    if not _POOL:
        from concurrent.futures import ThreadPoolExecutor

        _POOL.append(ThreadPoolExecutor(max_workers=2, thread_name_prefix="evolve"))
    return list(_POOL[0].map(func, items))
