"""Optional compiled kernels: :func:`njit` compiles with `numba <https://numba.pydata.org>`_ when it is installed
(``pip install 'flexifly[fast]'``; the ``bench`` and ``test`` extras include it) and is None without it, so that a
module keeps its numpy path as the fallback. Kernels are cached on disk by numba and give the same numbers as the
numpy code they stand in for (IEEE float operations in the same order, no fast-math), which the tests check. ``FLEXIFLY_NUMBA=0`` turns the kernels off."""

from __future__ import annotations

import os
from collections.abc import Callable
from types import ModuleType
from typing import Any

_numba: ModuleType | None = None
if (
    os.environ.get("FLEXIFLY_NUMBA", "1") != "0"
):  # "0": the numpy paths even with numba installed (not imported)
    try:
        import numba as _numba
    except ImportError:  # the numpy paths run instead
        _numba = None

HAVE_NUMBA = _numba is not None


def njit(fn: Callable[..., Any]) -> Callable[..., Any]:
    """``fn`` compiled (cached, releasing the GIL) when numba is installed, else ``fn`` itself (never called: the
    caller checks :data:`HAVE_NUMBA` and takes its numpy path)."""
    if _numba is None:
        return fn
    return _numba.njit(cache=True, nogil=True)(fn)
