"""The paper's scenes: emitter, outflow bookkeeping, kinematic blocks, no penetration."""
import json
import math

import numpy as np
import pandas as pd
import pytest

from sph.scenes import load_scene
from sph.scenes.build import WALL_GAP, build_scene
from sph.scenes.emitter import Emitter
from sph.runner import run
from sph.boundary.openings import emit
from sph.simulate import Simulation


def test_emitter_rate_and_spacing():
    scene = load_scene("hemisphere_tunnel", [("scale", "ci"), ("end_time", 0.5)])
    sim = Simulation(scene)
    st, e = sim.st, sim.emitter
    em = scene["emitter"]
    d = st.spacing
    rate = em["speed"] * em["width"] * em["height"] / d ** 3
    closest = math.inf
    while st.time < scene["end_time"]:
        sim.step()
        x = st.x[:st.n]
        zone = x[:, 0] < e.hi[0]                       # particles still driven by the emitter
        p = x[zone]
        if len(p) > 1:
            dd = np.sqrt(((p[:, None, :] - p[None, :, :]) ** 2).sum(-1))
            closest = min(closest, dd[np.triu_indices(len(p), 1)].min())
    assert abs(sim.n_emitted / st.time - rate) <= 0.02 * rate + len(e.layer) / st.time
    assert closest >= 0.9 * d
    # exactly: one layer at each k·d/U up to t, and inside the kinematic zone (every particle
    # moving at U) consecutive layers exactly d apart along x, so the fluid enters at rest
    # density; a layer spacing 10 % off passes the rate bound above but fails both
    layers = math.floor(st.time * em["speed"] / d + 1e-9) + 1
    assert sim.n_emitted == layers * len(e.layer)
    x = st.x[:st.n]
    inside = np.unique(np.round(x[x[:, 0] < e.hi[0] - d, 0], 9))
    assert len(inside) >= 3
    np.testing.assert_allclose(np.diff(inside), d, rtol=1e-6)


@pytest.mark.parametrize("method", ["none", "micropolar", "velocity_correction"])
def test_tunnel_runs_balances_particles_and_stays_out_of_the_hemisphere(cli, tmp_path, method):
    import pyvista as pv
    out = tmp_path / "t"
    # the outflow is moved to x = 20 m so that particles reach it within the short run
    r = cli(["run", "hemisphere_tunnel", "--method", method, "--set", "scale=ci",
             "--set", "end_time=1.2", "--set", "removal_box.max=[20.0, 30.0, 6.0]",
             "--out", str(out), "--quiet"])
    assert r.returncode == 0, r.stderr
    meta = json.loads((out / "run.json").read_text())
    assert meta["status"] == "completed", meta["reason"]
    d = pd.read_csv(out / "energy.csv")
    assert (d.n_emitted - d.n_removed == d.n_fluid).all()
    assert d.n_fluid.iloc[-1] > 0 and d.n_removed.iloc[-1] > 0      # the outflow works
    hemi = [b for b in meta["config"]["boundaries"] if b["type"] == "hemisphere"][0]
    c, R = np.array(hemi["center"]), hemi["radius"]
    rad = meta["config"]["particle_radius"]
    frames = json.loads((out / "frames" / "frames.json").read_text())
    assert len(frames) >= 20
    for f in frames:
        x = pv.read(out / "frames" / f["fluid"]).points.astype(float)
        assert np.all(np.linalg.norm(x - c, axis=1) >= R - rad - 1e-4)


@pytest.mark.parametrize("method", ["none", "micropolar", "velocity_correction"])
def test_falling_blocks_keep_fluid_outside_and_follow_free_fall(cli, tmp_path, method):
    import pyvista as pv
    out = tmp_path / "b"
    r = cli(["run", "falling_blocks", "--method", method, "--set", "scale=ci",
             "--set", "end_time=1.2", "--out", str(out), "--quiet"])
    assert r.returncode == 0, r.stderr
    meta = json.loads((out / "run.json").read_text())
    assert meta["status"] == "completed", meta["reason"]
    d = pd.read_csv(out / "energy.csv")
    assert (d.n_fluid == d.n_fluid.iloc[0]).all()
    cfg = meta["config"]
    blocks = [b for b in cfg["boundaries"] if b["type"] == "box"]
    spacing = 2 * cfg["particle_radius"]
    frames = json.loads((out / "frames" / "frames.json").read_text())
    for f in frames:
        t = f["time"]
        x = pv.read(out / "frames" / f["fluid"]).points.astype(float)
        for b in blocks:
            t_stop = math.sqrt(2 * (b["min"][1] - b["floor"] - 2 * WALL_GAP * spacing) / 9.81)
            dy = -0.5 * 9.81 * min(t, t_stop) ** 2
            lo = np.array(b["min"]) + [0, dy, 0]
            hi = np.array(b["max"]) + [0, dy, 0]
            inside = np.all((x > lo + 1e-6) & (x < hi - 1e-6), axis=1)
            assert not inside.any(), f"fluid inside a block at t = {t}"


def test_block_positions_follow_free_fall_to_1e_9():
    scene = load_scene("falling_blocks", [("scale", "ci"), ("end_time", 1.0)])
    sim = Simulation(scene)
    st = sim.st
    sel = st.body == 1
    y0 = st.xb[sel, 1].copy()                 # at t = 0 (the set-up placed them there)
    b = scene["boundaries"][1]
    t_stop = math.sqrt(2 * (b["min"][1] - b["floor"] - 2 * WALL_GAP * st.spacing) / 9.81)
    checked = 0
    while st.time < t_stop:
        sim.falling.update(st, st.time)
        expect = y0 - 0.5 * 9.81 * st.time ** 2
        assert np.max(np.abs(st.xb[sel, 1] - expect)) <= 1e-9
        assert np.allclose(st.v_b[sel, 1], -9.81 * st.time, rtol=0, atol=1e-12)
        st.time += 0.01
        checked += 1
    assert checked > 50
    sim.falling.update(st, t_stop + 0.5)
    assert np.all(st.v_b[sel] == 0.0)


@pytest.mark.slow
def test_default_falling_blocks_hold_their_splash():
    """The default-scale falling blocks with `none` past the impact (0.55 s), the blocks'
    landing (0.85 s) and the splash's second rise (~2.8 s): completed to 3.1 s, every fluid
    particle inside the closed tank (with 4 m open walls this run stopped, diverged, at 2.2 s)."""
    from sph.jit import set_threads
    set_threads(2)
    scene = load_scene("falling_blocks", [("end_time", 3.1)])
    rows, _, summary, sim = run(scene)
    assert summary["status"] == "completed", summary["reason"]
    assert summary["end_time_reached"] >= 3.1 - 1e-9
    tank = scene["boundaries"][0]
    x = sim.st.x[:sim.st.n]
    assert np.all(x > tank["min"]) and np.all(x < tank["max"])
    # the curve holds the impact and the second peak (measured: 2.7e3 J of settling before
    # 0.5 s, 4.5e5 J at the impact, 1.9e5 J at the second peak near 1.6 s)
    d = pd.DataFrame(rows)
    settle = d.kinetic_energy[d.time < 0.5].max()
    impact = d.kinetic_energy[(d.time > 0.5) & (d.time < 1.2)].max()
    second = d.kinetic_energy[(d.time > 1.2) & (d.time < 2.2)].max()
    trough = d.kinetic_energy[(d.time > 0.8) & (d.time < 1.6)].min()
    assert impact > 50 * settle and second > 1.5 * trough, (settle, impact, trough, second)


def test_emitted_layers_start_at_the_inflow_speed():
    """Each emitted layer enters with v = (U, 0, 0), placed on by U times its age in the step."""
    scene = load_scene("hemisphere_tunnel", [("scale", "ci"), ("end_time", 0.2)])
    sim = Simulation(scene)
    st, e = sim.st, sim.emitter
    n0 = st.n
    st.time += 3.5 * st.spacing / e.speed                  # three layers are due
    emit(sim)
    new = slice(n0, st.n)
    assert st.n - n0 == 3 * len(e.layer)
    np.testing.assert_array_equal(st.v[new], np.tile([e.speed, 0.0, 0.0], (st.n - n0, 1)))
    assert np.all(st.x[new, 0] >= e.layer[0, 0] - 1e-12)


@pytest.mark.parametrize("scene_name", ["falling_blocks", "hemisphere_tunnel"])
def test_ensemble_member_moves_each_particle_by_at_most_its_bound(scene_name):
    """seed > 0: every initial and emitted fluid particle sits within perturbation·d of the
    seed-0 lattice (per axis), offset in every member, the same for the same seed, other for
    another; the draws are centred (mean offset ≪ the bound)."""
    def first(seed, amp=1e-3):
        scene = load_scene(scene_name, [("scale", "ci"), ("end_time", 0.1), ("seed", seed),
                                        ("perturbation", amp)])
        d = 2 * scene["particle_radius"]
        x = [build_scene(scene)["x"]]
        if scene["emitter"]["enabled"]:
            e = Emitter(scene["emitter"], d, seed, amp)
            x += [e.positions(k) for k in range(3)]           # layers 0-2
        return np.concatenate(x), d

    x0, d = first(0)
    x1, _ = first(1)
    x1b, _ = first(1)
    x2, _ = first(2)
    assert len(x0) == len(x1) > 100
    off = x1 - x0
    assert np.abs(off).max() <= 1e-3 * d * (1 + 1e-9)
    assert np.abs(off).max() >= 0.9e-3 * d                    # uses the whole bound
    assert np.all(np.abs(off).max(axis=1) > 0)                # no particle left on the lattice
    assert np.abs(off.mean(axis=0)).max() <= 1e-3 * d * 5 / math.sqrt(len(off))
    np.testing.assert_array_equal(x1, x1b)
    assert not np.array_equal(x1, x2)
    x_none, _ = first(4, amp=0.0)
    np.testing.assert_array_equal(x_none, x0)


def test_frames_collection_opens_as_a_time_series_that_matches_energy_csv(cli, tmp_path):
    """frames.pvd: ParaView's time series of the frames. Its times are frames.json's, each
    time holds the fluid (with every field the README names) and the solids, and where a
    frame falls on an energy.csv row its particle count, kinetic energy and top speed are
    that row's (the tunnel emits fluid, so the count changes)."""
    import pyvista as pv
    out = tmp_path / "t"
    r = cli(["run", "hemisphere_tunnel", "--set", "scale=ci", "--set", "end_time=0.6",
             "--out", str(out), "--quiet"])
    assert r.returncode == 0, r.stderr
    meta = json.loads((out / "run.json").read_text())
    cfg = meta["config"]
    mass = cfg["density0"] * cfg["fluid_volume_factor"] * (2 * cfg["particle_radius"]) ** 3
    frames = json.loads((out / "frames" / "frames.json").read_text())
    energy = pd.read_csv(out / "energy.csv")
    reader = pv.get_reader(str(out / "frames" / "frames.pvd"))
    assert reader.time_values == [f["time"] for f in frames]
    matched, counts = 0, set()
    for f in frames:
        reader.set_active_time_value(f["time"])
        fluid, solids = reader.read()
        assert fluid.n_points == pv.read(out / "frames" / f["fluid"]).n_points
        assert solids.n_points == pv.read(out / "frames" / f["solids"]).n_points > 0
        assert set(fluid.point_data.keys()) == {"velocity", "speed", "vorticity", "omega",
                                                "pressure", "pressure_mean"}
        row = energy[(energy["time"] - f["time"]).abs() < 1e-9]
        if len(row):
            row = row.iloc[0]
            v = np.asarray(fluid.point_data["velocity"], dtype=float)
            assert fluid.n_points == row["n_fluid"]
            np.testing.assert_allclose(0.5 * mass * (v ** 2).sum(), row["kinetic_energy"],
                                       rtol=1e-5)
            np.testing.assert_allclose(np.asarray(fluid.point_data["speed"]).max(),
                                       row["max_speed"], rtol=1e-5)
            matched += 1
            counts.add(fluid.n_points)
    assert matched >= 5 and len(counts) >= 3
