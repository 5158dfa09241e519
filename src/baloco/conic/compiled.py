"""Compiled kernels: functions written in plain numpy-and-loops Python, compiled by numba on first use.

:func:`kernel` registers a function; :func:`compile_kernels` binds every registered function to its numba
dispatcher (no Python objects, cached on disk) in the modules that name it. It is called before a kernel
first runs, so that importing baloco does not load numba (60 MB of resident memory) for a caller who never
needs it. Any layer may register its own kernels (the methods' transcriptions do).
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import Any, Literal, TypeVar

import numpy as np
from numpy.typing import NDArray

F = TypeVar("F", bound=Callable[..., Any])

Floats = NDArray[np.float64]
Ints = NDArray[np.int64]
U = np.uint64  # indices as unsigned integers: numba then skips the wraparound of negative ones (2x faster)


KERNELS: list[Callable[..., Any]] = []
"""Every registered kernel, as written (plain Python until compiled)."""
INLINED: set[int] = set()  # ids of the kernels inlined into their callers (:func:`inlined_kernel`)
compiled: list[int] = [0]  # how many of KERNELS have a dispatcher
DISPATCHERS: dict[int, Any] = {}  # id of a kernel as written -> its numba dispatcher


def kernel(function: F) -> F:
    """Register ``function`` for compilation by :func:`compile_kernels` (numba is imported only then)."""
    KERNELS.append(function)
    return function


def inlined_kernel(function: F) -> F:
    """Register ``function`` as a :func:`kernel` that numba inlines into every compiled caller.

    For small per-cone helpers called once per cone: as a call, each costs more than its arithmetic
    (measured at K = 1995: the scaling 1.2x and the corrector 1.5x faster inlined), and LLVM does not inline
    it by itself.
    """
    INLINED.add(id(function))
    return kernel(function)


def compile_kernels() -> None:
    """Bind every kernel to its numba dispatcher (no Python objects, cached on disk) in the modules that name it.

    Compilation itself happens at each kernel's first call (or is loaded from numba's cache). A kernel
    registered after the first call is bound at the next one.
    """
    if compiled[0] == len(KERNELS):
        return
    import numba

    for f in KERNELS[compiled[0] :]:
        inline: Literal["always", "never"] = "always" if id(f) in INLINED else "never"
        DISPATCHERS[id(f)] = numba.njit(cache=True, nogil=True, error_model="numpy", inline=inline)(f)
    for module in {sys.modules[f.__module__] for f in KERNELS}:
        for name, value in list(vars(module).items()):
            if id(value) in DISPATCHERS:
                setattr(module, name, DISPATCHERS[id(value)])
    compiled[0] = len(KERNELS)
