"""The closed-form stopping continuation of the capturability certificate (:func:`~.terminal.polynomial_rows`),
compiled (numba, through :func:`baloco.conic.compile_kernels`), so that every method's certificate loads it with
:func:`~.registry.prepare`."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..conic import compile_kernels, kernel


@kernel
def quartic(
    start: NDArray[np.float64],
    velocity: NDArray[np.float64],
    b: NDArray[np.float64],
    c: NDArray[np.float64],
    d: NDArray[np.float64],
    s: NDArray[np.float64],
    s2: NDArray[np.float64],
    s3: NDArray[np.float64],
    s4: NDArray[np.float64],
    duration: float,
    squared: float,
    com: NDArray[np.float64],
    speed: NDArray[np.float64],
    acceleration: NDArray[np.float64],
) -> None:
    """Fill ``com``, ``speed`` and ``acceleration`` ``(n, 3)`` with x0 + v0 t + p(s) and its derivatives at the
    samples ``s`` ``(n, 1)`` and their powers, ``squared`` the duration's square (compiled; numpy's broadcast
    arithmetic, in the same order)."""
    for i in range(len(s)):
        si, si2, si3, si4 = s[i, 0], s2[i, 0], s3[i, 0], s4[i, 0]
        for k in range(3):
            com[i, k] = start[k] + velocity[k] * (si * duration) + b[k] * si2 + c[k] * si3 + d[k] * si4
            speed[i, k] = velocity[k] + (2 * b[k] * si + 3 * c[k] * si2 + 4 * d[k] * si3) / duration
            acceleration[i, k] = (2 * b[k] + 6 * c[k] * si + 12 * d[k] * si2) / squared


def load_kernels() -> None:
    """Compile the kernel (or load it from numba's disk cache) now, once per process."""
    if not _loaded:
        compile_kernels()
        one, rows, zero = np.ones((2, 1)), np.zeros((2, 3)), np.zeros(3)
        quartic(zero, zero, zero, zero, zero, one, one, one, one, 1.0, 1.0, rows, rows, rows)
        _loaded.append(True)


_loaded: list[bool] = []
