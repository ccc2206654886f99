"""numba kernels compiled on their first call (the renderer's passes, the fine-tuning's hue
shift): importing a module that holds them stays as cheap as without numba."""

from __future__ import annotations

import functools
import warnings
from importlib.util import find_spec


def try_numba() -> bool:
    """Whether an installed numba imports (one too old for this numpy, say, does not: then
    a warning, and the callers take their torch or numpy path)."""
    try:
        import numba  # noqa: F401
    except Exception as exc:  # noqa: BLE001 - any failure to import means no kernels
        warnings.warn(f"numba does not import ({exc}); arl runs its kernels' torch and numpy paths", stacklevel=2)
        return False
    return True


@functools.cache
def numba_imports() -> bool:
    """Whether numba is installed and imports, asked once per process."""
    return find_spec("numba") is not None and try_numba()


def compiled(fn):
    """``fn`` compiled by numba on its first call (cached on disk by numba); the plain
    function stays as ``.py_func``."""
    jitted = None

    def call(*args):
        nonlocal jitted
        if jitted is None:
            import numba

            jitted = numba.njit(cache=True, nogil=True)(fn)
        return jitted(*args)
    call.__name__, call.__doc__, call.py_func = fn.__name__, fn.__doc__, fn
    return call
