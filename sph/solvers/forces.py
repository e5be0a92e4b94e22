"""Non-pressure terms and time integration."""
import math

from ..jit import njit, pnjit, prange
from ..neighbors import pair_offset


@pnjit
def set_gravity(n, gravity, a):
    """a_i = g."""
    for i in prange(n):
        a[i, 0] = gravity[0]
        a[i, 1] = gravity[1]
        a[i, 2] = gravity[2]


@pnjit
def particle_volumes(n, mass, rho, vol):
    """V_i = m/ρ_i."""
    for i in prange(n):
        vol[i] = mass / rho[i]


@pnjit
def add_viscosity(n, x, v, vol, nu, support, ff_start, ff_index, ff_grad, periodic, period, a):
    """a_i += 2(d+2) ν Σ_j V_j (v_ij·x_ij)/(|x_ij|² + 0.01h²) ∇W_ij, d = 3, V_j = m/ρ_j (vol)."""
    c = 10.0 * nu
    eps = 0.01 * support * support
    wrap = periodic[0] or periodic[1] or periodic[2]
    ff_f = ff_grad[0]                      # ∇W_ij = f_k x_ij (NeighborList.grad)
    for i in prange(n):
        ax = 0.0
        ay = 0.0
        az = 0.0
        for k in range(ff_start[i], ff_start[i + 1]):
            j = ff_index[k]
            dx, dy, dz = pair_offset(x, i, x, j, wrap, periodic, period)
            vx = (v[i, 0] - v[j, 0]) * dx + (v[i, 1] - v[j, 1]) * dy + (v[i, 2] - v[j, 2]) * dz
            s = vol[j] * vx / (dx * dx + dy * dy + dz * dz + eps) * ff_f[k]   # ∇W = f_k x_ij
            ax += s * dx
            ay += s * dy
            az += s * dz
        a[i, 0] += c * ax
        a[i, 1] += c * ay
        a[i, 2] += c * az


@pnjit
def advance_velocity(n, v, a, dt):
    """v* = v + Δt a."""
    for i in prange(n):
        v[i, 0] += dt * a[i, 0]
        v[i, 1] += dt * a[i, 1]
        v[i, 2] += dt * a[i, 2]


@pnjit
def advance_position(n, x, v, dt, periodic, lo, period):
    """x += Δt v, wrapped into the periodic box on periodic axes."""
    for i in prange(n):
        for d in range(3):
            p = x[i, d] + dt * v[i, d]
            if periodic[d]:
                p = lo[d] + (p - lo[d]) % period[d]
            x[i, d] = p


@pnjit
def speed_squared(n, v, out):
    """out_i = |v_i|²."""
    for i in prange(n):
        out[i] = v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1] + v[i, 2] * v[i, 2]


@pnjit
def predicted_speed_squared(n, v, a, dt, out):
    """out_i = |v_i + Δt a_i|² (the CFL speed: the velocity the step is about to reach)."""
    for i in prange(n):
        x = v[i, 0] + dt * a[i, 0]
        y = v[i, 1] + dt * a[i, 1]
        z = v[i, 2] + dt * a[i, 2]
        out[i] = x * x + y * y + z * z


@njit
def serial_max(a, n):
    """max of a[:n] (0 if empty); NaN propagates."""
    m = 0.0
    for i in range(n):
        if a[i] > m or math.isnan(a[i]):
            m = a[i]
            if math.isnan(m):
                return m
    return m
