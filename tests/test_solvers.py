"""DFSPH Jacobi passes: the regrouped sums equal the pairwise formulas (docs/methods.md,
appendix)."""
import math

import numpy as np
import pytest

from sph.scenes import load_scene
from sph.simulate import Simulation
from sph.solvers import dfsph


@pytest.fixture(scope="module")
def splashing():
    """The ci dam break after 40 steps: fluid against two walls and the floor, moving."""
    sim = Simulation(load_scene("dam_break", [("scale", "ci")]))
    for _ in range(40):
        sim.step()
    sim.neighbor_search()
    sim.compute_density()
    sim.compute_factors()
    return sim


def _rows(nl, n):
    """Row index of every stored pair, the source index and the pair's ∇W as (nnz, 3)."""
    start = nl.start[:n + 1].astype(np.int64)
    rows = np.repeat(np.arange(n), np.diff(start))
    return rows, nl.index[:start[-1]].astype(np.int64), nl.gradients().T


def test_pressure_velocity_is_the_pairwise_sum(splashing):
    st = splashing.st
    n = st.n
    rng = np.random.default_rng(4)
    k = rng.uniform(0.0, 1e-3, n)
    dv = np.zeros((n, 3))
    dfsph.pressure_velocity(n, st.vol, k, st.ff.start, st.ff.index, st.ff.grad, st.grad_sum, dv)
    i, j, g = _rows(st.ff, n)
    ref = np.zeros((n, 3))
    np.add.at(ref, i, -(st.vol * (k[i] + k[j]))[:, None] * g)      # −Σ_F V (k_i + k_j) ∇W_ij
    ib, b, gb = _rows(st.fb, n)
    np.add.at(ref, ib, -(st.vol_b[b] * k[ib])[:, None] * gb)         # −Σ_B V_b k_i ∇W_ib
    assert len(ib) > 0.05 * n                      # boundary pairs take part in the check
    assert np.abs(dv - ref).max() <= 1e-12 * np.abs(ref).max()


def test_factors_keep_the_divergence_bit_for_bit(splashing):
    """compute_factors with_divergence (the step's factors phase) leaves α_i and G_i as
    without it, and div_i with the bits velocity_divergence gives (the divergence solve
    skips its own pass on that promise)."""
    st = splashing.st
    n = st.n
    v = st.v.copy()
    v[:n] += np.random.default_rng(3).normal(0.0, 0.5, (n, 3))
    args = (n, st.vol, st.ff.start, st.ff.index, st.ff.grad, st.fb.start, st.fb.index,
            st.fb.source_weight, st.fb.grad)
    factor, grad_sum, div = np.zeros(n), np.zeros((n, 3)), np.zeros(n)
    dfsph.compute_factors(*args, factor, grad_sum, True, v, st.v_b, div)
    factor0, grad_sum0, div0 = np.zeros(n), np.zeros((n, 3)), np.full(n, 7.0)
    dfsph.compute_factors(*args, factor0, grad_sum0, False, v, st.v_b, div0)
    ref = np.zeros(n)
    dfsph.velocity_divergence(n, st.vol, v, st.ff.start, st.ff.index, st.ff.grad, st.fb.start,
                              st.fb.index, st.fb.grad, st.fb.source_weight, st.v_b, ref)
    assert np.array_equal(factor, factor0) and np.array_equal(grad_sum, grad_sum0)
    assert np.all(div0 == 7.0)                     # without the flag div is not written
    assert np.abs(ref).max() > 1.0 and np.array_equal(div, ref)


def _jacobi_inputs(n, seed):
    """Random Δv, source and k ≥ 0 at the scales of the splashing state's solves, and the rng."""
    rng = np.random.default_rng(seed)
    return (rng.normal(0.0, 1e-2, (n, 3)), rng.normal(0.0, 1e-3, n),
            rng.uniform(0.0, 1e-3, n), rng)


def test_jacobi_update_is_the_pairwise_residual(splashing):
    st = splashing.st
    n = st.n
    dv, source, k0, _ = _jacobi_inputs(n, 5)
    k, err = k0.copy(), np.zeros(n)
    dfsph.jacobi_update(n, st.vol, dv, st.ff.start, st.ff.index, st.ff.grad, st.grad_sum, source,
                        st.factor, k, err, 0.5, False, np.zeros(n), 1.0)
    i, j, g = _rows(st.ff, n)
    ak = np.zeros(n)
    np.add.at(ak, i, st.vol * ((dv[i] - dv[j]) * g).sum(axis=1))     # Σ_F V (dv_i − dv_j)·∇W_ij
    ib, b, gb = _rows(st.fb, n)
    np.add.at(ak, ib, st.vol_b[b] * (dv[ib] * gb).sum(axis=1))        # Σ_B V_b dv_i·∇W_ib
    r = -source - ak
    scale = np.abs(ak).max()
    assert np.abs(err - np.maximum(-r, 0.0)).max() <= 1e-12 * scale
    assert np.abs(k - np.maximum(k0 - 0.5 * st.factor[:n] * r, 0.0)).max() \
        <= 1e-12 * 0.5 * st.factor[:n].max() * scale


def test_chebyshev_step_combines_the_relaxed_update_with_the_iterate_before(splashing):
    """omega ≠ 1: k ← max(ω (k̂ − k_prev) + k_prev, 0) with k̂ the relaxed update of k, and
    k_prev ← k (docs/methods.md, appendix)."""
    st = splashing.st
    n = st.n
    dv, source, k0, rng = _jacobi_inputs(n, 6)
    before = rng.uniform(0.0, 1e-3, n)
    args = (n, st.vol, dv, st.ff.start, st.ff.index, st.ff.grad, st.grad_sum, source, st.factor)
    plain, err = k0.copy(), np.zeros(n)
    dfsph.jacobi_update(*args, plain, err, 0.5, False, np.zeros(n), 1.0)
    k, prev, err2 = k0.copy(), before.copy(), np.zeros(n)
    omega = 1.6
    dfsph.jacobi_update(*args, k, err2, 0.5, False, prev, omega)
    assert np.array_equal(err, err2)                # the residual is of k0 either way
    assert np.array_equal(prev, k0)
    want = np.maximum(omega * (plain - before) + before, 0.0)
    assert np.abs(k - want).max() <= 1e-15 * np.abs(want).max()
    assert (k == 0.0).sum() > 0.01 * n               # the clamp took part


def test_chebyshev_omegas_follow_the_recursion():
    """ω_1 = 1, ω_2 = 2/(2 − ρ²), ω_t = 4/(4 − ρ² ω_{t−1}); they decrease to
    2/(1 + √(1 − ρ²)); ρ = 0 is plain Jacobi (ω = 1 throughout)."""
    rho = 0.9
    w = [dfsph.chebyshev_omega(1, rho, 1.0)]
    for t in range(2, 60):
        w.append(dfsph.chebyshev_omega(t, rho, w[-1]))
    assert w[0] == 1.0 and w[1] == pytest.approx(2.0 / (2.0 - rho ** 2), rel=1e-15)
    assert all(a >= b for a, b in zip(w[1:-1], w[2:])) and w[1] > w[2] > w[3] > w[-1]
    assert w[-1] == pytest.approx(2.0 / (1.0 + math.sqrt(1.0 - rho ** 2)), rel=1e-9)
    assert all(dfsph.chebyshev_omega(t, 0.0, 1.0) == 1.0 for t in range(1, 5))


def test_chebyshev_density_solve_meets_the_tolerance_in_fewer_iterations(splashing):
    """The splashing state with a uniform compression, solved to a tight tolerance with plain
    relaxed Jacobi and with the schema's default Chebyshev ρ: both meet the tolerance on the
    predicted compression of the corrected v* (the solve's own measure), the accelerated one
    in at most 0.7× the iterations, and both reach the same answer: the velocities they give
    differ by a small fraction of the correction itself (measured at ρ = 0.85: 163 against
    312 iterations; the velocities 1.2e-5 of the largest correction apart)."""
    from sph.scenes.schema import SOLVER
    from sph.solvers.forces import advance_velocity
    sim = splashing
    st = sim.st
    default_rho = SOLVER["chebyshev_rho"].default
    assert default_rho > 0
    results = {}
    for rho in (0.0, default_rho):
        sp = dict(sim.scene["solver"], density_tolerance=1e-6, density_max_iterations=5000,
                  chebyshev_rho=rho)
        saved = _solver_state(sim)
        try:
            x = st.x[:st.n]
            st.v[:st.n] -= 2.0 * (x - x.mean(axis=0))
            sim.gravity()
            sim.viscosity()
            advance_velocity(st.n, st.v, st.a, st.dt)
            st.warm_density[:] = 0.0
            before = st.v[:st.n].copy()
            it, avg, _ = dfsph.density_solve(st, sp)
            pred = np.maximum(st.rho[:st.n] / st.density0 + st.dt * _divergence(st) - 1.0, 0.0)
            results[rho] = (it, avg, pred.mean(), before, st.v[:st.n].copy())
        finally:
            _restore(sim, saved)
    (it0, avg0, after0, before0, v0), (it1, avg1, after1, before1, v1) = \
        results[0.0], results[default_rho]
    assert it0 < 5000 and it1 < 5000, (it0, it1)
    assert avg0 <= 1e-6 and avg1 <= 1e-6, (avg0, avg1)
    assert after0 <= 2e-6 and after1 <= 2e-6, (after0, after1)
    assert it1 <= 0.7 * it0, (it0, it1)
    assert np.array_equal(before0, before1)
    correction = np.abs(v0 - before0).max()
    assert np.abs(v1 - v0).max() <= 1e-3 * correction, np.abs(v1 - v0).max() / correction


# --- naive pairwise references (NumPy, all pairs by brute force, the cubic spline written out)
def naive_w_grad(d, h):
    """W and ∇W of the 3D cubic spline (docs/methods.md §1) at offsets d (m, 3), support h."""
    r = np.linalg.norm(d, axis=1)
    q = r / h
    k, l = 8.0 / (np.pi * h ** 3), 48.0 / (np.pi * h ** 3)
    w = np.where(q <= 0.5, k * (6 * q ** 3 - 6 * q ** 2 + 1), 2 * k * (1 - q) ** 3)
    f = np.where(q <= 0.5, l * q * (3 * q - 2), -l * (1 - q) ** 2) / np.maximum(r * h, 1e-300)
    inside = q < 1.0
    return np.where(inside, w, 0.0), np.where((inside & (r > 1e-9))[:, None], f[:, None] * d, 0.0)


def naive_density_and_factor(st):
    """ρ_i = m W(0) + Σ_F m W_ij + Σ_B ρ0 V_b W_ib and α_i = 1/(|Σ_F V∇W + Σ_B V_b∇W|² +
    Σ_F |V∇W|²), by brute force over every fluid and boundary particle."""
    n, h = st.n, st.support
    x, xb = st.x[:n], st.xb
    w0 = naive_w_grad(np.zeros((1, 3)), h)[0][0]
    rho, alpha = np.empty(n), np.empty(n)
    near = np.all((xb > x.min(axis=0) - h) & (xb < x.max(axis=0) + h), axis=1)
    xb, vb = xb[near], st.vol_b[near]
    for i in range(n):
        wf, gf = naive_w_grad(x[i] - x, h)
        wf[i], gf[i] = 0.0, 0.0                      # the particle itself is not a neighbour
        wb, gb = naive_w_grad(x[i] - xb, h)
        rho[i] = st.mass * (w0 + wf.sum()) + st.density0 * (vb * wb).sum()
        g = st.vol * gf.sum(axis=0) + (vb[:, None] * gb).sum(axis=0)
        s = g @ g + (st.vol ** 2) * (gf * gf).sum()
        alpha[i] = 1.0 / s if s > 1e-5 else 0.0
    return rho, alpha


def test_density_and_factor_are_the_pairwise_sums(splashing):
    """Fluid and boundary terms both, against brute force: a dropped boundary term, a factor
    from fluid-only sums or a wrong mass fails by far more than the 1e-12 allowed."""
    st = splashing.st
    n = st.n
    rho, alpha = naive_density_and_factor(st)
    walls = st.fb.start[1:n + 1] > st.fb.start[:n]
    assert walls.sum() > 0.05 * n                    # boundary terms take part in the check
    assert np.abs(st.rho[:n] - rho).max() <= 1e-12 * st.density0
    assert np.abs(st.factor[:n] - alpha).max() <= 1e-12 * alpha.max()


def _solver_state(sim, velocity=None):
    """A copy of the velocities and warm starts the solves overwrite, to restore after."""
    st = sim.st
    return st.v.copy(), st.warm_div.copy(), st.warm_density.copy(), st.dt


def _restore(sim, saved):
    st = sim.st
    st.v[:], st.warm_div[:], st.warm_density[:], st.dt = saved


def _divergence(st):
    """Dρ̂/Dt per particle for the current v (fluid and boundary terms)."""
    n = st.n
    div = np.zeros(n)
    dfsph.velocity_divergence(n, st.vol, st.v, st.ff.start, st.ff.index, st.ff.grad, st.fb.start,
                              st.fb.index, st.fb.grad, st.fb.source_weight, st.v_b, div)
    return div


def test_divergence_solve_removes_the_velocity_divergence(splashing):
    """After the divergence-free solve the mean compression rate of particles with full
    neighbourhoods (the solve's own measure) is below its tolerance and far below its value
    before: the splashing state with a uniform compression v −= β(x − x̄) added (Dρ̂/Dt ≈ 3β)."""
    sim = splashing
    st, sp = sim.st, sim.scene["solver"]
    saved = _solver_state(sim)
    try:
        x = st.x[:st.n]
        st.v[:st.n] -= 2.0 * (x - x.mean(axis=0))          # β = 2 /s
        full = st.n_neighbors[:st.n] >= 20
        before = np.where(full, np.maximum(_divergence(st), 0.0), 0.0).mean()
        it, _, _ = dfsph.divergence_solve(st, sp)
        after = np.where(full, np.maximum(_divergence(st), 0.0), 0.0).mean()
    finally:
        _restore(sim, saved)
    tol = sp["divergence_tolerance"] / st.dt
    assert before > 20 * tol                         # there was something to remove
    assert after <= tol and after <= before / 20, (before, after, tol, it)


def test_density_solve_removes_the_predicted_compression(splashing):
    """After the constant-density solve the predicted density ρ/ρ0 + Δt Dρ̂/Dt of the corrected
    v* exceeds 1 by less than the tolerance on average, and far less than before (the
    splashing state with a uniform compression v −= β(x − x̄) added)."""
    sim = splashing
    st, sp = sim.st, sim.scene["solver"]
    saved = _solver_state(sim)
    try:
        from sph.solvers.forces import advance_velocity
        x = st.x[:st.n]
        st.v[:st.n] -= 2.0 * (x - x.mean(axis=0))          # a uniform compression, β = 2 /s
        sim.gravity()
        sim.turbulence()
        sim.viscosity()
        advance_velocity(st.n, st.v, st.a, st.dt)
        pred = lambda: np.maximum(st.rho[:st.n] / st.density0 + st.dt * _divergence(st) - 1.0, 0.0)
        before = pred().mean()
        it, _, _ = dfsph.density_solve(st, sp)
        after = pred().mean()
    finally:
        _restore(sim, saved)
    tol = sp["density_tolerance"]
    assert before > 20 * tol                         # there was something to remove
    assert after <= tol and after <= before / 20, (before, after, tol, it)


def test_uniform_motion_of_fluid_and_solid_has_no_divergence():
    """Fluid and every solid moving together at one velocity: nothing is compressed, so both
    solves leave the velocity as it is (a solid's velocity dropped from a divergence sum
    would push the fluid off the moving walls)."""
    sim = Simulation(load_scene("falling_blocks", [("scale", "ci")]))
    st, sp = sim.st, sim.scene["solver"]
    u = np.array([0.7, -1.3, 0.4])
    st.v[:st.n] = u
    st.v_b[:] = u
    near_b = st.fb.start[1:st.n + 1] > st.fb.start[:st.n]
    assert near_b.sum() > 0.05 * st.n
    assert np.abs(_divergence(st)).max() <= 1e-12 * np.abs(u).max() / st.spacing
    sim.compute_factors()
    dfsph.divergence_solve(st, sp)
    assert np.abs(st.v[:st.n] - u).max() <= 1e-12
    st.warm_density[:] = 0.0
    rest = st.rho[:st.n].copy()
    st.rho[:st.n] = np.minimum(rest, st.density0)   # at rest density or below: no source
    dfsph.density_solve(st, sp)
    assert np.abs(st.v[:st.n] - u).max() <= 1e-12


def test_particles_beside_walls_start_near_rest_density():
    """At t = 0 every fluid particle within the support of a wall (and not of the free
    surface) starts within a stated band of ρ0: a lattice one spacing from two-sheet walls
    whose volumes carry the wall density factor γ. Measured on the hydrostatic column: faces
    1.0000, edges 0.993, corners 0.986; 0.99997 in the bulk (the lattice sum of W); band
    [0.98, 1.005] and 1e-4. (With γ = 1 and one sheet the faces start at 1.064, corners 1.15.)"""
    sim = Simulation(load_scene("hydrostatic"))
    st = sim.st
    n = st.n
    rho = st.rho[:n] / st.density0
    x = st.x[:n]
    walls = st.fb.start[1:n + 1] > st.fb.start[:n]
    below_surface = x[:, 1] < x[:, 1].max() - st.support
    beside = walls & below_surface
    bulk = ~walls & below_surface
    assert beside.sum() > 0.2 * n and bulk.sum() > 0.2 * n
    assert 0.98 <= rho[beside].min() and rho[beside].max() <= 1.005, \
        (rho[beside].min(), rho[beside].max())
    assert np.abs(rho[bulk] - 1.0).max() <= 1e-4


def test_cfl_time_step_is_the_stated_formula():
    """Δt = c·0.4·d / max|v + Δt a| for two CFL factors c (below the other limits)."""
    for c in (0.5, 1.0):
        sim = Simulation(load_scene("dam_break", [("scale", "ci"), ("cfl_factor", c),
                                                  ("viscosity", 0.0)]))
        st = sim.st
        st.v[:st.n] = 0.0
        st.v[7] = [3.0, -4.0, 0.0]                             # |v| = 5 m/s
        st.a[:st.n] = 0.0
        st.a[7] = [0.0, 0.0, 120.0]
        st.dt = 0.01                                            # |v + Δt a| = 5·√(1 + 0.0576)
        speed = math.sqrt(3.0 ** 2 + 4.0 ** 2 + 1.2 ** 2)
        assert sim.time_step() == pytest.approx(c * 0.4 * st.spacing / speed, rel=1e-12)


def test_fluid_volume_factor_sets_the_start_density():
    """fluid_volume_factor f gives m = ρ0·f·d³: the bulk of a lattice starts at f·ρ0 (the
    lattice sum of W is 1), so with the reference's f = 0.8 it is 20 % under-dense."""
    for f in (1.0, 0.8):
        sim = Simulation(load_scene("hydrostatic", [("fluid_volume_factor", f)]))
        st = sim.st
        n = st.n
        bulk = (st.fb.start[1:n + 1] == st.fb.start[:n]) & \
            (st.x[:n, 1] < st.x[:n, 1].max() - st.support)
        assert bulk.sum() > 0.2 * n
        assert np.abs(st.rho[:n][bulk] / st.density0 - f).max() <= 1e-4 * f
