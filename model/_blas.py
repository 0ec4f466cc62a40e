"""Run the model's small dense linear algebra on one BLAS thread.

The matrices here are 16-20 states wide: waking OpenBLAS's thread pool for
them costs more than the arithmetic (measured on 2 cores: building and
discretizing a model 0.4 ms on one thread vs 2.3 ms on two).  The limit is
scoped to the decorated call; the caller's own BLAS setting is restored.
"""

from __future__ import annotations

import functools

from threadpoolctl import ThreadpoolController

_controller: ThreadpoolController | None = None


def single_blas_thread(fn):
    """Decorator: call ``fn`` with BLAS limited to one thread."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        global _controller
        if _controller is None:
            _controller = ThreadpoolController()
        with _controller.limit(limits=1, user_api="blas"):
            return fn(*args, **kwargs)

    return wrapper
