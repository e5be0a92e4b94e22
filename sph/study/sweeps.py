"""The two sweeps a user asks for, as tidy tables and the sentences that answer them.

tradeoff: accuracy against a known answer, and what it cost, for every method × parameter ×
          axis setting (particle radius, CFL factor, density tolerance ...). The measures,
          per scene (docs/methods.md §7):
            taylor_green       velocity_error  ‖v − u‖₂/‖u‖₂ at the last frame against the
                                               exact u = U e^(−2νk²t)(sin kx cos ky, −cos kx sin ky)
                               energy_error    mean |E/E_exact − 1| over the rows, E_exact =
                                               E0 e^(−16π²νt/L²)
            rotating_cylinder  energy_error    |E(end)/E(0) − 1| (the exact rigid rotation keeps E)
            hydrostatic        floor_pressure  |p_floor/(ρ0|g|H) − 1|, p_floor from a linear
                                               fit over the bulk of the last frame's pressure,
                                               its mean over the steps since the frame before
                               rest_speed      mean max speed over the second half / √(2|g|H)
            taylor_green_3d    dissipation_error  RMS(ε − ε_ref)/ε_DNS over the run's rows,
                                               ε = −dE/dt over 1 s windows, ε_ref the same of
                                               the 128³ spectral reference (turbulent answer),
                                               ε_DNS = 0.0127 the 512³ DNS's peak
                               energy_gain     max over t of (E(t) − min_{s≤t} E(s))/E(0):
                                               above ENERGY_GAIN_LIMIT a run is left out of
                                               the answers and the Pareto fronts
                               peak_miss       the peak's value or time, whichever is
                                               further off: max(|max ε / ε_DNS − 1|,
                                               |t_peak − t_DNS| / t_DNS); peak_error and
                                               peak_time_shift are its two parts
            any other scene    energy_error    RMS(E − E_ref)/RMS(E_ref) on the reference's rows,
                                               E_ref the finest `none` run of the sweep
                               enstrophy_ratio mean enstrophy over the second half / E_ref's
extremes: for every run, finite or diverged (time, reason), max speed, max density error and
          the late kinetic energy relative to `none` at the same axis setting.
"""
import math
from pathlib import Path

import numpy as np
import pandas as pd

from ..diagnostics import hydrostatic_fit
from ..scenes.build import taylor_green_velocity
from .collect import frame_list, read_points, read_run
from .plan import entry_id, fmt_value, label_of, param_value, primary_of
from .readings import micropolar_step_limit
from .spectra import energy_spectrum, spectral_slope, windowed_dissipation_rate


def sweep_runs(plan, sweep, variant):
    return plan.group(f"{sweep}_{variant}")


def axis_keys(cfg):
    """The axis keys of a sweep config, the entries' own axes first, in order."""
    keys = []
    for sc in cfg["scenes"]:
        keys += [k for k in sc["axes"] if k not in keys]
    return keys + [k for k in cfg["axes"] if k not in keys]


def entry_scenes(cfg):
    """Entry id -> scene name, in the config's order."""
    return {entry_id(sc): sc["name"] for sc in cfg["scenes"]}


def _axis_values(run, keys):
    ov = dict(run.overrides)
    return {k: ov.get(k) for k in keys}


# --- accuracy measures ------------------------------------------------------------------------

def _second_half(energy):
    return energy[energy["time"] >= 0.5 * energy["time"].iloc[-1]]


def relative_l2(v, u):
    """‖v − u‖₂ / ‖u‖₂ over every particle and component."""
    return float(np.sqrt(((v - u) ** 2).sum() / (u ** 2).sum()))


def taylor_green_measures(run_dir, meta, energy):
    cfg = meta["config"]
    iv = cfg["initial_velocity"]
    amplitude, period, nu = iv["amplitude"], iv["period"], cfg["viscosity"]
    t = energy["time"].to_numpy()
    e = energy["kinetic_energy"].to_numpy()
    exact = e[0] * np.exp(-16 * math.pi ** 2 * nu * t / period ** 2)
    out = {"energy_error": float(np.mean(np.abs(e[1:] / exact[1:] - 1.0))) if len(t) > 1
           else math.nan, "velocity_error": math.nan, "velocity_error_time": math.nan}
    frames = frame_list(run_dir)
    if frames:
        time, fluid, _ = frames[-1]
        x, arrays = read_points(fluid)
        if "velocity" in arrays:
            u = taylor_green_velocity(x.astype(float), amplitude, period, nu, time)
            out["velocity_error"] = relative_l2(arrays["velocity"].astype(float), u)
            out["velocity_error_time"] = float(time)
    return out


def rotation_measures(run_dir, meta, energy):
    e = energy["kinetic_energy"].to_numpy()
    return {"energy_error": float(abs(e[-1] / e[0] - 1.0))}


def rest_measures(run_dir, meta, energy):
    cfg = meta["config"]
    block = cfg["fluid_blocks"][0]
    depth = block["max"][1] - block["min"][1]
    g = float(np.linalg.norm(cfg["gravity"]))
    late = _second_half(energy)
    out = {"rest_speed": float(late["max_speed"].mean() / math.sqrt(2 * g * depth)),
           "floor_pressure": math.nan}
    frames = frame_list(run_dir)
    if frames:
        x, arrays = read_points(frames[-1][1])
        if "pressure" in arrays:
            walls = cfg["boundaries"][0]
            r = cfg["particle_radius"]
            p = arrays.get("pressure_mean", arrays["pressure"])   # one step's swings ±50 %
            p_floor, _, height = hydrostatic_fit(x.astype(float), p.astype(float),
                                                 walls["min"], walls["max"], r, 4 * r)
            out["floor_pressure"] = abs(p_floor / (cfg["density0"] * g * height) - 1.0)
    return out


# the 3-D Taylor–Green vortex's reference: benchmarks/tgv_spectral.py at 128³ (docs/methods.md §8)
TURBULENCE_REFERENCE = (Path(__file__).resolve().parents[2] / "reports" / "reference"
                        / "taylor_green_3d" / "spectral_re1600_128.csv")
TURBULENCE_SPECTRA = TURBULENCE_REFERENCE.with_name(TURBULENCE_REFERENCE.stem + "_spectra.csv")
# the published 512³ spectral DNS's peak of −dE/dt and its time (van Rees et al. 2011, the
# reference of the High-Order CFD Workshop's case C3.5): the 128³ curve's own peak is 8 % higher
DNS_PEAK_DISSIPATION = 0.0127   # m²/s³
DNS_PEAK_TIME = 9.0             # s
DISSIPATION_WINDOW = 1.0      # s: ε = −dE/dt over windows this long (a run's E jitters)
SPECTRUM_TIME = 9.0           # s: the spectrum is read at the frame nearest the DNS peak
# The box is unforced, so its kinetic energy can only fall: a run whose E climbs more than this
# fraction of E(0) above its lowest value so far is running away (the tensile instability
# returns at 64³ from ~4 s), and its peak and errors are not counted in the answers or fronts
ENERGY_GAIN_LIMIT = 0.01


def slope_range(n):
    """The shells (k in 1/m) of the slope on an n³ grid of the 2π box: 2 to n/4, below the
    grid's Nyquist n/2 and its cloud-in-cell damping."""
    return 2.0, max(4.0, n / 4.0)


def turbulence_reference(path=TURBULENCE_REFERENCE):
    """The spectral reference's curve per unit mass (t, E, ε over DISSIPATION_WINDOW,
    ν⟨|ω|²⟩) and the published DNS's peak of −dE/dt (value, time), which the peak measures
    read."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: the Taylor–Green reference is missing; make it with "
                                "`python benchmarks/tgv_spectral.py`")
    ref = pd.read_csv(path)
    t, e = ref["time"].to_numpy(), ref["kinetic_energy"].to_numpy()
    tc, eps = windowed_dissipation_rate(t, e, DISSIPATION_WINDOW)
    return {"time": t, "energy": e, "window_time": tc, "dissipation": eps,
            "enstrophy_dissipation": ref["enstrophy_dissipation"].to_numpy(),
            "peak_dissipation": DNS_PEAK_DISSIPATION, "peak_time": DNS_PEAK_TIME}


def specific_energy(energy, cfg):
    """(t, E per unit mass (m²/s²), 2ν⟨½|∇×v|²⟩ (m²/s³)) of a run's rows: the box's mass is
    n_fluid ρ0 f d³."""
    mass = energy["n_fluid"].to_numpy() * cfg["density0"] * cfg["fluid_volume_factor"] \
        * (2 * cfg["particle_radius"]) ** 3
    return (energy["time"].to_numpy(), energy["kinetic_energy"].to_numpy() / mass,
            2 * cfg["viscosity"] * energy["enstrophy"].to_numpy() / mass)


def frame_spectrum(fluid_file, cfg):
    """(k, E(k), n) of one frame's fluid particles on an n³ grid of one node per particle
    spacing, its nodes on the start's lattice sites (`centered`: half a spacing in from the
    box's edge). The grid's cloud-in-cell mean is a low-pass filter for particles off its
    nodes: half a spacing off, it halves E at k = n/4 and steepens the slope over
    2 ≤ k ≤ n/4 by 0.45 (tests/test_study_sweeps.py)."""
    x, arrays = read_points(fluid_file)
    per = cfg["periodic"]
    length = per["max"][0] - per["min"][0]
    n = int(round(length / (2 * cfg["particle_radius"])))
    lo = np.array(per["min"], dtype=float) + cfg["particle_radius"]
    k, e = energy_spectrum(x.astype(float), arrays["velocity"].astype(float), lo, length, n)
    return k, e, n


def box_spectrum(run_dir, cfg, at=SPECTRUM_TIME):
    """(frame time, k, E(k), n) of the frame nearest `at` s (frame_spectrum), or None
    without frames."""
    frames = frame_list(run_dir)
    if not frames:
        return None
    time, fluid, _ = min(frames, key=lambda f: abs(f[0] - at))
    return (time, *frame_spectrum(fluid, cfg))


def frame_spectra(run_dir, cfg):
    """Every frame's spectrum (frame_spectrum) as rows time (s), k (1/m), energy (E(k),
    m³/s²); no rows without frames."""
    parts = []
    for time, fluid, _ in frame_list(run_dir):
        k, e, _ = frame_spectrum(fluid, cfg)
        parts.append(pd.DataFrame({"time": time, "k": k, "energy": e}))
    return pd.concat(parts, ignore_index=True) if parts else \
        pd.DataFrame(columns=["time", "k", "energy"])


def turbulence_spectra(plan, results, variant):
    """The spectrum of every frame of every 3-D Taylor–Green run of a trade-off variant that
    wrote frames (diverged runs up to their last frame): rows path, status, time, k, energy;
    the variant's table (tradeoff_table) names each path's method and settings."""
    parts = []
    for r in sweep_runs(plan, "tradeoff", variant):
        if r.scene != "taylor_green_3d":
            continue
        meta, _ = read_run(results, r)
        if meta is None:
            continue
        spec = frame_spectra(Path(results) / r.path, meta["config"])
        parts.append(spec.assign(path=r.path, status=meta.get("status"))
                     [["path", "status", "time", "k", "energy"]])
    return pd.concat(parts, ignore_index=True) if parts else \
        pd.DataFrame(columns=["path", "status", "time", "k", "energy"])


def turbulence_measures(run_dir, meta, energy, reference=None):
    """The 3-D Taylor–Green vortex against the spectral reference (docs/methods.md §8)."""
    ref = reference or turbulence_reference()
    cfg = meta["config"]
    t, e, resolved = specific_energy(energy, cfg)
    out = {k: math.nan for k in ("dissipation_error", "energy_gain", "peak_miss", "peak_error",
                                 "peak_dissipation",
                                 "peak_time", "peak_time_shift", "resolved_share",
                                 "spectral_slope", "spectrum_time")}
    if len(t) < 3 or t[-1] - t[0] < DISSIPATION_WINDOW:
        return out
    out["energy_gain"] = float(np.max(e - np.minimum.accumulate(e)) / e[0])
    tc, eps = windowed_dissipation_rate(t, e, DISSIPATION_WINDOW)
    keep = tc <= ref["window_time"][-1] + 1e-9
    tc, eps = tc[keep], eps[keep]
    if not len(tc):
        return out
    eps_ref = np.interp(tc, ref["window_time"], ref["dissipation"])
    top, t_ref = ref["peak_dissipation"], ref["peak_time"]
    i = int(np.argmax(eps))
    lost = e[0] - e[-1]
    out.update(dissipation_error=float(np.sqrt(np.mean((eps - eps_ref) ** 2))) / top,
               peak_error=abs(float(eps[i]) / top - 1.0), peak_dissipation=float(eps[i]),
               peak_time=float(tc[i]), peak_time_shift=float(tc[i]) - t_ref,
               # a peak is as far off as its worse part: a start-up drain at 0.5 s of the
               # DNS's height misses by 94 %, about as much as a peak on time at twice it
               peak_miss=max(abs(float(eps[i]) / top - 1.0), abs(float(tc[i]) - t_ref) / t_ref),
               # the share of the energy lost that the resolved velocity gradients dissipate
               # (1 in a resolved flow; the rest is the scheme's own dissipation)
               resolved_share=float(np.sum(0.5 * (resolved[1:] + resolved[:-1]) * np.diff(t))
                                    / lost) if lost > 0 else math.nan)
    spec = box_spectrum(run_dir, cfg)
    if spec is not None:
        time, k, ek, n = spec
        lo, hi = slope_range(n)
        out.update(spectrum_time=time, spectral_slope=spectral_slope(k, ek, lo, hi))
    return out


def reference_measures(energy, ref):
    """Against the finest none run of the sweep (scenes without a known answer)."""
    if ref is None:
        return {"energy_error": math.nan, "enstrophy_ratio": math.nan}
    tr = ref["time"].to_numpy()
    keep = tr <= energy["time"].iloc[-1] + 1e-12
    e = np.interp(tr[keep], energy["time"], energy["kinetic_energy"])
    er = ref["kinetic_energy"].to_numpy()[keep]
    late, late_ref = _second_half(energy), _second_half(ref)
    rms = math.sqrt(float(np.mean(er ** 2))) if len(er) else math.nan
    return {"energy_error": math.sqrt(float(np.mean((e - er) ** 2))) / rms if rms else math.nan,
            "enstrophy_ratio": float(late["enstrophy"].mean() / late_ref["enstrophy"].mean())
            if late_ref["enstrophy"].mean() > 0 else math.nan}


# scene -> (its measures, the error measures drawn and judged, the primary one first)
KNOWN_ANSWERS = {"taylor_green": (taylor_green_measures, ["velocity_error", "energy_error"]),
                 "rotating_cylinder": (rotation_measures, ["energy_error"]),
                 "hydrostatic": (rest_measures, ["floor_pressure", "rest_speed"]),
                 "taylor_green_3d": (turbulence_measures, ["dissipation_error", "peak_miss"])}
MEASURE_TEXT = {
    "velocity_error": "velocity L2 error against the exact field (last frame)",
    "energy_error": "kinetic-energy error",
    "floor_pressure": "floor pressure error |p_floor/(ρ0|g|H) − 1| (last frame's mean pressure)",
    "rest_speed": "spurious speed at rest / √(2|g|H)",
    "enstrophy_ratio": "late enstrophy / the finest none run's",
    "dissipation_error": "RMS error of −dE/dt against the 128³ spectral curve / the DNS's peak",
    "peak_error": "error of the peak of −dE/dt against the 512³ DNS's",
    "peak_miss": "peak miss: the worse of the peak's value and time errors",
}


def measures_of(scene):
    """The error measures of a scene, its primary one first (a scene without a known answer:
    the energy error against the finest none run)."""
    return KNOWN_ANSWERS[scene][1] if scene in KNOWN_ANSWERS else ["energy_error"]


# --- tables -----------------------------------------------------------------------------------

def _base_row(run, keys, pkeys):
    return {"entry": run.entry or run.scene, "scene": run.scene, "method": run.method,
            "label": run.label, "path": run.path,
            **{k: param_value(run, k) if k in run.params else math.nan for k in pkeys},
            **_axis_values(run, keys)}


def _param_keys(runs):
    keys = []
    for r in runs:
        keys += [k for k in sorted(r.params) if k not in keys]
    return keys


def _cost(meta):
    """A run's cost: cost_seconds is the loop's CPU time over every thread (the work done,
    which another job on the host barely changes), its wall time for a run.json without it."""
    loop = float(meta.get("loop_seconds") or 0.0)
    cpu = meta.get("loop_cpu_seconds")
    cpu = float(cpu) if cpu is not None else math.nan
    return {"status": meta.get("status"), "reason": meta.get("reason", ""),
            "end_time_reached": meta.get("end_time_reached"), "steps": meta.get("steps"),
            "n_fluid": meta.get("n_fluid"), "loop_seconds": loop, "cpu_seconds": cpu,
            "cost_seconds": cpu if math.isfinite(cpu) else loop,
            "fluid_particle_steps": float(meta.get("fluid_particle_steps_per_second") or 0) * loop,
            "peak_rss_mb": meta.get("peak_rss_mb", math.nan),
            "mean_density_iterations": meta.get("mean_density_iterations")}


def _finest_none(runs, loaded, entry):
    """The energy table of the entry's finest (smallest radius, then cheapest) none run."""
    best = None
    for r in runs:
        meta, energy = loaded[r.path]
        if r.entry != entry or r.method != "none" or meta is None or \
                meta.get("status") != "completed":
            continue
        key = (meta["config"]["particle_radius"], -float(meta.get("loop_seconds") or 0))
        if best is None or key < best[0]:
            best = (key, energy, r.path)
    return (best[1], best[2]) if best else (None, None)


def tradeoff_table(plan, results, variant):
    cfg = plan.config["tradeoff"][variant]
    runs = sweep_runs(plan, "tradeoff", variant)
    keys, pkeys = axis_keys(cfg), _param_keys(runs)
    loaded = {r.path: read_run(results, r) for r in runs}
    refs = {e: _finest_none(runs, loaded, e) for e in {r.entry for r in runs}}

    def measure(r, meta, energy):
        finished = meta.get("status") == "completed"
        if r.scene in KNOWN_ANSWERS:
            m = KNOWN_ANSWERS[r.scene][0](Path(results) / r.path, meta, energy)
        else:
            ref, ref_path = refs[r.entry]
            # the reference itself has no error to show (it is the answer)
            m = reference_measures(energy, ref if r.path != ref_path else None)
            m["reference"] = "(this run)" if r.path == ref_path else ref_path or ""
        if not finished:     # a diverged run has no error to put on a front
            m = {k: (math.nan if isinstance(v, float) else v) for k, v in m.items()}
        return {"particle_radius": meta["config"]["particle_radius"], **m}

    return _table(runs, loaded, keys, pkeys, measure)


def _table(runs, loaded, keys, pkeys, measure):
    """One row per run: its entry, method, params and axis values, its cost, then what
    measure(run, meta, energy) gives; a run without run.json is 'missing'."""
    rows = []
    for r in runs:
        meta, energy = loaded[r.path]
        row = _base_row(r, keys, pkeys)
        if meta is None:
            rows.append({**row, "status": "missing", "reason": "no run.json"})
            continue
        rows.append({**row, **_cost(meta), **measure(r, meta, energy)})
    return pd.DataFrame(rows)


def extremes_table(plan, results, variant, curl_max_r=None):
    """curl_max_r: μ_max r of sph.study.readings (MP's linear step limit; None: not given)."""
    cfg = plan.config["extremes"][variant]
    runs = sweep_runs(plan, "extremes", variant)
    keys, pkeys = axis_keys(cfg), _param_keys(runs)
    loaded = {r.path: read_run(results, r) for r in runs}

    def late_mean(energy):
        t = energy["time"]
        return float(energy[t >= 0.75 * t.iloc[-1]]["kinetic_energy"].mean())

    none_late = {}
    for r in runs:
        meta, energy = loaded[r.path]
        if r.method == "none" and meta is not None and meta.get("status") == "completed":
            none_late[(r.entry, tuple(_axis_values(r, keys).items()))] = late_mean(energy)

    def measure(r, meta, energy):
        base = none_late.get((r.entry, tuple(_axis_values(r, keys).items())))
        cfg = meta["config"]
        spacing = 2 * cfg["particle_radius"]
        kept = len(energy) - 1 if meta.get("status") == "diverged" and len(energy) > 1 \
            else len(energy)
        limit = math.nan
        if r.method == "micropolar" and curl_max_r is not None:
            tb = cfg["turbulence"]
            limit = micropolar_step_limit(tb["transfer_coefficient"], tb["inverse_inertia"],
                                          curl_max_r / cfg["particle_radius"])
        return {"max_speed": float(energy["max_speed"].max()),
                "max_density_error": float(energy["density_error_max"].max()),
                # the engine's CFL factor reached, u_max Δt / (0.4 d) (docs/methods.md §1.7),
                # before a diverged run's last row (the blow-up itself)
                "max_cfl": float((energy["max_speed"] * energy["dt"])[:kept].max()
                                 / (0.4 * spacing)),
                "step_limit": limit,
                "late_energy_ratio": late_mean(energy) / base
                if base and meta.get("status") == "completed" else math.nan}

    return _table(runs, loaded, keys, pkeys, measure)


# --- the Pareto front and the answers ---------------------------------------------------------

def runaway(rows):
    """Boolean Series: the rows whose kinetic energy runs away (energy_gain above
    ENERGY_GAIN_LIMIT; False where the scene has no such measure)."""
    if "energy_gain" not in rows:
        return pd.Series(False, index=rows.index)
    return rows["energy_gain"].astype(float) > ENERGY_GAIN_LIMIT


def pareto_front(cost, error):
    """Indices of the points no other point beats in both cost and error (lower is better),
    ordered by cost. Points with a non-finite cost or error are left out."""
    cost, error = np.asarray(cost, dtype=float), np.asarray(error, dtype=float)
    ok = np.flatnonzero(np.isfinite(cost) & np.isfinite(error))
    order = ok[np.lexsort((error[ok], cost[ok]))]
    front, best = [], math.inf
    for i in order:
        if error[i] < best:
            front.append(int(i))
            best = error[i]
    return front


def setting_text(row, keys):
    parts = [row["label"]]
    for k in keys:
        v = row.get(k)
        if v is not None and not (isinstance(v, float) and math.isnan(v)):
            parts.append(f"{k.split('.')[-1]} = {fmt_value(v)}")
    return ", ".join(parts)


def tradeoff_answers(table, cfg, thresholds=(0.05, 0.2)):
    """Per scene entry, the sentences that answer the user's question, with the numbers from
    table."""
    keys = ["particle_radius"] + [k for k in axis_keys(cfg) if k != "particle_radius"]
    out = {}
    for entry, t in table.groupby("entry", sort=False):
        measure = measures_of(t["scene"].iloc[0])[0]
        if measure not in t:
            continue
        ok = t[(t["status"] == "completed") & np.isfinite(t[measure].astype(float))]
        lines = []
        gaining = runaway(ok)
        if gaining.any():
            lines.append(f"{int(gaining.sum())} finished run(s) gain kinetic energy (more than "
                         f"{ENERGY_GAIN_LIMIT:.0%} of E(0) above their lowest, in an unforced "
                         "box): not counted below ("
                         + "; ".join(f"{setting_text(r, keys)}: +{r['energy_gain']:.1%}"
                                     for _, r in ok[gaining].iterrows()) + ").")
            ok = ok[~gaining]
        for thr in thresholds:
            good = ok[ok[measure] <= thr]
            if good.empty:
                best = ok.loc[ok[measure].idxmin()] if not ok.empty else None
                lines.append(f"No setting reaches {MEASURE_TEXT[measure]} ≤ {thr:.0%}"
                             + (f" (the best: {best[measure]:.3g}, {setting_text(best, keys)}, "
                                f"{best['cost_seconds']:.3g} s)." if best is not None else "."))
            else:
                c = good.loc[good["cost_seconds"].idxmin()]
                lines.append(f"Cheapest setting with {MEASURE_TEXT[measure]} ≤ {thr:.0%}: "
                             f"{setting_text(c, keys)} ({c[measure]:.3g}, {c['cost_seconds']:.3g} s "
                             f"of CPU).")
        none = ok[ok["method"] == "none"]
        beats = []
        for _, r in ok[ok["method"] != "none"].iterrows():
            finer = none[(none["particle_radius"] < r["particle_radius"] - 1e-12)
                         & (none["cost_seconds"] > r["cost_seconds"])
                         & (none[measure] >= r[measure])]
            if not finer.empty:
                n = finer.loc[finer[measure].idxmin()]
                beats.append((r, n))
        if beats:
            r, n = min(beats, key=lambda rn: rn[0][measure])
            same = none
            for k in keys:                     # none at the VC/MP run's own setting
                if k in none and pd.notna(r.get(k)):
                    same = same[np.isclose(same[k].astype(float), float(r[k]))]
            own = (f"; none at that run's own setting: {same[measure].iloc[0]:.3g} in "
                   f"{same['cost_seconds'].iloc[0]:.3g} s" if len(same) == 1 else "")
            lines.append(f"{len(beats)} coarse VC/MP run(s) reach the accuracy of a finer none "
                         f"run at less cost; the most accurate: {setting_text(r, keys)} "
                         f"({r[measure]:.3g} in {r['cost_seconds']:.3g} s) against none at "
                         f"particle_radius = {fmt_value(n['particle_radius'])} ({n[measure]:.3g} "
                         f"in {n['cost_seconds']:.3g} s){own}.")
        else:
            lines.append("No coarse VC or MP run reaches the accuracy of a finer none run at "
                         "less cost.")
        if "peak_miss" in ok and ok["peak_miss"].notna().any():      # the turbulent answer
            lines.append(peak_answer(ok, keys))
        out[entry] = lines
    return out


def peak_answer(ok, keys, within=0.1):
    """The turbulent known answer's question: at which resolution does SSPH reach the DNS's
    peak of −dE/dt within 10 %, and does a coarser VC or MP run get there for less? A run
    reaches the peak when its value and its time are both within 10 % of the reference's
    (peak_miss ≤ 0.1): a coarse run's early peak of the right height does not count."""
    def n_of(row):
        return f"{round(math.pi / row['particle_radius'])}³"
    miss = ok["peak_miss"].astype(float)
    good = ok[np.isfinite(miss) & (miss <= within)]
    none = good[good["method"] == "none"]
    if none.empty:
        text = (f"No none run reaches the DNS peak of −dE/dt (value and time within "
                f"{within:.0%})")
        base = ok[(ok["method"] == "none") & ok["peak_miss"].notna()]
        if len(base):
            b = base.loc[base["peak_miss"].astype(float).idxmin()]
            t_ref = b["peak_time"] - b["peak_time_shift"]
            text += (f" (the closest: {n_of(b)}, {b['peak_dissipation']:.3g} m²/s³ "
                     f"at {b['peak_time']:.3g} s against the DNS's at {t_ref:.3g} s: "
                     f"{b['peak_error']:.0%} off in value, {abs(b['peak_time_shift']):.3g} s "
                     f"{'early' if b['peak_time_shift'] < 0 else 'late'})")
        first = None
    else:
        first = none.loc[none["cost_seconds"].idxmin()]
        text = (f"none reaches the DNS peak of −dE/dt (value and time within {within:.0%}) first "
                f"at {n_of(first)} "
                f"({setting_text(first, keys)}: {first['peak_dissipation']:.3g} m²/s³ at "
                f"{first['peak_time']:.3g} s, {first['cost_seconds']:.3g} s of CPU)")
    others = good[good["method"] != "none"]
    if first is not None:
        others = others[(others["particle_radius"] > first["particle_radius"] + 1e-12)
                        & (others["cost_seconds"] < first["cost_seconds"])]
    if others.empty:
        return text + ("; no coarser VC or MP run gets there for less." if first is not None
                       else "; nor does any VC or MP run.")
    c = others.loc[others["cost_seconds"].idxmin()]
    return text + (f"; {'a coarser' if first is not None else 'a'} VC/MP run does: "
                   f"{setting_text(c, keys)} at {n_of(c)} ({c['peak_dissipation']:.3g} m²/s³ at "
                   f"{c['peak_time']:.3g} s, {c['peak_error']:.0%} off, {c['cost_seconds']:.3g} s)"
                   ".")


_FAMILY_KEYS = ("profile", "reading", "initial_omega", "boundary_terms")   # a panel fixes these


def families(runs_table):
    """Stability-map panels: (method, the non-primary params' values) -> rows."""
    out = {}
    for _, row in runs_table.iterrows():
        key_p, _ = primary_of(row["method"])
        others = tuple((k, row[k]) for k in runs_table.columns
                       if k in _FAMILY_KEYS and k != key_p and isinstance(row.get(k), str))
        out.setdefault((row["method"], others), []).append(row)
    return out



def stability_answers(table, cfg, readings=()):
    """Per scene entry, one sentence per panel: where runs diverged, and the linear estimate
    beside it."""
    return {entry: _stability_lines(t, readings, axis_keys(cfg))
            for entry, t in table.groupby("entry", sort=False)}


def _stability_lines(table, readings, axes=()):
    lines = []
    for (method, others), rows in families(table).items():
        df = pd.DataFrame(rows)
        key, sym = primary_of(method)
        name = label_of(method) + (" (" + ", ".join(str(v) for _, v in others) + ")"
                                   if others else "")
        div = df[df["status"] == "diverged"]
        text = f"{name}: {len(div)} of {len(df)} runs diverged"
        if not div.empty:
            where = []
            for _, r in div.iterrows():
                at = ([f"{sym} = {r[key]:g}"] if key else []) + \
                    [f"{a.split('.')[-1]} = {fmt_value(r[a])}" for a in axes if a in r
                     and pd.notna(r[a]) and df[a].nunique() > 1]
                where.append(f"{', '.join(at) or 'the only setting'} (at "
                             f"{r['end_time_reached']:.3g} s)")
            text += ": " + "; ".join(where[:8]) + ("; …" if len(where) > 8 else "")
        late = df[(df["status"] == "completed")]["late_energy_ratio"].dropna() \
            if "late_energy_ratio" in df and method != "none" else pd.Series(dtype=float)
        if len(late):
            text += (f"; the finished runs' late kinetic energy is ×{late.min():.3g}"
                     + (f"–×{late.max():.3g}" if late.max() > late.min() else "")
                     + " none's")
        est = linear_limit(method, dict(others), readings)
        if est is not None:
            text += (f"; the linear estimate: stable for {sym} < {est:.3g}" if est > 0
                     else f"; the linear estimate: unstable at every {sym} > 0")
        text += _step_limit_text(df, div, key, sym)
        lines.append(text + ".")
    return lines


def _step_limit_text(df, div, key, sym):
    """MP's linear step limit (the table's step_limit) beside the runs' steps and CFL."""
    if "step_limit" not in df or not np.isfinite(df["step_limit"].astype(float)).any():
        return ""
    top = df.loc[df[key].astype(float).idxmax()]
    text = (f"; the linear estimate of its explicit update: stable for Δt < "
            f"{top['step_limit']:.3g} s at {sym} = {top[key]:g}")
    if div.empty or "max_cfl" not in df:
        return text
    mean_dt = div["end_time_reached"].astype(float) / div["steps"].astype(float)
    if (mean_dt < div["step_limit"].astype(float)).all():
        text += f"; every diverged run stepped below its estimate (mean Δt ≤ {mean_dt.max():.3g} s)"
    done = df[df["status"] == "completed"]["max_cfl"].dropna()
    text += (f"; the diverged runs reached CFL {div['max_cfl'].min():.2g}–"
             f"{div['max_cfl'].max():.2g}"
             + (f", the finished ones at most {done.max():.2g}" if len(done) else ""))
    return text


def linear_limit(method, others, readings):
    """VC's linear stability limit on α for a profile and reading (sph.study.readings), or
    None where no estimate exists."""
    if method != "velocity_correction":
        return None
    profile, reading = others.get("profile", "free_vortex"), others.get("reading", "restore")
    for r in readings:
        if r["profile"] == profile and r["reading"] == reading:
            return r["alpha_limit"]
    return None

