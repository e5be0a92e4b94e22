"""The HTML report: one self-contained file (images base64-embedded) from a Jinja2 template."""
import base64
import json
import math
import time
from pathlib import Path

import pandas as pd
import yaml

from .. import outputs
from .claims import fmt, member_count
from .plan import (entry_id, figure_key, figure_specs, grid_series, label_of, primary_of,
                   swept_methods)

CAPTIONS = {
    "figure1": "Figure 1 equivalent: the hemisphere tunnel at one time; one row per method "
               "(VC once per reading of eq. 8) along its parameter, from 0 (SSPH) up the "
               "study's grid. Fluid particles as see-through spheres coloured by speed, the "
               "hemisphere's boundary particles red, the channel's edges drawn.",
    "figure4": "Figure 4 equivalent: the falling blocks for SSPH, MP and VC under each reading "
               "(the compared parameters) at three times; the blocks red, the tank's edges "
               "drawn up to the highest fluid (the lid at 12 m is cut).",
    "surface_tunnel": "The hemisphere tunnel as a graphics reader sees it: left, the fluid's "
                      "surface (an isosurface of the particles' volume fraction, smoothed over "
                      "about one particle spacing, so lone droplets do not show) with the "
                      "hemisphere; right, the same view with the particles coloured by their "
                      "vorticity magnitude |∇×v|, where the methods differ. One row per "
                      "compared run, the same camera and colour scale in every row.",
    "surface_blocks": "The falling blocks at one time, drawn as for the tunnel: left the fluid "
                      "surface with the blocks, right the particles coloured by |∇×v|; one row "
                      "per compared run, the same camera and colour scale.",
    "figure5": "Figure 5 equivalent: the fluid's kinetic energy over time in the falling-blocks "
               "scene, SSPH vs MP vs VC at the compared parameters (the pair the paper calls "
               "equally violent), one panel per reading of eq. 8 for VC. The line "
               "is the run as built (seed 0, the unperturbed lattice); the shaded band spans "
               "its ensemble members that completed (seeds 1 and up, min to max at each time). "
               "Claim 4 reads the dotted lines (each run's time mean) and the yellow window "
               "(where VC's maximum must fall); claim 5 the grey late window and the thick "
               "segments (each run's mean over it). × marks the last row of a diverged run.",
    "claims_tunnel": "Claims 2 and 3 as they are judged: each run's mean over the window "
                     "t ≥ window_start·T of the specific enstrophy ½⟨|∇×v|²⟩ (1/s²) and of the "
                     "free surface's roughness (cm), against α (VC, once per reading) and ν_t "
                     "(MP), 0 being SSPH; each point is labelled with the number the claims "
                     "table quotes. Whiskers span the ensemble members; the ringed points are "
                     "the compared pair, and the blue bar at the compared VC run's α is claim "
                     "3's range around the MP run's value; × on the axis: a run that did not "
                     "complete (no window mean).",
    "grid_kinetic_energy": "Kinetic energy over time along each method's parameter (0 = the "
                           "none run), VC once per reading.",
    "grid_kinetic_energy_relative": "The tunnel's kinetic energy is the mean flow's (the "
                                    "inflow carries it), "
                                    "alike in every run: drawn here is each run's difference "
                                    "from SSPH's at the same time, in MJ.",
    "grid_enstrophy": "Specific enstrophy ½⟨|∇×v|²⟩ (1/s², the quantity claims 2–3 average) "
                      "over time along each method's parameter, VC once per reading; on the "
                      "tunnel the grey span is the claims' window.",
    "profiles": "VC's two readings of eq. 10 (docs/methods.md §3, ambiguity A) at the same α: "
                "free vortex (default) and literal.",
    "cost": "Wall time per fluid-particle step, split by the engine's phases (measured on "
            "shared cores; noisy at the few-percent level).",
    "radius": "Claim 7: SSPH's loss of rigid-rotation kinetic energy at several particle radii.",
}

# short names of what a claim points to (figure keys and report sections) for the links
TITLES = {"figure1": "Figure 1", "figure4": "Figure 4", "figure5": "Figure 5",
          "claims_tunnel": "claims 2–3 figure", "surface_tunnel": "tunnel surface",
          "surface_blocks": "blocks surface", "cost": "cost figure", "radius": "radius figure",
          "profiles": "VC profiles", "checks": "checks table"}
SECTIONS = {"checks"}     # keys that are report sections, not figures


def anchor_of(key):
    """The report's anchor of a figure key or a section."""
    return key if key in SECTIONS else f"fig-{key}"


def title_of(key):
    if key in TITLES:
        return TITLES[key]
    if key.startswith("grid_"):
        _, quantity, scene = key.split("_", 2)
        return f"{quantity} along the grid ({scene})"
    return key


def data_uri(path):
    data = Path(path).read_bytes()
    return "data:image/png;base64," + base64.b64encode(data).decode("ascii")


def package_versions():
    out = {}
    for name in ("sph", "numba", "numpy", "pandas", "matplotlib", "pyvista", "vtk",
                 "snakemake", "jinja2", "yaml"):
        try:
            mod = __import__(name)
            out[name] = getattr(mod, "__version__", "?")
        except Exception:  # a missing optional package is reported, not fatal
            out[name] = "not installed"
    import platform
    out["python"] = platform.python_version()
    return out


def _records(df, columns):
    cols = [c for c in columns if c in df.columns]
    out = []
    for row in df[cols].to_dict("records"):
        out.append({c: _cell(row[c]) for c in cols})
    return cols, out


def _cell(v):
    if isinstance(v, float):
        if math.isnan(v):
            return ""
        return f"{v:.4g}"
    return v


def readings_text(rows):
    """The report's paragraph on VC's two readings of eq. 8, with the shear-mode numbers."""
    text = ("Eq. 8 can be read two ways (docs/methods.md §3, ambiguity B), and the study ran VC "
            "under both: restore, δω = α(ω_old − ½∇×v), hands back the spin the flow lost and "
            "damps every change of vorticity; increment, δω = ω_new − ω_old, amplifies it. Each "
            "claim is judged under each reading (claims 1, 6 and 7 do not depend on it). VC acts "
            "once per step, MP per unit time, so VC's effect depends on Δt (the CFL factor).")
    if not rows:
        return text
    a = rows[0]["relax_factor"]
    fv = {r["reading"]: r for r in rows if r["profile"] == "free_vortex" and r["relax_factor"] == a}
    lit = {r["reading"]: r for r in rows if r["profile"] == "literal" and r["relax_factor"] == a}
    if set(fv) != {"restore", "increment"} or set(lit) != {"restore", "increment"}:
        return text

    def limit(r):
        return f"α < {r['alpha_limit']:.3g}" if r["alpha_limit"] > 0 else "no α > 0"

    return text + (
        f" On a periodic shear mode of the ci Taylor–Green lattice "
        f"({fv['restore']['spacing_per_period']:.0f} spacings per period, free-vortex profile, "
        f"α = {a:g}), ½∇×v grows per step by {fv['restore']['measured']:.4f} (restore) and "
        f"{fv['increment']['measured']:.4f} (increment) of what the forcing alone gives, "
        f"against the linear prediction 1/(1 ± β) = {fv['restore']['predicted']:.4f} and "
        f"{fv['increment']['predicted']:.4f} (β = {fv['restore']['beta']:.4f}), the same for "
        f"every α. Linearly stable: restore for {limit(fv['restore'])}, increment for "
        f"{limit(fv['increment'])} (β over every mode of the lattice's Brillouin zone from "
        f"{fv['restore']['beta_min']:.3g} to {fv['restore']['beta_max']:.3g}: a grid-scale "
        f"mode grows under increment, slowly unless it is excited); with the literal profile "
        f"(β = {lit['restore']['beta']:.3g}, over the zone {lit['restore']['beta_min']:.3g} to "
        f"{lit['restore']['beta_max']:.3g}) restore for {limit(lit['restore'])}, increment for "
        f"{limit(lit['increment'])}.")


SWEEP_TEXT = {
    "tradeoff": {
        "title": "Speed and accuracy",
        "intro": "What accuracy each setting buys for its cost. Every run of the trade-off sweep "
                 "is measured against a known answer (docs/methods.md §7): the exact Taylor–Green "
                 "decay, the kinetic energy a rigid rotation keeps, a column at rest, and, as "
                 "the turbulent answer, the dissipation rate of the 3-D Taylor–Green vortex at "
                 "Re = 1600 against a spectral reference (§8); a scene without one against the "
                 "sweep's finest none run.",
        "caption_taylor_green_3d":
            "Below: each finished run's −dE/dt over 1 s windows (per unit mass; colour: method, "
            "line: resolution) over the 128³ spectral reference's (thick black; dotted: its "
            "2ν⟨½|∇×v|²⟩, which equals −dE/dt where the flow is resolved; star: the 512³ DNS's "
            "peak, 0.0127 m²/s³ at 9 s, which the 128³ curve overshoots by 8 %), and each run's "
            "energy spectrum at the frame nearest 9 s over the reference's at 9 s. The small "
            "panels show each setting's spectrum at every frame, at the entry's finest radius "
            "(colour: the frame's time; black: the reference's at 5 s, dashed, and 9 s), so a "
            "reader sees where in k each method puts its energy as the flow turns turbulent; "
            "tables/tradeoff_<variant>_spectra.csv holds every run's. The table's "
            "peak_error is |max ε/0.0127 − 1|, peak_time the time of a run's max ε, "
            "peak_miss the worse of peak_error and |peak_time − 9 s|/9 s (a start-up drain "
            "at the DNS's height but at 0.5 s misses by 94 %), energy_gain the most the "
            "kinetic energy climbs above its lowest so far, over E(0): the box is unforced, so "
            "a run above 1 % is running away and is crossed out (×), left off the fronts and "
            "out of the sentences, "
            "resolved_share the share of the energy lost that 2ν⟨½|∇×v|²⟩ accounts for (1 in "
            "a resolved flow; the rest is the scheme's own dissipation) and spectral_slope the "
            "slope of log E against log k over 2 ≤ k ≤ n/4 1/m (−5/3 in an inertial range).",
        "caption": "Error against cost (the loop's CPU time on this machine), log–log; one marker "
                   "per method (filled: restore reading, open: increment), the dashed step is "
                   "the Pareto front: no run is both cheaper and more accurate than a point on "
                   "it; its points are named by method and by the axis values that differ from "
                   "the entry's usual setting (its first values). Diverged runs have no error "
                   "and are counted in the corner.",
        "columns": ["scene", "label", "status", "particle_radius", "velocity_error",
                    "energy_error", "floor_pressure", "rest_speed",
                    "enstrophy_ratio", "dissipation_error", "peak_miss", "peak_error", "peak_time",
                    "energy_gain",
                    "resolved_share", "spectral_slope",
                    "cpu_seconds", "loop_seconds", "fluid_particle_steps", "peak_rss_mb"],
    },
    "extremes": {
        "title": "Stability",
        "intro": "Where each method stops being stable: large α and ν_t against the time step. "
                 "A diverged run is a result: it stopped when it left the physical range "
                 "(reason in the table), and the job succeeded.",
        "caption": "Stability map per method family: parameter (x; 0 is the none run) against "
                   "the time-step axis (y). ○ finished, × diverged (time reached beside it); the "
                   "red bar is the measured boundary between the largest finished and the "
                   "smallest diverged value; the dotted line is VC's linear estimate on a "
                   "periodic shear mode (sph.study.readings), where one exists. MP's linear "
                   "step limit (step_limit in the table, s) is given in the sentences; max_cfl "
                   "is the CFL factor u_max Δt/(0.4 d) the run reached.",
        "columns": ["scene", "label", "status", "end_time_reached", "reason", "max_speed",
                    "max_cfl", "step_limit", "max_density_error", "late_energy_ratio",
                    "loop_seconds"],
    },
}


def sweep_section(plan, sweep, variant, table_csv, figure_paths, readings):
    """The report section of one sweep variant: intro, settings, answers, figures, table."""
    from .sweeps import axis_keys, stability_answers, tradeoff_answers
    cfg = plan.config[sweep][variant]
    table = pd.read_csv(table_csv)
    text = SWEEP_TEXT[sweep]
    keys = axis_keys(cfg)
    def axes_text(axes):
        return "; ".join(f"{k} ∈ {{{', '.join(map(str, v))}}}" for k, v in axes.items())

    parts = [f"{entry_id(sc)}: {axes_text(sc['axes'])}" for sc in cfg["scenes"] if sc["axes"]]
    if cfg["axes"]:
        parts.append(f"every entry: {axes_text(cfg['axes'])}")
    settings = (f"Scale {cfg['scale']}; design {cfg['design'].replace('_', ' ')}. Axes: "
                + ("; ".join(parts) or "none") + ".")
    answers = tradeoff_answers(table, cfg) if sweep == "tradeoff" else \
        stability_answers(table, cfg, readings)
    figures = []
    for path in figure_paths:
        entry = Path(path).stem[len(f"{sweep}_{variant}_"):]
        caption = text["caption"] + (" " + text["caption_" + entry]
                                     if "caption_" + entry in text else "")
        figures.append({"entry": entry, "src": data_uri(path), "caption": caption})
    cols = ["entry"] + text["columns"][:3] + [k for k in keys if k != "particle_radius"] + \
        text["columns"][3:]
    return {"id": f"{sweep}_{variant}", "title": text["title"], "intro": text["intro"],
            "settings": settings, "answers": answers, "figures": figures,
            "table": _records(table, cols), "n_runs": len(table),
            "n_diverged": int((table["status"] == "diverged").sum()) if len(table) else 0}


def figure1_caption(plan):
    """Figure 1's caption with the values its rows show, read from the plan."""
    scene = plan.config["figures"]["tunnel_scene"]
    rows = []
    for method in swept_methods():
        key, sym = primary_of(method)
        values = [v for v, _ in grid_series(plan, scene, method)]
        if values:
            rows.append(f"{label_of(method)} {sym} = {', '.join(f'{v:g}' for v in values)}")
    return CAPTIONS["figure1"] + (" Rows: " + "; ".join(rows) + "." if rows else "")


def _caption(spec, key, plan):
    if spec is not None and spec.kind == "grid":
        relative = spec.quantity == "kinetic_energy" and \
            spec.scene == plan.config["figures"]["tunnel_scene"]
        return CAPTIONS[f"grid_{spec.quantity}"] + \
            (" " + CAPTIONS["grid_kinetic_energy_relative"] if relative else "")
    return CAPTIONS.get(key, "")


def _group_status(runs, group, cols):
    """(status counts, (cols, rows of the runs that did not complete)) of one group."""
    rows = runs[runs["group"] == group]
    return rows["status"].value_counts().to_dict(), _records(rows[rows["status"] != "completed"],
                                                             cols)


def contents(sweeps):
    """[(anchor, title)] of the report's sections, in order."""
    out = [("claims", "The paper's claims"), ("figure1", "Figure 1: turbulence along α and ν_t"),
           ("figure4", "Figures 4 and 5: falling blocks"), ("grid", "Energy along the grid"),
           ("profiles", "VC profile comparison"), ("cost", "Cost")]
    out += [(sw["id"], sw["title"]) for sw in sweeps]
    return out + [("runs", "Runs"), ("checks", "Checks (claims 1 and 7)"),
                  ("provenance", "Provenance")]


def framed_runs(runs, results):
    """The run paths whose folder holds a ParaView collection of frames."""
    if results is None:
        return set()
    return {p for p in runs["path"].dropna()
            if (Path(results) / p / "frames" / "frames.pvd").is_file()}


def build_context(plan, tables, figures, renders, claims_json, config_text, readings_json=None,
                  sweeps=(), results=None):
    runs = pd.read_csv(tables["runs"])
    claims = json.loads(Path(claims_json).read_text())
    specs = {s.key: s for s in figure_specs(plan)}
    study = runs[runs["group"] == "study"]
    status_cols = ["scene", "label", "status", "reason", "steps", "end_time_reached",
                   "n_fluid_final", "loop_seconds", "path"]
    cost_cols = ["scene", "label", "status", "steps", "n_fluid_mean", "loop_seconds",
                 "ms_per_step", "us_per_particle_step", "mean_density_iterations",
                 "mean_divergence_iterations", "mean_neighbors"]
    checks = runs[runs["group"].isin(["identity", "radius"])]
    commits = sorted({c for c in runs.get("git_commit", pd.Series(dtype=str)).dropna()})
    rend = {k: json.loads(Path(v).read_text()) for k, v in renders.items()}
    counts = study["status"].value_counts().to_dict()
    return {
        "generated": time.strftime("%Y-%m-%d %H:%M:%S %Z"),
        "git_commit": outputs.git_commit(),
        "run_commits": commits,
        "versions": package_versions(),
        "claims": claims,
        "readings_text": readings_text(json.loads(Path(readings_json).read_text())
                                       if readings_json else []),
        "figures": {k: {"src": data_uri(v), "caption": figure1_caption(plan) if k == "figure1"
                        else _caption(specs.get(k), k, plan)} for k, v in figures.items()},
        "figure_key": figure_key,
        "anchor_of": anchor_of,
        "title_of": title_of,
        "contents": contents(sweeps),
        "framed": framed_runs(runs, results),
        "study": plan.config["study"],
        "renders": rend,
        "status": _records(study, status_cols),
        "cost": _records(study[study["status"].isin(["completed", "diverged"])], cost_cols),
        "checks": _records(checks, status_cols),
        "counts": counts,
        "skipped": plan.skipped,
        "config": config_text,
        "scale": plan.config["scale"],
        "tunnel_scene": plan.config["figures"]["tunnel_scene"],
        "scenes": [s["name"] for s in plan.config["scenes"]],
        "n_runs": len(runs),
        "members": member_count(plan),
        "members_runs": _group_status(runs, "members", status_cols),
        "coarse_runs": _group_status(runs, "coarse", status_cols),
        "perturbation": plan.config["ensemble"]["perturbation"],
        "resolution": plan.config["checks"]["resolution"]["scale"]
        if plan.config["checks"]["resolution"]["enabled"] and plan.group("coarse") else None,
        "sweeps": list(sweeps),
    }


def _environment(template):
    import jinja2
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(str(Path(template).parent)),
                             autoescape=jinja2.select_autoescape(["html", "j2"]),
                             undefined=jinja2.StrictUndefined)
    env.filters["g3"] = fmt
    return env


def sweep_sections(plan, variant, tables, figures, readings_json=None):
    """The sections of every sweep with a table: tables and figures are lists of paths."""
    readings = json.loads(Path(readings_json).read_text()) if readings_json else []
    out = []
    for table in tables:
        sweep = Path(table).stem[:-len(f"_{variant}")]
        figs = [f for f in figures if Path(f).name.startswith(f"{sweep}_{variant}_")]
        out.append(sweep_section(plan, sweep, variant, table, figs, readings))
    return out


def write_report(plan, template, tables, figures, renders, claims_json, out, readings_json=None,
                 sweeps=(), results=None):
    """The report; results: the study's results folder, where its links point (the report
    lies in results/report/)."""
    config_text = yaml.safe_dump(plan.config, sort_keys=False, allow_unicode=True)
    ctx = build_context(plan, tables, figures, renders, claims_json, config_text, readings_json,
                        sweeps, results)
    html = _environment(template).get_template(Path(template).name).render(**ctx)
    outputs.atomic_write_text(out, html)
    return ctx


def write_sweep_page(plan, sweep, template, tables, figures, out, readings_json=None):
    """The full sweep's own page: its section, the provenance and its config."""
    ctx = {"sweeps": sweep_sections(plan, "full", tables, figures, readings_json),
           "generated": time.strftime("%Y-%m-%d %H:%M:%S %Z"), "git_commit": outputs.git_commit(),
           "versions": package_versions(), "title": SWEEP_TEXT[sweep]["title"],
           "config": yaml.safe_dump(plan.config[sweep]["full"], sort_keys=False,
                                    allow_unicode=True)}
    html = _environment(template).get_template(Path(template).name).render(**ctx)
    outputs.atomic_write_text(out, html)
    return ctx
