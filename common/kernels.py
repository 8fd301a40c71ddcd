"""Whether pedlab's hot paths run compiled, or as the numpy forms they are checked against.

Each hot path (the leg cut, the ray cast, leg detection, the leg filter, the background map,
the initiation's matching) has a numba kernel and keeps its numpy form as the reference; each
takes ``compiled=None``, which means :func:`use_compiled`. :func:`numpy_reference` switches
every one of them to its numpy form at once, for a whole run: the tests compare whole tracks,
and ``pedlab bench`` times before and after, in one process. This module does not import
numba: the kernels do, when first used.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

__all__ = ["compiled", "numpy_reference", "use_compiled"]

_NUMPY_ONLY = [False]


def use_compiled() -> bool:
    """Whether the hot paths run compiled (the default) rather than in numpy."""
    return not _NUMPY_ONLY[0]


def compiled(value: bool | None) -> bool:
    """A ``compiled=`` argument resolved: ``None`` follows :func:`use_compiled`."""
    return use_compiled() if value is None else bool(value)


@contextlib.contextmanager
def numpy_reference() -> Iterator[None]:
    """Within the block every hot path runs its numpy form (the reference of its kernel)."""
    before = _NUMPY_ONLY[0]
    _NUMPY_ONLY[0] = True
    try:
        yield
    finally:
        _NUMPY_ONLY[0] = before
