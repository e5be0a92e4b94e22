"""SPH differential operators shared by diagnostics and turbulence models."""
from .jit import njit, pnjit, prange
from .neighbors import pair_gradient


@pnjit
def difference_curl(n, mass, rho, f, ff_start, ff_index, ff_grad, with_boundary, density0, vol_b,
                    f_b, fb_start, fb_index, fb_grad, out):
    """out_i = (1/ρ_i) [Σ_F m_j (f_i − f_j) × ∇W_ij + Σ_B ρ0 V_b (f_i − f_b) × ∇W_ib]  (eq. 6)."""
    ff_f, ff_xq, ff_xs, ff_periodic, ff_period, ff_wrap = ff_grad
    fb_f, fb_xq, fb_xs, fb_periodic, fb_period, fb_wrap = fb_grad
    for i in prange(n):
        cx = 0.0
        cy = 0.0
        cz = 0.0
        for k in range(ff_start[i], ff_start[i + 1]):
            j = ff_index[k]
            dx = f[i, 0] - f[j, 0]
            dy = f[i, 1] - f[j, 1]
            dz = f[i, 2] - f[j, 2]
            gx, gy, gz = pair_gradient(ff_f, ff_xq, ff_xs, i, j, k, ff_wrap,
                                       ff_periodic, ff_period)
            cx += mass * (dy * gz - dz * gy)
            cy += mass * (dz * gx - dx * gz)
            cz += mass * (dx * gy - dy * gx)
        if with_boundary:
            for k in range(fb_start[i], fb_start[i + 1]):
                b = fb_index[k]
                mb = density0 * vol_b[b]
                dx = f[i, 0] - f_b[b, 0]
                dy = f[i, 1] - f_b[b, 1]
                dz = f[i, 2] - f_b[b, 2]
                gx, gy, gz = pair_gradient(fb_f, fb_xq, fb_xs, i, b, k, fb_wrap,
                                           fb_periodic, fb_period)
                cx += mb * (dy * gz - dz * gy)
                cy += mb * (dz * gx - dx * gz)
                cz += mb * (dx * gy - dy * gx)
        inv = 1.0 / rho[i]
        out[i, 0] = cx * inv
        out[i, 1] = cy * inv
        out[i, 2] = cz * inv


@njit
def serial_sum(a, n):
    """Σ a[:n] in index order."""
    s = 0.0
    for i in range(n):
        s += a[i]
    return s
