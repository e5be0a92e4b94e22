"""The sweeps' pieces (sph.study.sweeps, plan.sweep_settings): the Pareto front against a
hand-made set of points, the axis designs, the error measures against fields whose error is
known, and the plan's checks of a sweep config. The sweeps end to end: tests/test_workflow.py."""
import copy
import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from sph.frames import _save_polydata
from sph.schema import ConfigError
from sph.study import sweeps
from sph.study.plan import sweep_settings, validate_config

ROOT = Path(__file__).resolve().parents[1]
BASE = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())


def test_pareto_front_of_hand_made_points():
    cost = [1, 2, 3, 4, 2, math.nan, 5, 1, 6]
    error = [0.5, 0.3, 0.4, 0.1, 0.6, 0.01, math.inf, 0.45, 0.1]
    # (1, 0.45) beats (1, 0.5); (3, 0.4) and (2, 0.6) are dominated; (6, 0.1) ties (4, 0.1)
    # at a higher cost; non-finite points are left out
    assert sweeps.pareto_front(cost, error) == [7, 1, 3]
    assert sweeps.pareto_front([], []) == []
    # every point of a strictly better-when-dearer set is on the front
    assert sweeps.pareto_front([1, 2, 3], [3, 2, 1]) == [0, 1, 2]


def test_a_pareto_figure_without_a_measured_error_still_draws(tmp_path):
    """A measure no finished run has (every value NaN, e.g. frames not written) leaves its
    panel empty instead of failing on a log axis."""
    from sph.study.figures import pareto
    table = pd.DataFrame({"entry": "hydrostatic", "scene": "hydrostatic", "method": "none",
                          "label": "none", "status": "completed", "cost_seconds": [1.0, 2.0],
                          "floor_pressure": math.nan,
                          "rest_speed": [0.02, 0.01], "particle_radius": [0.03, 0.02]})
    out = tmp_path / "p.png"
    pareto(table, "hydrostatic", "hydrostatic", out, axis_columns=["particle_radius"])
    assert out.stat().st_size > 1000


def test_axis_designs():
    axes = {"a": [1, 2, 3], "b": ["x", "y"]}
    assert sweep_settings(axes, "one_at_a_time") == [
        {"a": 1, "b": "x"}, {"a": 2, "b": "x"}, {"a": 3, "b": "x"}, {"a": 1, "b": "y"}]
    assert len(sweep_settings(axes, "product")) == 6
    assert sweep_settings({}, "product") == [{}]


def _taylor_green_run(tmp_path, scale_velocity=1.0, energy_factor=1.0):
    """A run directory whose last frame holds the exact Taylor–Green field × scale_velocity."""
    U, L, nu, t = 1.0, 1.0, 0.01, 0.5
    k = 2 * math.pi / L
    rng = np.random.default_rng(0)
    x = rng.uniform(0, L, size=(4000, 3))
    a = U * math.exp(-2 * nu * k * k * t)
    u = np.stack([a * np.sin(k * x[:, 0]) * np.cos(k * x[:, 1]),
                  -a * np.cos(k * x[:, 0]) * np.sin(k * x[:, 1]), np.zeros(len(x))], axis=1)
    frames = tmp_path / "frames"
    frames.mkdir()
    _save_polydata(frames / "fluid_00000.vtp", x, {"velocity": scale_velocity * u})
    (frames / "frames.json").write_text(json.dumps([{"time": t, "fluid": "fluid_00000.vtp",
                                                     "solids": None}]))
    times = np.linspace(0, t, 11)
    e = 10.0 * np.exp(-16 * math.pi ** 2 * nu * times / L ** 2)
    e[1:] *= energy_factor
    energy = pd.DataFrame({"time": times, "kinetic_energy": e})
    meta = {"config": {"initial_velocity": {"amplitude": U, "period": L}, "viscosity": nu}}
    return tmp_path, meta, energy


def test_taylor_green_measures_of_the_exact_field_are_zero(tmp_path):
    m = sweeps.taylor_green_measures(*_taylor_green_run(tmp_path))
    assert m["velocity_error"] < 1e-6          # float32 frames
    assert m["energy_error"] < 1e-12
    assert m["velocity_error_time"] == 0.5


def test_taylor_green_measures_of_a_scaled_field(tmp_path):
    m = sweeps.taylor_green_measures(*_taylor_green_run(tmp_path, 0.9, 0.81))
    assert m["velocity_error"] == pytest.approx(0.1, abs=1e-6)
    assert m["energy_error"] == pytest.approx(0.19, abs=1e-12)


def _resting_column(tmp_path, pressure_factor):
    """A run directory whose last frame is a wall-fitted column in a 0.6 m box, 1.2 m deep,
    carrying pressure_factor × ρ0|g|(H − h) as its mean pressure, and one step's pressure a
    third of that (the measure must read the mean)."""
    r, rho0, g = 0.02, 1000.0, 9.81
    d = 2 * r
    side = np.arange(d, 0.6 - 0.5 * d, d)
    up = np.arange(d, 1.2 - 0.5 * d, d)
    x = np.stack(np.meshgrid(side, up, side, indexing="ij"), axis=-1).reshape(-1, 3)
    depth = up.max() + r
    frames = tmp_path / "frames"
    frames.mkdir()
    _save_polydata(frames / "fluid_00000.vtp", x,
                   {"pressure": pressure_factor * rho0 * g * (depth - x[:, 1]) / 3,
                    "pressure_mean": pressure_factor * rho0 * g * (depth - x[:, 1])})
    (frames / "frames.json").write_text(json.dumps([{"time": 1.0, "fluid": "fluid_00000.vtp",
                                                     "solids": None}]))
    energy = pd.DataFrame({"time": [0.0, 0.5, 1.0], "density_error_avg": [0.0, 1e-3, 1e-3],
                           "max_speed": [0.0, 0.05, 0.03]})
    meta = {"config": {"fluid_blocks": [{"min": [0, 0, 0], "max": [0.6, 1.2, 0.6]}],
                       "gravity": [0.0, -g, 0.0], "density0": rho0, "particle_radius": r,
                       "boundaries": [{"min": [0, 0, 0], "max": [0.6, 1.6, 0.6]}]}}
    return tmp_path, meta, energy


@pytest.mark.parametrize("factor", [1.0, 1.03, 0.9])
def test_rest_measures_of_a_known_column(tmp_path, factor):
    m = sweeps.rest_measures(*_resting_column(tmp_path, factor))
    assert m["floor_pressure"] == pytest.approx(abs(factor - 1.0), abs=1e-5)   # float32 frames
    assert m["rest_speed"] == pytest.approx(0.04 / math.sqrt(2 * 9.81 * 1.2))


def _box_run(tmp_path, e_of_t, end=10.0, frame=None):
    """A 3-D Taylor–Green run folder of 32³ particles whose energy per unit mass is e_of_t(t)
    on rows 0.05 s apart, with 2ν⟨½|ω|²⟩ = 0.002 m²/s³ throughout; frame: (x, v) written
    as the 9 s frame."""
    r, rho0 = math.pi / 32, 1000.0
    n = 32 ** 3
    mass = n * rho0 * (2 * r) ** 3
    t = np.round(np.arange(0, end + 1e-9, 0.05), 10)
    nu = 1 / 1600
    energy = pd.DataFrame({"time": t, "kinetic_energy": mass * e_of_t(t), "n_fluid": n,
                           "enstrophy": mass * 0.002 / (2 * nu) + 0 * t})
    cfg = {"density0": rho0, "fluid_volume_factor": 1.0, "particle_radius": r, "viscosity": nu,
           "periodic": {"min": [0.0] * 3, "max": [2 * math.pi] * 3}}
    if frame is not None:
        frames = tmp_path / "frames"
        frames.mkdir()
        _save_polydata(frames / "fluid_00000.vtp", frame[0], {"velocity": frame[1]})
        (frames / "frames.json").write_text(json.dumps([{"time": 9.0, "fluid": "fluid_00000.vtp",
                                                         "solids": None}]))
    return tmp_path, {"config": cfg}, energy


def _bump_reference():
    """A DNS-like reference: −dE/dt a Gaussian bump of 0.0127 at 9 s (σ = 1.5 s) over 0.0005."""
    t = np.round(np.arange(0, 10.0001, 0.05), 10)
    rate = 0.0005 + 0.0122 * np.exp(-0.5 * ((t - 9.0) / 1.5) ** 2)
    e = 0.125 - np.concatenate([[0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * np.diff(t))])
    tc, eps = sweeps.windowed_dissipation_rate(t, e, sweeps.DISSIPATION_WINDOW)
    ref = {"time": t, "energy": e, "window_time": tc, "dissipation": eps,
           "enstrophy_dissipation": rate, "peak_dissipation": float(eps.max()),
           "peak_time": float(tc[eps.argmax()])}
    return ref, (lambda x: np.interp(x, t, e))


def test_turbulence_measures_score_the_curve_and_the_peak_not_the_value_alone(tmp_path):
    """A run on the reference's curve scores 0. One whose bump comes 3 s early, at the right
    height, has a peak error of 0 but a peak 3 s early and an RMS error of 0.35 of the peak,
    and the study's answer does not count it as reaching the peak. A run 20 % low everywhere
    (its ε = 0.8 ε_ref) has peak error 0.2. resolved_share is ∫2ν⟨ζ⟩dt over the energy lost."""
    ref, on_curve = _bump_reference()
    m = sweeps.turbulence_measures(*_box_run(tmp_path / "a", on_curve), reference=ref)
    assert m["dissipation_error"] < 1e-9 and m["peak_error"] < 1e-9
    assert m["peak_time"] == pytest.approx(9.0, abs=0.051)
    lost = 0.125 - on_curve(10.0)
    assert m["resolved_share"] == pytest.approx(0.002 * 10 / lost, rel=1e-6)
    early_t = np.round(np.arange(0, 10.0001, 0.05), 10)
    early_rate = 0.0005 + 0.0122 * np.exp(-0.5 * ((early_t - 6.0) / 1.5) ** 2)
    early_e = 0.125 - np.concatenate([[0], np.cumsum(0.5 * (early_rate[1:] + early_rate[:-1])
                                                     * np.diff(early_t))])
    early = sweeps.turbulence_measures(
        *_box_run(tmp_path / "b", lambda x: np.interp(x, early_t, early_e)), reference=ref)
    assert early["peak_error"] < 0.01
    assert early["peak_time_shift"] == pytest.approx(-3.0, abs=0.06)
    assert early["peak_miss"] == pytest.approx(3.0 / 9.0, abs=0.01)    # its time, not its value
    assert early["dissipation_error"] > 0.3
    low = sweeps.turbulence_measures(
        *_box_run(tmp_path / "c", lambda x: 0.125 - 0.8 * (0.125 - on_curve(x))), reference=ref)
    assert low["peak_error"] == pytest.approx(0.2, abs=1e-9)
    assert low["peak_miss"] == pytest.approx(0.2, abs=1e-9)             # its value: on time
    rows = pd.DataFrame([{"method": "none", "label": "none", "particle_radius": math.pi / 32,
                          "cost_seconds": 10.0, **early},
                         {"method": "micropolar", "label": "MP", "particle_radius": math.pi / 16,
                          "cost_seconds": 1.0, **m}])
    answer = sweeps.peak_answer(rows, ["particle_radius"])
    assert answer.startswith("No none run reaches the DNS peak") and "16³" in answer
    assert "the closest: 32³" in answer and "3 s early" in answer
    rows.loc[0, ["peak_time_shift", "peak_miss"]] = [-0.5, 0.5 / 9.0]
    assert sweeps.peak_answer(rows, ["particle_radius"]).startswith(
        "none reaches the DNS peak of −dE/dt (value and time within 10%) first at 32³")
    assert m["energy_gain"] == 0.0 and early["energy_gain"] == 0.0


def test_a_run_that_gains_energy_is_measured_and_left_out_of_the_answers(tmp_path):
    """The unforced box only loses energy. A run on the reference's curve that climbs by 5 %
    of E(0) between its rows at 8 and 8.05 s (the 64³ SSPH run gains 4.8 % by 8.3 s) has that
    climb, less the curve's own fall over the row, as its energy_gain;
    the answers name it and count only the other run, and the turbulent answer no longer has
    a none run reaching the peak."""
    ref, on_curve = _bump_reference()
    e0 = float(on_curve(0.0))
    climbing = lambda x: on_curve(x) + 0.05 * e0 * np.clip((x - 8.0) / 0.05, 0.0, 1.0)  # noqa
    gain = sweeps.turbulence_measures(*_box_run(tmp_path / "g", climbing), reference=ref)
    assert gain["energy_gain"] == pytest.approx(0.05 - (on_curve(8.0) - on_curve(8.05)) / e0,
                                                rel=1e-6)
    assert gain["energy_gain"] > 0.045
    calm = sweeps.turbulence_measures(*_box_run(tmp_path / "c", on_curve), reference=ref)
    base = {"entry": "taylor_green_3d", "scene": "taylor_green_3d", "status": "completed",
            "method": "none", "label": "none"}
    table = pd.DataFrame([{**base, "particle_radius": math.pi / 32, "cost_seconds": 10.0, **gain},
                          {**base, "particle_radius": math.pi / 16, "cost_seconds": 1.0, **calm}])
    table.loc[1, ["peak_miss", "peak_error"]] = [0.3, 0.3]       # the calm one misses the peak
    lines = sweeps.tradeoff_answers(table, {"axes": {}, "scenes": []})["taylor_green_3d"]
    assert lines[0].startswith("1 finished run(s) gain kinetic energy")
    assert "particle_radius = 0.0981748: +4." in lines[0]        # the 32³ run, with its gain
    assert "particle_radius = 0.19635" not in lines[0]          # the calm run is not named
    assert lines[-1].startswith("No none run reaches the DNS peak") and "the closest: 16³" in \
        lines[-1]


@pytest.mark.parametrize("offset, slope", [(0.5, -5 / 3), (0.0, -5 / 3 - 0.45)])
def test_turbulence_measures_read_the_spectrum_of_the_9_s_frame(tmp_path, offset, slope):
    """A frame holding one Fourier mode per shell, a_m² ∝ m^(−5/3) (m = 2 … 8), on the 32³
    lattice: on the start's sites the slope over 2 ≤ k ≤ 8 is −5/3 to 1 %; half a spacing off
    them, the grid's cloud-in-cell mean steepens it by 0.45 (measured −2.113)."""
    ref, on_curve = _bump_reference()
    g = (np.arange(32) + offset) * 2 * math.pi / 32
    x = np.stack(np.meshgrid(g, g, g, indexing="ij"), axis=-1).reshape(-1, 3)
    v = np.zeros_like(x)
    for m in range(2, 9):
        v[:, 0] += math.sqrt(m ** (-5 / 3)) * np.sin(m * x[:, 1] + 0.3)
    m = sweeps.turbulence_measures(*_box_run(tmp_path, on_curve, frame=(x, v)), reference=ref)
    assert m["spectrum_time"] == 9.0
    assert m["spectral_slope"] == pytest.approx(slope, abs=0.02)


def test_reference_measures():
    t = np.linspace(0, 2, 21)
    ref = pd.DataFrame({"time": t, "kinetic_energy": 1 + t, "enstrophy": 2 + t})
    same = sweeps.reference_measures(ref, ref)
    assert same == {"energy_error": 0.0, "enstrophy_ratio": 1.0}
    more = sweeps.reference_measures(ref.assign(kinetic_energy=1.1 * (1 + t),
                                                enstrophy=3 * (2 + t)), ref)
    assert more["energy_error"] == pytest.approx(0.1)
    assert more["enstrophy_ratio"] == pytest.approx(3.0)
    # a run that stopped half way is compared on the rows it reached
    half = sweeps.reference_measures(ref[ref["time"] <= 1.0], ref)
    assert half["energy_error"] == pytest.approx(0.0)


def _sweep_config(**small):
    cfg = copy.deepcopy(BASE)
    cfg["tradeoff"]["small"].update(small)
    for s in ("tradeoff", "extremes"):
        cfg[s]["full"]["enabled"] = False
    cfg["extremes"]["small"]["enabled"] = False
    return cfg


def test_a_sweep_plans_every_entry_method_and_setting():
    cfg = _sweep_config(scenes=[{"name": "taylor_green", "axes": {"particle_radius": [
        0.015625, 0.0208333]}}], axes={"cfl_factor": [0.5, 1.0]},
        methods=[{"method": "none", "params": {}},
                 {"method": "vc", "params": {"relax_factor": [0.2, 0.4]}}])
    plan = validate_config(cfg)
    runs = plan.group("tradeoff_small")
    assert len(runs) == 3 * 3             # (none + 2 α) × (base + 1 radius + 1 CFL)
    assert len({r.path for r in runs}) == len(runs)
    one = [r for r in runs if r.method == "velocity_correction"
           and r.params["relax_factor"] == 0.2 and dict(r.overrides)["cfl_factor"] == 1.0]
    assert len(one) == 1 and "cfl_factor=1" in one[0].tag and "particle_radius=0.015625" in one[0].tag
    # the study's own runs are not changed by a sweep
    assert len(plan.study()) == 22


def test_two_entries_of_one_scene_need_ids():
    entry = {"name": "dam_break", "axes": {"cfl_factor": [0.5]}}
    cfg = _sweep_config(scenes=[entry, copy.deepcopy(entry)])
    with pytest.raises(ConfigError, match=r"tradeoff\.small\.scenes\.1.*id"):
        validate_config(cfg)
    cfg = _sweep_config(scenes=[entry, {**copy.deepcopy(entry), "id": "dam_break_2"}])
    plan = validate_config(cfg)
    assert {r.entry for r in plan.group("tradeoff_small")} == {"dam_break", "dam_break_2"}


def test_a_bad_axis_value_stops_the_plan_naming_the_entry():
    cfg = _sweep_config(scenes=[{"name": "dam_break", "axes": {"cfl_factor": [0.5, -1.0]}}])
    with pytest.raises(ConfigError, match=r"tradeoff\.small\.scenes\.0 \(dam_break\).*cfl_factor"):
        validate_config(cfg)
    cfg = _sweep_config(scenes=[{"name": "taylor_green", "axes": {"particle_radius": [0.04]}}])
    with pytest.raises(ConfigError, match="period"):      # too coarse for the periodic box
        validate_config(cfg)


def test_frame_spectra_give_each_frame_its_own_spectrum(tmp_path):
    """Two frames on the 16³ lattice's sites, each one Fourier mode: v_x = 0.3 sin(2y) at 1 s
    and 0.1 sin(5y) at 2 s. Each frame's rows put its energy ½⟨|v|²⟩ = a²/4 in its own shell
    (Σ E Δk, to the frames' float32: 1e-6) and nothing in the others (< 1e-12); a run without
    frames has no rows."""
    r = math.pi / 16
    g = (np.arange(16) + 0.5) * 2 * math.pi / 16
    x = np.stack(np.meshgrid(g, g, g, indexing="ij"), axis=-1).reshape(-1, 3)
    frames = tmp_path / "frames"
    frames.mkdir()
    modes = {1.0: (0.3, 2), 2.0: (0.1, 5)}
    index = []
    for i, (time, (a, m)) in enumerate(modes.items()):
        v = np.zeros_like(x)
        v[:, 0] = a * np.sin(m * x[:, 1])
        _save_polydata(frames / f"fluid_{i:05d}.vtp", x, {"velocity": v})
        index.append({"time": time, "fluid": f"fluid_{i:05d}.vtp", "solids": None})
    (frames / "frames.json").write_text(json.dumps(index))
    cfg = {"particle_radius": r, "periodic": {"min": [0.0] * 3, "max": [2 * math.pi] * 3}}
    spec = sweeps.frame_spectra(tmp_path, cfg)
    assert sorted(spec["time"].unique()) == [1.0, 2.0]
    for time, (a, m) in modes.items():
        rows = spec[spec["time"] == time]
        energy = rows["energy"].to_numpy() * 1.0            # Δk = 2π/(2π) = 1 1/m
        assert energy[rows["k"].to_numpy() == m].sum() == pytest.approx(a * a / 4, rel=1e-6)
        assert energy[rows["k"].to_numpy() != m].sum() < 1e-12
    assert sweeps.frame_spectra(tmp_path / "none", cfg).empty


def test_the_dissipation_panel_keeps_its_scale_and_names_the_curves_it_cuts(tmp_path):
    """A run that gains energy (−dE/dt down to −0.2 m²/s³) would squash the DNS-sized curves:
    the panel stays at −0.5…2.5 × the DNS's peak and names that run, not the one on the
    reference's curve."""
    import matplotlib.pyplot as plt
    from sph.study.figures import turbulence_panels
    _, on_curve = _bump_reference()
    rows = []
    for name, e_of_t in (("calm", on_curve), ("gainer", lambda t: 0.125 + 0.01 * t ** 2)):
        run_dir, meta, energy = _box_run(tmp_path / name, e_of_t)
        run_dir.mkdir(parents=True, exist_ok=True)
        (run_dir / "run.json").write_text(json.dumps(meta))
        energy.to_csv(run_dir / "energy.csv", index=False)
        rows.append({"entry": "taylor_green_3d", "method": "none", "label": name, "path": name,
                     "particle_radius": math.pi / 32, "status": "completed"})
    fig, (rate, spec) = plt.subplots(1, 2)
    turbulence_panels(rate, spec, pd.DataFrame(rows), tmp_path,
                      pd.DataFrame(columns=["path", "time", "k", "energy"]))
    peak = sweeps.turbulence_reference()["peak_dissipation"]
    assert rate.get_ylim() == pytest.approx((-0.5 * peak, 2.5 * peak))
    notes = [t.get_text().replace("\n", " ") for t in rate.texts]
    assert len(notes) == 1 and notes[0].startswith("1 curve(s) leave the panel: gainer, 32³")
    plt.close(fig)
