"""Cubic spline kernel on full support h (Monaghan; normalisation: docs/methods.md §1)."""
import math

from .jit import inline_njit, njit


@njit
def cubic_w(r, h):
    """W(r) in 3D, zero for r >= h."""
    q = r / h
    k = 8.0 / (math.pi * h * h * h)
    if q <= 0.5:
        return k * (6.0 * q * q * q - 6.0 * q * q + 1.0)
    if q <= 1.0:
        t = 1.0 - q
        return 2.0 * k * t * t * t
    return 0.0


@njit
def cubic_grad_factor(r, h):
    """Scalar f with ∇W(x) = f·x in 3D (zero at r < 1e-9 and r >= h)."""
    if r < 1e-9:
        return 0.0
    q = r / h
    if q > 1.0:
        return 0.0
    l = 48.0 / (math.pi * h * h * h)
    if q <= 0.5:
        return l * q * (3.0 * q - 2.0) / (r * h)
    t = 1.0 - q
    return -l * t * t / (r * h)


@inline_njit
def cubic_w_and_grad_factor(r, h):
    """(W(r), f) with the bits of cubic_w and cubic_grad_factor, written with selects instead
    of branches so that a loop over pairs vectorises (sqrt and / are correctly rounded in
    SIMD lanes too; no FMA contraction without fastmath)."""
    q = r / h
    t = 1.0 - q
    inner = q <= 0.5
    k = 8.0 / (math.pi * h * h * h)
    l = 48.0 / (math.pi * h * h * h)
    w = k * (6.0 * q * q * q - 6.0 * q * q + 1.0) if inner else 2.0 * k * t * t * t
    tiny = r < 1e-9
    f = (l * q * (3.0 * q - 2.0) if inner else -l * t * t) / ((1.0 if tiny else r) * h)
    outside = q > 1.0
    return (0.0 if outside else w), (0.0 if (tiny or outside) else f)


@njit
def cubic_w_2d(r, h):
    """W(r) in 2D."""
    q = r / h
    k = 40.0 / (7.0 * math.pi * h * h)
    if q <= 0.5:
        return k * (6.0 * q * q * q - 6.0 * q * q + 1.0)
    if q <= 1.0:
        t = 1.0 - q
        return 2.0 * k * t * t * t
    return 0.0


@njit
def cubic_grad_factor_2d(r, h):
    """Scalar f with ∇W(x) = f·x in 2D."""
    if r < 1e-9:
        return 0.0
    q = r / h
    if q > 1.0:
        return 0.0
    l = 240.0 / (7.0 * math.pi * h * h)
    if q <= 0.5:
        return l * q * (3.0 * q - 2.0) / (r * h)
    t = 1.0 - q
    return -l * t * t / (r * h)
