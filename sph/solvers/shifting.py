"""Particle shifting: each step, a small move of every fluid particle down the gradient of its
concentration, which keeps a vortical flow's particles spread instead of clumping under
negative pressure (the tensile instability). Off by default; a scene without a free surface
turns it on (`solver.shifting`, docs/methods.md §1.11). Only positions move: velocities, the
spin ω and every model state stay with their particle."""
import math

from ..jit import inline_njit, pnjit, prange
from ..kernels import cubic_w
from ..neighbors import pair_gradient, pair_w


@inline_njit
def _add_concentration_gradient(i, start, index, f, xq, xs, periodic, period, wrap, vol,
                                support, w_d, tensile, power, gx, gy, gz):
    """(gx, gy, gz) + Σ_j V_j (1 + R (W_ij/W(d))^p) ∇W_ij over query i's run of one list (its
    grad unpacked), in list order: the fluid's and the walls' sums continue one accumulator."""
    for k in range(start[i], start[i + 1]):
        j = index[k]
        c = vol[j] * (1.0 + tensile * (pair_w(xq, xs, i, j, support, wrap, periodic,
                                              period) / w_d) ** power)
        dx, dy, dz = pair_gradient(f, xq, xs, i, j, k, wrap, periodic, period)
        gx += c * dx
        gy += c * dy
        gz += c * dz
    return gx, gy, gz


@pnjit
def shifting_displacement(n, vol, vol_b, support, spacing, coefficient, tensile, power,
                          max_shift, ff_start, ff_index, ff_grad, fb_start, fb_index, fb_grad,
                          out):
    """out_i = δr_i = −C d² Σ_j V_j (1 + R (W_ij/W(d))^p) ∇W_ij over the fluid (V_j = m/ρ_j)
    and boundary (V_b) neighbours, capped at |δr_i| ≤ max_shift (m). The sum is the gradient
    of the concentration Σ_j V_j W_ij (Lind et al. 2012, eq. 14) with the anti-clumping term
    of Sun et al. 2017 (R = tensile, p = power); D = C d² is a fixed diffusivity (C =
    coefficient). A particle of a uniform lattice has a zero sum and stays put."""
    f, xq, xs, periodic, period, wrap = ff_grad
    fb, xbq, xbs, bperiodic, bperiod, bwrap = fb_grad
    w_d = cubic_w(spacing, support)
    diffusivity = coefficient * spacing * spacing
    for i in prange(n):
        gx, gy, gz = _add_concentration_gradient(i, ff_start, ff_index, f, xq, xs, periodic,
                                                 period, wrap, vol, support, w_d, tensile,
                                                 power, 0.0, 0.0, 0.0)
        gx, gy, gz = _add_concentration_gradient(i, fb_start, fb_index, fb, xbq, xbs,
                                                 bperiodic, bperiod, bwrap, vol_b, support, w_d,
                                                 tensile, power, gx, gy, gz)
        sx, sy, sz = -diffusivity * gx, -diffusivity * gy, -diffusivity * gz
        size = math.sqrt(sx * sx + sy * sy + sz * sz)
        if size > max_shift:
            s = max_shift / size
            sx, sy, sz = s * sx, s * sy, s * sz
        out[i, 0] = sx
        out[i, 1] = sy
        out[i, 2] = sz


@pnjit
def apply_shift(n, x, shift, periodic, lo, period):
    """x += δr, wrapped into the periodic box on periodic axes."""
    for i in prange(n):
        for d in range(3):
            p = x[i, d] + shift[i, d]
            if periodic[d]:
                p = lo[d] + (p - lo[d]) % period[d]
            x[i, d] = p
