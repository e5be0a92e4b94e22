"""DFSPH Jacobi passes: the regrouped sums equal the pairwise formulas of METHODS' appendix."""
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
    return rows, nl.index[:start[-1]].astype(np.int64), nl.grad[:, :start[-1]].T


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


def test_jacobi_update_is_the_pairwise_residual(splashing):
    st = splashing.st
    n = st.n
    rng = np.random.default_rng(5)
    dv = rng.normal(0.0, 1e-2, (n, 3))
    source = rng.normal(0.0, 1e-3, n)
    k0 = rng.uniform(0.0, 1e-3, n)
    k, err = k0.copy(), np.zeros(n)
    dfsph.jacobi_update(n, st.vol, dv, st.ff.start, st.ff.index, st.ff.grad, st.grad_sum, source,
                        st.factor, k, err, 0.5, False)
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
