"""Numba compilation flags in one place."""
import numba

# Module-level kernels only: the disk cache silently skips closures and jitclasses.
njit = numba.njit(cache=True, fastmath=False)
pnjit = numba.njit(cache=True, fastmath=False, parallel=True)
# Inlined into the caller's Numba IR, so a loop calling it can still be vectorised.
inline_njit = numba.njit(cache=True, fastmath=False, inline="always")
prange = numba.prange


def set_threads(n):
    """Set Numba's thread count (None leaves the default)."""
    if n is not None:
        numba.set_num_threads(int(n))
    return numba.get_num_threads()
