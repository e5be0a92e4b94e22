"""Validation scenes with known answers: hydrostatic column, dam break, Taylor–Green."""
import math

import numpy as np
import pandas as pd
import pytest

from sph.scenes import load_scene
from sph import diagnostics
from sph.runner import run


def test_hydrostatic_column_settles_to_hydrostatic_pressure(tmp_path):
    """A column at rest for 3 s, one frame a second: the mean density-solve pressure over the
    last second (the frame's pressure_mean) is hydrostatic at the floor and in its gradient,
    and the trade-off sweep's floor-pressure measure, read from that frame, is the same number.
    One step's pressure is no measure at rest: it swings around hydrostatic (the solve stops
    at its tolerance from a warm start; over 1-2 s the floor value of single steps had a
    standard deviation of 55 % about a mean 0.5 % low), and the snapshot at 1 s read 73 % low."""
    scene = load_scene("hydrostatic", [("end_time", 3.0), ("frames.fps", 1.0)])
    rows, _, summary, sim = run(scene, frame_dir=tmp_path)
    assert summary["status"] == "completed"
    st = sim.st
    n = st.n
    assert n >= 5000
    g = 9.81
    walls = scene["boundaries"][0]
    from sph.study.collect import frame_list, read_points
    t, fluid, _ = frame_list(tmp_path)[-1]
    assert t == pytest.approx(3.0)
    x, arrays = read_points(fluid)
    p_floor, slope, H = diagnostics.hydrostatic_fit(x.astype(float),
                                                    arrays["pressure_mean"].astype(float),
                                                    walls["min"], walls["max"], st.radius,
                                                    st.support)
    assert rows[-1]["max_speed"] < 0.01 * math.sqrt(g * H)
    # measured (r = 0.02 m, mean over 2-3 s): p_floor 0.76 % and the gradient 0.05 % above
    # ρ0·g(·H); a pressure 3 % off fails both 2 % bounds
    assert abs(p_floor - st.density0 * g * H) < 0.02 * st.density0 * g * H, p_floor
    assert abs(-slope - st.density0 * g) < 0.02 * st.density0 * g, slope
    from sph.study.sweeps import rest_measures
    measured = rest_measures(tmp_path, {"config": scene}, pd.DataFrame(rows))["floor_pressure"]
    assert measured == pytest.approx(abs(p_floor / (st.density0 * g * H) - 1), abs=1e-9)


def test_dam_break_energy_containment_and_front():
    scene = load_scene("dam_break", [("scale", "ci"), ("end_time", 0.8)])
    from sph import diagnostics
    from sph.simulate import Simulation
    sim = Simulation(scene)
    st = sim.st
    e = diagnostics.energies(st, None)
    e0 = e["kinetic_energy"] + e["potential_energy"]
    fronts = [st.x[:st.n, 0].max()]
    worst = 0.0
    while st.time < scene["end_time"]:
        sim.step()
        e = diagnostics.energies(st, None)
        worst = max(worst, (e["kinetic_energy"] + e["potential_energy"] - e0) / e0)
        fronts.append(st.x[:st.n, 0].max())
    assert worst <= 0.005
    # ... and from below: the flow keeps most of the potential energy it has released
    # (measured at 0.8 s: E_kin 1986 J of 3037 J released, 0.65)
    released = e0 - e["potential_energy"]
    assert e["kinetic_energy"] >= 0.55 * released, (e["kinetic_energy"], released)
    x = st.x[:st.n]
    assert np.all(x >= [-2.0, 0.0, -0.75]) and np.all(x <= [2.0, 3.0, 0.75])
    # the front advances monotonically until it reaches the far wall (x = 2 m)
    f = np.array(fronts)
    reach = np.argmax(f > 2.0 - 4 * st.radius) if np.any(f > 2.0 - 4 * st.radius) else len(f)
    assert np.all(np.diff(f[:reach]) >= -1e-9)
    assert f[-1] > -0.95 + 1.0          # it has moved at least 1 m


def test_taylor_green_decays_near_the_exact_decay_from_both_sides():
    """Nothing feeds this flow: the energy never rises and stays below the exact viscous decay
    (1 % slack; with the free-surface clamps it rose 65-fold: see taylor_green.yaml). Nor
    does it drain: at 0.2 s it keeps ≥ 70 % of the exact energy (measured 0.768 at 32
    particles per period, the scheme's own dissipation; twice the viscosity gives 0.591, and
    a method that damps the flow to rest fails too). benchmarks/taylor_green.py reports
    E_sim/E_exact at t = 1 s for two resolutions."""
    scene = load_scene("taylor_green", [("scale", "ci"), ("end_time", 0.2)])
    rows, _, summary, _ = run(scene)
    d = pd.DataFrame(rows)
    nu = scene["viscosity"]
    exact = d.kinetic_energy[0] * np.exp(-16 * math.pi ** 2 * nu * d.time)
    assert summary["status"] == "completed"
    ratio = d.kinetic_energy / exact
    assert ratio.max() < 1.01
    assert ratio.iloc[-1] >= 0.70, ratio.iloc[-1]
    assert np.all(np.diff(d.kinetic_energy) <= 1e-9 * d.kinetic_energy[0])


@pytest.mark.parametrize("spacing", [1.0, 2.0])
def test_thin_tank_starts_without_an_eruption(spacing):
    """A column at rest with its first layers one spacing from the walls (the default inset
    placement) collapses smoothly: E_kin + E_pot never exceeds its start (1 % allowed), E_kin at
    5 ms is at most 0.2 % of E_pot (the free fall has barely begun), and no particle leaves the
    tank over 0.2 s (the front reaches the far wall at ~0.19 s), with the walls sampled at r
    and at d (boundary_spacing 2; measured E_kin/E_pot at 5 ms: 0.00184 and 0.00191). Before
    the wall density factor γ: E_kin = 0.131 J against E_pot = 0.097 J at 5 ms, diverged at
    0.14 s."""
    from sph.simulate import Simulation
    scene = load_scene("thin_tank", [("boundary_spacing", spacing)])
    tank = scene["boundaries"][0]
    c = diagnostics.collapse_start(Simulation(scene), tank["min"], tank["max"],
                                   scene["end_time"])
    assert c["energy_rise"] <= 0.01 and c["start_ratio"] <= 0.002 and c["outside"] == 0, c


@pytest.mark.parametrize("spacing, tolerance", [(1.0, 1e-5), (1.5, 1e-2), (2.0, 1e-5)])
def test_wall_density_factor_starts_the_floor_layer_at_rest_density(spacing, tolerance):
    """γ follows the walls' sampling: the hydrostatic column's first layer above the floor
    (away from the side walls) starts at ρ0 whatever boundary_spacing samples the walls. At 1
    and 2 the walls' samples lie on the fluid's lattice, as on γ's flat patch (measured 1 −
    1.2e-6 and 1 + 4e-16); at 1.5 they do not (0.9953-0.9958). γ of spacing 1 on walls
    sampled at 2 (1.095 for 0.850) starts that layer 4.3 % dense. The walls hold 1/s² as many
    particles."""
    from sph.simulate import Simulation
    counts = {}
    for s in (1.0, spacing):
        scene = load_scene("hydrostatic", [("boundary_spacing", s)])
        sim = Simulation(scene)
        counts[s] = len(sim.st.xb)
    st = sim.st
    sim.neighbor_search()
    sim.compute_density()
    x, rho = st.x[:st.n], st.rho[:st.n] / st.density0
    lo, hi = (np.array(scene["boundaries"][0][k]) for k in ("min", "max"))
    d, h = st.spacing, st.support
    away = np.all((x[:, [0, 2]] > lo[[0, 2]] + h + d) & (x[:, [0, 2]] < hi[[0, 2]] - h - d), axis=1)
    floor = away & (np.abs(x[:, 1] - (lo[1] + d)) < 1e-6 * d)
    assert floor.sum() >= 25
    assert np.abs(rho[floor] - 1).max() < tolerance, (rho[floor].min(), rho[floor].max())
    assert counts[spacing] == pytest.approx(counts[1.0] / spacing ** 2, rel=0.2), counts


def _decay_rate(nu):
    """−d ln E/dt of the ci Taylor–Green vortex over its first 0.2 s (least squares)."""
    scene = load_scene("taylor_green", [("scale", "ci"), ("end_time", 0.2), ("viscosity", nu)])
    d = pd.DataFrame(run(scene)[0])
    return -np.polyfit(d.time, np.log(d.kinetic_energy), 1)[0]


def test_taylor_green_viscous_decay_is_pinned():
    """The viscous part of the decay, λ(2ν) − λ(ν), against the exact 16π²ν/L²: the numerical
    dissipation (the same at ν and 2ν) cancels. Measured at 32 particles per period, ν = 0.01:
    λ = 3.084 and 4.392 /s, ratio 0.829 (the SPH Laplacian's deficit at this resolution); a
    viscosity coefficient 20 % low gives 0.677, 20 % high 0.977. Band: [0.76, 0.90]."""
    nu = 0.01
    ratio = (_decay_rate(2 * nu) - _decay_rate(nu)) / (16 * math.pi ** 2 * nu)
    assert 0.76 <= ratio <= 0.90, ratio


def test_energy_csv_is_bitwise_identical_for_one_and_two_threads(cli, tmp_path):
    args = ["run", "dam_break", "--set", "scale=ci", "--set", "end_time=0.15", "--quiet"]
    r1 = cli(args + ["--out", str(tmp_path / "t1"), "--threads", "1"])
    r2 = cli(args + ["--out", str(tmp_path / "t2"), "--threads", "2"])
    assert r1.returncode == 0 and r2.returncode == 0, r1.stderr + r2.stderr
    a = (tmp_path / "t1" / "energy.csv").read_bytes()
    b = (tmp_path / "t2" / "energy.csv").read_bytes()
    assert len(a.splitlines()) > 5 and a == b
