"""Designs and solves shared between sessions by value: 30 students opening the page solve its default settings once.

A session's solve is a pure function of its settings (:data:`SOLVE_INPUTS`); a
:class:`~dashboard.state.Result` is never changed once made, but for its caches
of numbers derived on demand (``Result.extras``, a simulation's formed outputs),
which are the same for every session that asks.  So a solve of the same inputs
is looked up instead of repeated (a solve is ~10–30 ms of server CPU), from
the last few solves of the process.  A session with an uploaded road
file solves on its own (the file is its own object).
"""

from __future__ import annotations

import functools
import threading
import time
from collections import OrderedDict
from typing import Callable, Hashable

from model import ReadOnlyTruckParameters, TruckModel, TruckParameters, build_model

__all__ = ["SOLVE_INPUTS", "SharedSolves", "shared_solves", "solve_key", "shared_parameters", "shared_model"]


def shared_parameters(values: dict[str, float]) -> TruckParameters:
    """``TruckParameters(**values)``, validated and built once per distinct set of values, and shared.

    Building one validates every value (~4 ms); a server re-solving at each slider move asks for
    the same few sets again and again.  The shared instance is a
    :class:`~model.ReadOnlyTruckParameters`.  Invalid values raise ``ValueError`` as the
    constructor does, every time.
    """
    try:
        key = tuple(sorted(values.items()))
        hash(key)
    except TypeError:  # a value that is not a number: the constructor says which
        return TruckParameters(**values)
    return _shared_parameters(key)


@functools.lru_cache(maxsize=64)
def _shared_parameters(items: tuple) -> TruckParameters:
    return ReadOnlyTruckParameters(**dict(items))


def shared_model(parameters: TruckParameters, variant: str = "9dof") -> TruckModel:
    """:func:`model.build_model`, built once per distinct design and shared by every session asking for it.

    A TruckModel is not changed after it is built (its caches fill with values
    that depend on it alone), so the sessions that show the same design, or a
    slider move that changes only the road, share one model with its
    eigen-decomposition and discretizations.  Keeps the 64 designs used last.
    """
    return _shared_model(variant, tuple(sorted(parameters.values().items())))


@functools.lru_cache(maxsize=64)
def _shared_model(variant: str, values: tuple) -> TruckModel:
    return build_model(_shared_parameters(values), variant)  # the key is already sorted and hashable

#: The state's settings a solve reads (``SessionState.recompute`` depends on the same, and ``quantity``
#: chooses the traces it forms in advance).
SOLVE_INPUTS = ("variant_a", "variant_b", "model_a", "model_b", "road", "bump_height", "ramp_length", "plateau_length",
                "speed", "start_time", "road_class", "road_seed", "duration", "dt", "quantity")


def solve_key(state) -> Hashable | None:
    """What a solve of ``state`` depends on, by value; None when it cannot be shared (an uploaded road file)."""
    if state.road_csv is not None:
        return None
    return (tuple(sorted(state.values.items())), *(getattr(state, name) for name in SOLVE_INPUTS))


class SharedSolves:
    """The last ``size`` solves by their :func:`solve_key`; a solve's ``compute_ms`` is its own (done once)."""

    def __init__(self, size: int = 4):
        self.size = size
        self._results: OrderedDict = OrderedDict()
        self._lock = threading.Lock()
        self.hits = 0  #: solves looked up instead of repeated

    def solve(self, key: Hashable | None, solve: Callable[[], object]):
        """The result of ``solve()`` for ``key``: shared when solved before (``ValueError`` and the like propagate)."""
        if key is not None:
            with self._lock:
                result = self._results.get(key)
                if result is not None:
                    self._results.move_to_end(key)
                    self.hits += 1
                    return result
        started = time.perf_counter()
        result = solve()
        result.compute_ms = 1e3 * (time.perf_counter() - started)
        if key is not None:
            with self._lock:
                self._results[key] = result
                while len(self._results) > self.size:
                    self._results.popitem(last=False)
        return result

    def clear(self) -> None:
        with self._lock:
            self._results.clear()


#: The process's shared solves (every session of a served process).
shared_solves = SharedSolves()
