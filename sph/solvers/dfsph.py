"""DFSPH (Bender & Koschier 2015/2017): densities, factors, and one relaxed Jacobi solver
shared by the divergence-free and the constant-density solve (docs/methods.md §1, appendix).

Densities are normalised by ρ0; fluid volumes are V = m/ρ0, boundary volumes V_b (Akinci).
The unknown k is κ = p/ρ² premultiplied by Δt (divergence) or Δt² (density).
"""
from ..jit import inline_njit, njit, pnjit, prange
from ..neighbors import pair_offset


@pnjit
def compute_density(n, mass, ff_start, ff_w_sum, fb_start, fb_w_sum, density0, rho,
                    n_neighbors):
    """ρ_i = m [W(0) + Σ_j W_ij] + ρ0 Σ_b V_b W_ib, from the sums the lists' builds kept
    (NeighborList.w_sum, each in list order); also the neighbour count."""
    for i in prange(n):
        rho[i] = mass * ff_w_sum[i] + density0 * fb_w_sum[i]
        n_neighbors[i] = (ff_start[i + 1] - ff_start[i]) + (fb_start[i + 1] - fb_start[i])


@inline_njit
def pair_divergence(c, v, i, u, j, dx, dy, dz):
    """c (v_i − u_j)·x_ij, c = w f_k: one pair's term w (v_i − u_j)·∇W_ij of Dρ̂/Dt (u: the
    fluid's or the walls' v)."""
    return c * ((v[i, 0] - u[j, 0]) * dx + (v[i, 1] - u[j, 1]) * dy + (v[i, 2] - u[j, 2]) * dz)


@pnjit
def compute_factors(n, vol, ff_start, ff_index, ff_grad, fb_start, fb_index, fb_vol, fb_grad,
                    factor, grad_sum, with_divergence, v, v_b, div):
    """α_i = 1 / (|G_i|² + Σ_F |V_j ∇W_ij|²), zero if the sum ≤ 1e-5, with
    G_i = Σ_F V_j ∇W_ij + Σ_B V_b ∇W_ib, kept in grad_sum for the Jacobi passes.
    with_divergence: also div_i of v (velocity_divergence's bits) from the same pair loops.
    As in every pass here, a pair term multiplies its scalars first and then the offset:
    V_j ∇W_ij = (V_j f_k) x_ij (∇W_ij = f_k x_ij, NeighborList)."""
    ff_f, ff_xq, ff_xs, ff_periodic, ff_period, ff_wrap = ff_grad
    fb_f, fb_xq, fb_xs, fb_periodic, fb_period, fb_wrap = fb_grad
    for i in prange(n):
        gx = 0.0
        gy = 0.0
        gz = 0.0
        sq = 0.0
        d = 0.0
        for k in range(ff_start[i], ff_start[i + 1]):
            j = ff_index[k]
            dx, dy, dz = pair_offset(ff_xq, i, ff_xs, j, ff_wrap, ff_periodic, ff_period)
            c = vol * ff_f[k]
            ax = c * dx
            ay = c * dy
            az = c * dz
            gx += ax
            gy += ay
            gz += az
            sq += ax * ax + ay * ay + az * az
            if with_divergence:
                d += pair_divergence(c, v, i, v, j, dx, dy, dz)
        for k in range(fb_start[i], fb_start[i + 1]):
            b = fb_index[k]
            dx, dy, dz = pair_offset(fb_xq, i, fb_xs, b, fb_wrap, fb_periodic, fb_period)
            c = fb_vol[k] * fb_f[k]
            gx += c * dx
            gy += c * dy
            gz += c * dz
            if with_divergence:
                d += pair_divergence(c, v, i, v_b, b, dx, dy, dz)
        s = gx * gx + gy * gy + gz * gz + sq
        factor[i] = 1.0 / s if s > 1e-5 else 0.0
        grad_sum[i, 0] = gx
        grad_sum[i, 1] = gy
        grad_sum[i, 2] = gz
        if with_divergence:
            div[i] = d


@pnjit
def fluid_divergence(n, vol, v, ff_start, ff_index, ff_grad, div):
    """div_i = Σ_F V_j v_ij·∇W_ij (the fluid part of velocity_divergence)."""
    ff_f, ff_xq, ff_xs, ff_periodic, ff_period, ff_wrap = ff_grad
    for i in prange(n):
        s = 0.0
        for k in range(ff_start[i], ff_start[i + 1]):
            j = ff_index[k]
            dx, dy, dz = pair_offset(ff_xq, i, ff_xs, j, ff_wrap, ff_periodic, ff_period)
            s += pair_divergence(vol * ff_f[k], v, i, v, j, dx, dy, dz)
        div[i] = s


@pnjit
def add_wall_divergence(n, v, fb_start, fb_index, fb_grad, fb_vol, v_b, div):
    """div_i += Σ_B V_b (v_i − v_b)·∇W_ib, continuing each fluid sum in order."""
    fb_f, fb_xq, fb_xs, fb_periodic, fb_period, fb_wrap = fb_grad
    for i in prange(n):
        s = div[i]
        for k in range(fb_start[i], fb_start[i + 1]):
            b = fb_index[k]
            dx, dy, dz = pair_offset(fb_xq, i, fb_xs, b, fb_wrap, fb_periodic, fb_period)
            s += pair_divergence(fb_vol[k] * fb_f[k], v, i, v_b, b, dx, dy, dz)
        div[i] = s


def velocity_divergence(n, vol, v, ff_start, ff_index, ff_grad, fb_start, fb_index, fb_grad,
                        fb_vol, v_b, div):
    """div_i = Σ_F V_j v_ij·∇W_ij + Σ_B V_b (v_i − v_b)·∇W_ib  (= Dρ̂/Dt, >0 compressing).
    Two kernels, the wall sum continuing the fluid one (the bits of one loop): one prange
    kernel holding both loops ran ~30 % slower at 97k (benchmarks/README.md)."""
    fluid_divergence(n, vol, v, ff_start, ff_index, ff_grad, div)
    add_wall_divergence(n, v, fb_start, fb_index, fb_grad, fb_vol, v_b, div)


@pnjit
def divergence_source(n, div, n_neighbors, min_neighbors, tension, source):
    """Source of the divergence solve: Dρ̂/Dt clamped ≥ 0 (unless tension), zero for sparse
    particles."""
    for i in prange(n):
        s = div[i]
        if (s < 0.0 and not tension) or n_neighbors[i] < min_neighbors:
            s = 0.0
        source[i] = s


@pnjit
def density_source(n, rho, density0, dt, div, source):
    """Source of the density solve: ρ̂_adv − 1, ρ̂_adv = ρ̂ + Δt Dρ̂/Dt, unclamped as in the
    reference (an under-dense particle lowers its own κ; the κ ≥ 0 clamp keeps pressure
    repulsive unless tension is allowed)."""
    for i in prange(n):
        r = rho[i] / density0 + dt * div[i]
        source[i] = r - 1.0


# Warm-start caps of the reference implementation, on the Δt-independent stored values
# κ_v·Δt (divergence) and κ·Δt² (density): a particle that stopped compressing starts at 0,
# one that compresses at half its last value, capped (a rare spike does not carry over).
DIVERGENCE_WARM_START_CAP = 0.5
DENSITY_WARM_START_CAP = 0.00025


@pnjit
def warm_start(n, stored, source, cap, tension, k):
    """k_i = ½ min(stored_i, cap) where the source compresses (> 0), else 0; with tension
    (periodic boxes, κ of either sign) ½ stored_i everywhere. stored: the last solve's k."""
    for i in prange(n):
        s = stored[i]
        if tension:
            k[i] = 0.5 * s
        elif source[i] > 0.0:
            k[i] = 0.5 * (s if s < cap else cap)
        else:
            k[i] = 0.0


@pnjit
def pressure_velocity(n, vol, k, ff_start, ff_index, ff_grad, grad_sum, dv):
    """dv_i = −Σ_F V_j (k_i + k_j) ∇W_ij − Σ_B V_b k_i ∇W_ib (boundaries mirror k_i),
    evaluated as −(k_i G_i + V Σ_F k_j ∇W_ij) with G_i = grad_sum_i (compute_factors)."""
    ff_f, ff_xq, ff_xs, ff_periodic, ff_period, ff_wrap = ff_grad
    for i in prange(n):
        ax = 0.0
        ay = 0.0
        az = 0.0
        for m in range(ff_start[i], ff_start[i + 1]):
            j = ff_index[m]
            dx, dy, dz = pair_offset(ff_xq, i, ff_xs, j, ff_wrap, ff_periodic, ff_period)
            c = k[j] * ff_f[m]                 # k_j ∇W_ij = (k_j f_m) x_ij
            ax += c * dx
            ay += c * dy
            az += c * dz
        ki = k[i]
        dv[i, 0] = -(ki * grad_sum[i, 0] + vol * ax)
        dv[i, 1] = -(ki * grad_sum[i, 1] + vol * ay)
        dv[i, 2] = -(ki * grad_sum[i, 2] + vol * az)


@pnjit
def jacobi_update(n, vol, dv, ff_start, ff_index, ff_grad, grad_sum, source, factor, k, error,
                  relax, tension, k_prev, omega):
    """(A k)_i = Σ_F V_j (dv_i − dv_j)·∇W_ij + Σ_B V_b dv_i·∇W_ib, evaluated as
    dv_i·G_i − V Σ_F dv_j·∇W_ij; residual r = −s − A k; error_i = max(−r, 0);
    k_i ← max(k_i − relax·α_i·r, 0). With tension: |r| and no clamp. omega ≠ 1: the
    Chebyshev step k_i ← max(ω (k̂_i − k_prev_i) + k_prev_i, 0) of the relaxed update k̂,
    and k_prev_i ← the k_i this update started from (omega = 1: k_prev is not touched).
    Two loops: the pair sums (into error), then the updates; one loop holding both ran ~10 %
    slower (its pair loop compiled worse)."""
    ff_f, ff_xq, ff_xs, ff_periodic, ff_period, ff_wrap = ff_grad
    for i in prange(n):
        nb = 0.0
        for m in range(ff_start[i], ff_start[i + 1]):
            j = ff_index[m]
            dx, dy, dz = pair_offset(ff_xq, i, ff_xs, j, ff_wrap, ff_periodic, ff_period)
            nb += ff_f[m] * (dv[j, 0] * dx + dv[j, 1] * dy + dv[j, 2] * dz)   # dv_j·∇W_ij
        error[i] = nb                      # Σ_F dv_j·∇W_ij until the update below
    for i in prange(n):
        ak = dv[i, 0] * grad_sum[i, 0] + dv[i, 1] * grad_sum[i, 1] + dv[i, 2] * grad_sum[i, 2] \
            - vol * error[i]
        r = -source[i] - ak
        kn = k[i] - relax * factor[i] * r
        if tension:
            error[i] = abs(r)
        else:
            error[i] = -r if r < 0.0 else 0.0
            kn = kn if kn > 0.0 else 0.0
        if omega != 1.0:
            kp = k_prev[i]
            k_prev[i] = k[i]
            kn = omega * (kn - kp) + kp
            if not tension and kn < 0.0:
                kn = 0.0
        k[i] = kn


@njit
def serial_mean_max(a, n):
    """Mean and max of a[:n], serial (thread-count independent)."""
    s = 0.0
    m = 0.0
    for i in range(n):
        s += a[i]
        if a[i] > m:
            m = a[i]
    return (s / n if n > 0 else 0.0), m


@pnjit
def add_scaled(n, v, dv, scale):
    """v += scale·dv."""
    for i in prange(n):
        v[i, 0] += scale * dv[i, 0]
        v[i, 1] += scale * dv[i, 1]
        v[i, 2] += scale * dv[i, 2]


@pnjit
def scale_into(n, src, scale, dst):
    """dst = scale·src."""
    for i in prange(n):
        dst[i] = scale * src[i]


@njit
def remove_mean(a, n):
    """a[:n] -= mean(a[:n]) (serial): with tension in a periodic box the constant mode of the
    source cannot be satisfied (A has constants in its null space), so it is projected out."""
    s = 0.0
    for i in range(n):
        s += a[i]
    m = s / n if n > 0 else 0.0
    for i in range(n):
        a[i] -= m


def chebyshev_omega(iteration, rho, previous):
    """ω of a Chebyshev semi-iteration's iteration (1-based) for a spectral radius ρ of the
    relaxed Jacobi iteration: 1, then 2/(2 − ρ²), then 4/(4 − ρ² ω_previous)."""
    if rho <= 0.0 or iteration == 1:
        return 1.0
    if iteration == 2:
        return 2.0 / (2.0 - rho * rho)
    return 4.0 / (4.0 - rho * rho * previous)


def jacobi_solve(st, source, k, tolerance, min_iter, max_iter, tension, rho=0.0):
    """Iterate k until the average error ≤ tolerance; leaves dv for the final k in st.dv.
    rho > 0: Chebyshev-accelerated (the estimate ρ of the relaxed iteration's spectral
    radius); 0: plain relaxed Jacobi, as the reference implementation.
    Returns (iterations, average error, max error) of the last checked iterate."""
    n = st.n
    ff = st.ff
    it = 0
    avg = mx = 0.0
    omega = 1.0
    if tension and st.periodic.all():
        remove_mean(source, n)
    if rho > 0.0:
        scale_into(n, k, 1.0, st.k_prev)
    while it < max_iter:
        pressure_velocity(n, st.vol, k, ff.start, ff.index, ff.grad, st.grad_sum, st.dv)
        omega = chebyshev_omega(it + 1, rho, omega)
        jacobi_update(n, st.vol, st.dv, ff.start, ff.index, ff.grad, st.grad_sum, source,
                      st.factor, k, st.error, 0.5, tension, st.k_prev, omega)
        it += 1
        avg, mx = serial_mean_max(st.error, n)
        if it >= min_iter and avg <= tolerance:
            break
    pressure_velocity(n, st.vol, k, ff.start, ff.index, ff.grad, st.grad_sum, st.dv)
    return it, avg, mx


def divergence_solve(st, p, div_current=False):
    """Make v divergence-free (docs/methods.md, appendix); warm start: half the last κ, capped.
    div_current: st.div already holds Dρ̂/Dt of this v (compute_factors with_divergence)."""
    n = st.n
    ff, fb = st.ff, st.fb
    if not div_current:
        velocity_divergence(n, st.vol, st.v, ff.start, ff.index, ff.grad, fb.start, fb.index,
                            fb.grad, fb.source_weight, st.v_b, st.div)
    divergence_source(n, st.div, st.n_neighbors, 20, p["allow_tension"], st.source)
    warm_start(n, st.warm_div, st.source, DIVERGENCE_WARM_START_CAP, p["allow_tension"],
               st.k)
    it, avg, mx = jacobi_solve(st, st.source, st.k, p["divergence_tolerance"] / st.dt,
                               p["divergence_min_iterations"], p["divergence_max_iterations"],
                               p["allow_tension"], p["chebyshev_rho"])
    add_scaled(n, st.v, st.dv, 1.0)
    scale_into(n, st.k, 1.0, st.warm_div)              # κ_v·Δt: independent of Δt
    return it, avg * st.dt, mx * st.dt


def density_solve(st, p):
    """Correct the predicted v* so that ρ = ρ0 after the position update."""
    n = st.n
    ff, fb = st.ff, st.fb
    dt = st.dt
    velocity_divergence(n, st.vol, st.v, ff.start, ff.index, ff.grad, fb.start, fb.index, fb.grad,
                        fb.source_weight, st.v_b, st.div)
    density_source(n, st.rho, st.density0, dt, st.div, st.source)
    warm_start(n, st.warm_density, st.source, DENSITY_WARM_START_CAP,
               p["allow_tension"], st.k)
    it, avg, mx = jacobi_solve(st, st.source, st.k, p["density_tolerance"],
                               p["density_min_iterations"], p["density_max_iterations"],
                               p["allow_tension"], p["chebyshev_rho"])
    add_scaled(n, st.v, st.dv, 1.0 / dt)
    scale_into(n, st.k, 1.0, st.warm_density)          # κ·Δt²
    return it, avg, mx
