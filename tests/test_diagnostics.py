"""The energy columns of energy.csv against hand-computed values (docs/methods.md §4)."""
import numpy as np
import pytest

from sph import diagnostics
from sph.scenes import load_scene
from sph.simulate import Simulation


def test_particle_energies_on_synthetic_arrays():
    """½m|v|², −m g·x, ½m|∇×v|², ½m I|ω|² per particle, each against its formula."""
    rng = np.random.default_rng(2)
    n, mass, radius = 37, 0.125, 0.05
    x, v, curl, omega = (rng.normal(size=(n, 3)) for _ in range(4))
    g = np.array([0.3, -9.81, 0.1])
    out = [np.zeros(n) for _ in range(4)]
    diagnostics.particle_energies(n, mass, x, v, curl, omega, True, radius ** 2, g, *out)
    ke, pe, ens, rot = out
    np.testing.assert_allclose(ke, 0.5 * mass * (v ** 2).sum(axis=1), rtol=1e-14)
    np.testing.assert_allclose(pe, -mass * x @ g, rtol=1e-14)
    np.testing.assert_allclose(ens, 0.5 * mass * (curl ** 2).sum(axis=1), rtol=1e-14)
    np.testing.assert_allclose(rot, 0.5 * mass * radius ** 2 * (omega ** 2).sum(axis=1),
                               rtol=1e-14)
    diagnostics.particle_energies(n, mass, x, v, curl, omega, False, radius ** 2, g, *out)
    assert np.all(out[3] == 0.0)                    # a method without ω stores no spin


def test_energy_row_of_a_rigid_rotation():
    """energies() of the rotating cylinder at t = 0: E_kin = Σ ½m|Ω × (x − c)|² exactly, E_pot
    = Σ −m g·x, max speed = max |Ω × (x − c)|, the enstrophy Σ ½m|∇×v|² of the difference curl
    it stores, and that curl ≈ 2Ω away from the walls."""
    sim = Simulation(load_scene("rotating_cylinder"))
    st = sim.st
    n = st.n
    sc = sim.scene["initial_velocity"]
    omega, c = np.array(sc["angular_velocity"]), np.array(sc["center"])
    assert np.linalg.norm(omega) > 0
    v = np.cross(omega, st.x[:n] - c)
    np.testing.assert_allclose(st.v[:n], v, rtol=1e-12, atol=1e-12)
    e = diagnostics.energies(st, None)
    assert abs(e["kinetic_energy"] - 0.5 * st.mass * (v ** 2).sum()) \
        <= 1e-12 * e["kinetic_energy"]
    assert abs(e["potential_energy"] - (-st.mass * st.x[:n] @ st.gravity).sum()) \
        <= 1e-12 * abs(e["potential_energy"]) + 1e-9
    assert abs(e["max_speed"] - np.linalg.norm(v, axis=1).max()) <= 1e-12 * e["max_speed"]
    curl = st.curl[:n]
    assert abs(e["enstrophy"] - 0.5 * st.mass * (curl ** 2).sum()) <= 1e-12 * e["enstrophy"]
    # away from the walls (whose side of the sum is missing) the curl is 2Ω: its mean
    # magnitude measured 1.3 % above (a cylinder fill is not a full lattice everywhere)
    free = st.fb.start[1:n + 1] == st.fb.start[:n]
    assert free.sum() > 0.3 * n
    assert abs(np.linalg.norm(curl[free], axis=1).mean() / (2 * np.linalg.norm(omega)) - 1) < 0.05
    assert e["rotational_energy"] == 0.0
    assert e["mean_neighbors"] == st.n_neighbors[:n].mean()


def test_rows_come_from_one_consistent_state():
    """A row of energy.csv is computed from the positions, neighbour lists and densities of
    the same instant: after a step (particles moved), the row equals one computed from lists
    built afresh, and differs from one on the step's own, now stale, lists (which the engine
    once used: the enstrophy moved by ~2 %)."""
    sim = Simulation(load_scene("dam_break", [("scale", "ci")]))
    for _ in range(30):
        sim.step()
    st = sim.st
    stale = diagnostics.energies(st, None)["enstrophy"]
    row = sim.row()
    sim.lists_current = False
    sim.neighbor_search()
    sim.compute_density()
    fresh = diagnostics.energies(st, None)
    assert row["enstrophy"] == fresh["enstrophy"]
    assert row["kinetic_energy"] == fresh["kinetic_energy"]
    assert abs(stale - fresh["enstrophy"]) > 1e-4 * fresh["enstrophy"]


def test_a_frames_mean_pressure_is_the_mean_over_its_steps(tmp_path):
    """pressure_mean follows each particle through the cell-order sorts: its total over the
    fluid equals the total, over the steps since the previous frame, of every step's
    pressure (a sum a sort cannot change), and the frame clears the sums."""
    import pyvista as pv
    from sph.frames import FrameWriter
    scene = load_scene("dam_break", [("scale", "ci")])
    sim = Simulation(scene)
    st = sim.st
    writer = FrameWriter(tmp_path, 1.0)
    writer.write(sim)                                   # frame 0, clears the sums
    steps, total = 12, 0.0
    for _ in range(steps):
        sim.step()
        writer.accumulate(sim)
        total += float(np.sum(diagnostics.density_solve_pressure(st)))
    assert np.all(st.pressure_steps[:st.n] == steps)
    assert float(np.sum(st.pressure_sum[:st.n])) == pytest.approx(total, rel=1e-12)
    assert total > 0
    expected = st.pressure_sum[:st.n] / steps
    writer.write(sim)
    mesh = pv.read(str(tmp_path / "frames" / "fluid_00001.vtp"))
    np.testing.assert_allclose(mesh.point_data["pressure_mean"], expected, rtol=1e-6,
                               atol=1e-6 * float(np.max(np.abs(expected))))
    assert not st.pressure_sum[:st.n].any() and not st.pressure_steps[:st.n].any()
