"""Particle shifting and the 3-D Taylor–Green vortex it is for (docs/methods.md §1.11, §8)."""
import numpy as np
import pandas as pd
import pytest

from sph.runner import run
from sph.scenes import load_scene
from sph.schema import ConfigError
from sph.simulate import Simulation
from sph.solvers.shifting import apply_shift


def _nearest(st):
    """Each fluid particle's nearest-neighbour distance over its list, in units of d."""
    n = st.n
    s = st.ff.start[:n + 1].astype(np.int64)
    j = st.ff.index[:s[-1]]
    i = np.repeat(np.arange(n), np.diff(s))
    dx = st.x[j] - st.x[i]
    dx -= st.period * np.round(dx / np.where(st.period > 0, st.period, 1.0))
    r = np.sqrt((dx ** 2).sum(1))
    r[j == i] = np.inf
    out = np.full(n, np.inf)
    np.minimum.at(out, i, r)
    return out / st.spacing


def _relax(coefficient, iterations):
    """A 16³ periodic lattice jittered by 0.1 d (Gaussian), shifted `iterations` times with
    D = C d² and no flow; returns (nearest distances before, after, largest first shift)."""
    scene = load_scene("taylor_green_3d", [("scale", "ci")])
    scene["solver"].update(shifting_coefficient=coefficient, shifting_max=0.5)
    sim = Simulation(scene)
    st = sim.st
    sim.neighbor_search(check=False)
    sim.compute_density()
    sim.shift_particles()
    lattice_shift = np.abs(sim.shift[:st.n]).max() / st.spacing
    st.x[:st.n] += 0.1 * st.spacing * np.random.default_rng(1).standard_normal((st.n, 3))
    before = None
    for _ in range(iterations):
        sim.neighbor_search(check=False)
        sim.compute_density()
        if before is None:
            before = _nearest(st)
        sim.shift_particles()
        apply_shift(st.n, st.x, sim.shift, st.periodic, st.period_lo, st.period)
    sim.neighbor_search(check=False)
    return before, _nearest(st), lattice_shift


def test_shifting_keeps_a_lattice_and_spreads_a_jittered_one():
    """A uniform lattice has no concentration gradient: no particle moves (≤ 1e-12 d). The
    jittered lattice's closest pair starts at 0.42 d; 20 shifts at C = 0.2 open it to ≥ 0.9 d
    (measured 0.945 d), while C = 0.4, past the explicit diffusion's limit (it clumps from
    0.35 on; docs/methods.md §1.11), closes it to < 0.3 d (measured 0.095 d)."""
    before, after, lattice_shift = _relax(0.2, 20)
    assert lattice_shift < 1e-12
    assert before.min() < 0.5
    assert after.min() >= 0.9, after.min()
    assert np.percentile(after, 10) > np.percentile(before, 10) + 0.15
    _, unstable, _ = _relax(0.4, 20)
    assert unstable.min() < 0.3, unstable.min()


def test_shifting_and_the_density_solve_off_are_refused_where_they_do_not_belong():
    with pytest.raises(ConfigError, match="allow_tension"):
        load_scene("dam_break", [("solver.shifting", True)])
    with pytest.raises(ConfigError, match="needs solver.shifting"):
        load_scene("taylor_green", [("solver.density_solve", False)])
    with pytest.raises(ConfigError, match="shifting_coefficient"):
        load_scene("taylor_green_3d", [("solver.shifting_coefficient", 0.5)])


def test_taylor_green_3d_starts_with_its_energy_and_keeps_its_symmetries():
    """The built 16³ start holds U²/8 per unit mass to 1e-3 and no mean flow. Over 2 s (the
    laminar stage) the energy never rises, the mean velocity stays zero to round-off and the
    flow keeps the vortex's mirror symmetries z → 2π − z, (u, v, w) → (u, v, −w) and
    x → 2π − x, (u, v, w) → (−u, v, w): each particle's mirror image is a particle with the
    mirrored velocity (measured: 2e-9 d and 7e-10 m/s at 2 s; 2e-7 d at 3 s, as round-off
    grows)."""
    scene = load_scene("taylor_green_3d", [("scale", "ci"), ("end_time", 2.0)])
    rows, _, summary, sim = run(scene)
    d = pd.DataFrame(rows)
    st = sim.st
    n = st.n
    mass = st.mass * n
    assert summary["status"] == "completed"
    assert d.kinetic_energy[0] / mass == pytest.approx(0.125, rel=1e-3)
    assert np.all(np.diff(d.kinetic_energy) <= 0.0)
    assert d.kinetic_energy.iloc[-1] / mass > 0.1         # measured 0.1108
    x, v = st.x[:n], st.v[:n]
    assert np.abs(v.sum(axis=0)).max() / n < 1e-12
    L = st.period[0]
    for axis, sign in [(2, np.array([1.0, 1.0, -1.0])), (0, np.array([-1.0, 1.0, 1.0]))]:
        mirror = x.copy()
        mirror[:, axis] = (L - mirror[:, axis]) % L
        partner = np.empty(n, dtype=np.int64)
        gap = np.empty(n)
        for s in range(0, n, 512):
            dx = mirror[s:s + 512, None, :] - x[None, :, :]
            dx -= L * np.round(dx / L)
            r = (dx ** 2).sum(-1)
            partner[s:s + 512] = r.argmin(1)
            gap[s:s + 512] = np.sqrt(r.min(1))
        assert gap.max() < 1e-6 * st.spacing, gap.max()
        assert np.abs(v[partner] - sign * v).max() < 1e-6
