"""How an export uses the cores: one thread muxes (and drives x264's own threads), render
workers draw frames beside it, and OpenCV and BLAS run single-threaded inside the workers.

Measured on the 2-core machine (core.bench.render, 512 px): OpenCV's and OpenBLAS's thread
pools spin while they wait for work and the frames' arrays are small, so their threads cost
CPU (about a quarter of the pipeline's) and gain nothing; one render worker beside the muxing
thread beat two by 10-15% in wall time and 25% in CPU. Frames do not depend on any of this.
"""
from __future__ import annotations

import os
import threading
from contextlib import contextmanager

import cv2

_lock = threading.Lock()
_users = 0
_saved: tuple | None = None


def export_workers() -> int:
    """Render workers beside the muxing thread: the cores but one (at least one)."""
    return max(1, min(3, (os.cpu_count() or 2) - 1))


@contextmanager
def single_threaded_kernels():
    """OpenCV and BLAS on one thread each while any render runs; the previous settings come
    back when the last one ends (so two exports at once do not undo each other's)."""
    global _users, _saved
    with _lock:
        if _users == 0:
            limiter = _blas_limiter()
            _saved = (cv2.getNumThreads(), limiter)
            cv2.setNumThreads(1)
        _users += 1
    try:
        yield
    finally:
        with _lock:
            _users -= 1
            if _users == 0 and _saved is not None:
                threads, limiter = _saved
                cv2.setNumThreads(threads)
                if limiter is not None:
                    limiter.restore_original_limits()
                _saved = None


def _blas_limiter():
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # an optional nicety: without it BLAS keeps its threads
        return None
    return threadpool_limits(limits=1, user_api="blas")
