"""Matplotlib figures of the study (Agg, one style file, PNGs written atomically).

Each function takes the plan, the collected tables and an output path; a figure whose
runs are missing still gets a PNG that says what is missing, so the report never breaks.
"""
import io
import json
import math
import textwrap
from pathlib import Path

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from .. import outputs  # noqa: E402
from .plan import (color_of, compared_run, figure_key, figure_specs, grid_series,  # noqa: E402
                   label_of, panel_families, primary_of, vc_readings, with_reading)

VC, MP = "velocity_correction", "micropolar"
READING_STYLE = {"restore": "-", "increment": "--", None: "-"}

QUANTITY = {"kinetic_energy": ("kinetic energy E_kin", "J"),
            "enstrophy": ("enstrophy Σ ½m|∇×v|²", "kg/s²"),
            "specific_enstrophy": ("specific enstrophy ½⟨|∇×v|²⟩", "1/s²"),
            "rotational_energy": ("stored rotational energy Σ ½m r²|ω|²", "J"),
            "potential_energy": ("potential energy", "J")}


def use_style(path):
    if path:
        plt.style.use(str(path))


META_KEY = "sph-figure"      # the PNG text chunk that says what a figure draws (JSON)


def save(fig, path, dpi=None, meta=None):
    """Write the figure as PNG; meta (readings drawn, quantity, unit, windows) goes into the
    PNG's text chunk META_KEY, where tests and readers find it."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi,
                metadata={META_KEY: json.dumps(meta, sort_keys=True)} if meta else None)
    plt.close(fig)
    outputs.atomic_write_bytes(path, buf.getvalue())


def _runs(etab):
    return {p: g.sort_values("time") for p, g in etab.groupby("path")}


def _status(runs_tab):
    return {r["path"]: r for r in runs_tab.to_dict("records") if isinstance(r.get("path"), str)}


def _empty(ax, text):
    ax.text(0.5, 0.5, text, ha="center", va="center", transform=ax.transAxes, wrap=True,
            fontsize=9, color="0.4")
    ax.set_xticks([])
    ax.set_yticks([])


def _plot(ax, df, row, label, quantity="kinetic_energy", **kw):
    """One run's curve; a diverged run is labelled, ends in ×, and does not set the y range."""
    diverged = row is not None and row.get("status") == "diverged"
    if diverged:
        label += f" (diverged at {row.get('end_time_reached', math.nan):.2g} s)"
    line, = ax.plot(df["time"], df[quantity], label=label, **kw)
    if diverged:
        ax.plot(df["time"].iloc[-1:], df[quantity].iloc[-1:], "x", color=line.get_color(), ms=7)
    else:
        y = df[quantity].to_numpy(dtype=float)
        lo, hi = getattr(ax, "_sph_ylim", (np.inf, -np.inf))
        ax._sph_ylim = (min(lo, np.nanmin(y)), max(hi, np.nanmax(y)))
    return line


def _clip(*axes, shared=False):
    """Fit the y range to the runs that did not diverge (a blow-up would flatten the rest);
    shared: axes that share y get the range of them all."""
    if shared:
        lims = [getattr(ax, "_sph_ylim", None) for ax in axes]
        lims = [lim for lim in lims if lim and np.isfinite(lim).all()]
        if lims:
            union = (min(lo for lo, _ in lims), max(hi for _, hi in lims))
            for ax in axes:
                ax._sph_ylim = union
    for ax in axes:
        lim = getattr(ax, "_sph_ylim", None)
        if lim and np.isfinite(lim).all():
            lo, hi = lim
            pad = 0.08 * (hi - lo) if hi > lo else max(abs(hi), 1.0) * 0.1
            ax.set_ylim(lo - pad, hi + 3 * pad)


def _band(ax, plan, run, series, status, quantity, color):
    """The min–max band of a run's ensemble members that completed (none: no band); returns
    how many members it spans."""
    done = [m for m in plan.ensemble(run) if m.path in series
            and (status.get(m.path) or {}).get("status") == "completed"]
    if len(done) < 2:
        return len(done)
    t = series[run.path]["time"].to_numpy()
    end = min(float(series[m.path]["time"].iloc[-1]) for m in done)
    t = t[t <= end + 1e-12]
    ys = np.array([np.interp(t, series[m.path]["time"], series[m.path][quantity]) for m in done])
    ax.fill_between(t, ys.min(axis=0), ys.max(axis=0), color=color, alpha=0.22, lw=0)
    return len(done)


def read_meta(path):
    """What a figure says it draws (save's meta), or {}."""
    from PIL import Image
    with Image.open(path) as img:
        text = img.text.get(META_KEY)
    return json.loads(text) if text else {}


def claim_window(plan, row):
    """(start, end) s of claims 2–3's window of a run (row: its runs.csv row): t ≥
    window_start · its end time."""
    if not row:
        return None
    end = float(row.get("end_time") or math.nan)
    return (plan.config["claims"]["window_start"] * end, end) if math.isfinite(end) else None


def _specific(series, status, path):
    """A run's rows with column specific_enstrophy (claims 2–3's ½⟨|∇×v|²⟩, 1/s²)."""
    from .claims import specific_enstrophy
    df = series[path]
    return df.assign(specific_enstrophy=specific_enstrophy(df, status[path]))


def _difference_from(series, path, base_path, quantity, scale=1e-6):
    """A run's rows with column `relative` = (q − q_none)·scale at the none run's times."""
    df, base = series[path], series[base_path]
    ref = np.interp(df["time"], base["time"], base[quantity], right=np.nan)
    return df.assign(relative=scale * (df[quantity] - ref))


def figure5(plan, etab, runs_tab, out, dpi=None):
    """Falling blocks: kinetic energy over time, none vs MP vs VC (the compared runs), one
    panel per reading of eq. 8, each run with its ensemble's min–max band (etab: the runs'
    and their members' rows); claim 4's peak window and time means, claim 5's late window
    and late means drawn. Returns {run label: members in its band (0 or 1: no band)}."""
    from .claims import _late
    scene = plan.config["figures"]["blocks_scene"]
    c = plan.config["claims"]
    series, status = _runs(etab), _status(runs_tab)
    readings = vc_readings(plan)
    fig, axes = plt.subplots(1, len(readings), figsize=(5.2 * len(readings), 4.0),
                             squeeze=False, layout="constrained")
    axes = axes[0]
    drawn, means = {}, {}
    meta = {"figure": "figure5", "scene": scene, "quantity": "kinetic_energy", "unit": "J",
            "readings": [r for r in readings if r is not None], "runs": [], "means": means}
    base = plan.baseline(scene)
    for ax, reading in zip(axes, readings):
        view = with_reading(plan, reading)
        runs = [base, compared_run(view, scene, MP), compared_run(view, scene, VC)]
        here = 0
        for run in runs:
            if run is None or run.path not in series:
                continue
            n = _band(ax, plan, run, series, status, "kinetic_energy", color_of(run.method))
            df = series[run.path]
            line = _plot(ax, df, status.get(run.path),
                         run.label + (f" (band: {n} members)" if n > 1 else ""),
                         color=color_of(run.method))
            drawn[run.label], here = n, here + 1
            meta["runs"].append(run.path)
            if (status.get(run.path) or {}).get("status") == "completed":
                mean = float(np.mean(df["kinetic_energy"]))   # claim 4: the time mean
                ax.axhline(mean, color=line.get_color(), ls=":", lw=1.0)
                start, late, _ = _late(df, c["late_fraction"])  # claim 5's late mean
                ax.plot([start, float(df["time"].iloc[-1])], [late, late],
                        color=line.get_color(), lw=4, alpha=0.6, solid_capstyle="butt")
                means[run.path] = {"time_mean": mean, "late_mean": late}
        if not here:
            _empty(ax, f"no finished runs of {scene}")
            continue
        lo, hi = c["peak_time"]
        ax.axvspan(lo, hi, color="#f4d35e", alpha=0.25, lw=0, label="claim 4: peak window")
        if base is not None and base.path in series:
            t_end = float(series[base.path]["time"].iloc[-1])
            start = t_end * (1 - c["late_fraction"])
            ax.axvspan(start, t_end, color="0.6", alpha=0.15, lw=0,
                       label="claim 5: late window")
            meta["windows"] = {"peak": [lo, hi], "late": [start, t_end]}
        ax.set_xlabel("time (s)")
        ax.set_ylabel("fluid kinetic energy (J)")
        ax.set_title(f"VC {reading}" if reading else scene, fontsize=10)
        ax.legend(fontsize=7)
        _clip(ax)
    meta["runs"] = list(dict.fromkeys(meta["runs"]))
    fig.suptitle(f"Figure 5: kinetic energy of the fluid, {scene} (dotted: each run's time "
                 f"mean; thick: its late mean)", fontsize=10)
    save(fig, out, dpi, meta)
    return drawn


def grid(plan, etab, runs_tab, scene, quantity, out, dpi=None):
    """One panel per method (VC per reading): the quantity over time for each grid value
    (0 = none). Enstrophy is drawn as claims 2–3 read it, ½⟨|∇×v|²⟩ in 1/s², with their
    window shaded on the tunnel; the tunnel's kinetic energy, which the mean flow dominates,
    as the percentage difference from the none run."""
    series, status = _runs(etab), _status(runs_tab)
    tunnel = scene == plan.config["figures"]["tunnel_scene"]
    relative = quantity == "kinetic_energy" and tunnel
    column = "specific_enstrophy" if quantity == "enstrophy" else quantity
    name, unit = QUANTITY[column]
    if relative:
        name, unit = "E_kin − E_kin(SSPH) at the same time", "MJ"
    fams = panel_families(plan)
    fig, axes = plt.subplots(1, len(fams), figsize=(3.6 * max(len(fams), 1), 3.4), sharey=True,
                             squeeze=False)
    axes = axes[0]
    meta = {"figure": figure_key("grid", scene, quantity), "scene": scene, "quantity": column,
            "unit": unit, "readings": [r for *_, r in fams if r is not None], "runs": [],
            "relative_to_none": relative}
    for ax, (method, view, title, reading) in zip(axes, fams):
        key, sym = primary_of(method)
        pts = [(v, r) for v, r in grid_series(view, scene, method) if r.path in series]
        vmax = max([v for v, _ in pts] + [1e-9])
        cmap = plt.get_cmap("viridis")
        base = view.baseline(scene)
        for v, r in pts:
            if relative:
                if base is None or base.path not in series:
                    continue
                df, col = _difference_from(series, r.path, base.path, quantity), "relative"
            elif column == "specific_enstrophy":
                df, col = _specific(series, status, r.path), column
            else:
                df, col = series[r.path], column
            _plot(ax, df, status.get(r.path), f"{sym} = {v:g}" +
                  (" (none)" if r.method == "none" else ""), col,
                  color=cmap(0.85 * v / vmax) if r.method != "none" else "#333333")
            meta["runs"].append(r.path)
        ax.set_title(f"{title}: {scene}", fontsize=9)
        if len(pts) <= 1:
            _empty(ax, f"no {label_of(method)} runs finished" if not pts else
                   f"only the none run: {label_of(method)} not run")
            if pts:
                ax.legend()
            continue
        if quantity == "enstrophy" and tunnel:
            window = claim_window(plan, status.get(pts[0][1].path))
            if window:
                ax.axvspan(*window, color="0.6", alpha=0.15, lw=0, label="claims 2–3 window")
                meta["window"] = list(window)
        ax.set_xlabel("time (s)")
        ax.legend(fontsize=7)
    meta["runs"] = list(dict.fromkeys(meta["runs"]))
    _clip(*axes, shared=True)
    axes[0].set_ylabel(f"{name} ({unit})")
    save(fig, out, dpi, meta)


def _window_values(data, plan, run, w):
    """(enstrophy, roughness) window means of a run and [(…)] of its completed members."""
    from .claims import _window_metrics
    own = _window_metrics(data, run, w) if data.status(run) == "completed" else (math.nan,) * 2
    members = [_window_metrics(data, m, w) for m in plan.ensemble(run)
               if data.status(m) == "completed"]
    return own, members


def claims_tunnel(plan, etab, runs_tab, surface, out, dpi=None):
    """Claims 2–3 as they are judged: the window means of ½⟨|∇×v|²⟩ (1/s²) and of the surface
    roughness against α and ν_t, one line per method (VC per reading), each point labelled
    with its value; whiskers span the ensemble members; claim 3's range ×[1/s, s] of the
    compared MP run drawn as a bar at the compared VC run's α, both runs ringed; a run that
    did not complete is a × on the axis (it has no window mean)."""
    from .claims import Data
    scene = plan.config["figures"]["tunnel_scene"]
    c = plan.config["claims"]
    w, x = c["window_start"], c["similar_ratio"]
    data = Data(plan, etab, runs_tab, surface, ".")
    fams = panel_families(plan)
    framed = any(p in data.surface for p in data.runs)
    measures = [("specific enstrophy ½⟨|∇×v|²⟩", "1/s²", 0, 1.0)] + \
        ([("surface roughness (RMS height)", "cm", 1, 100.0)] if framed else [])
    fig, axes = plt.subplots(1, len(measures), figsize=(5.6 * len(measures), 4.0), squeeze=False)
    axes = axes[0]
    meta = {"figure": "claims_tunnel", "scene": scene, "readings": [r for *_, r in fams if r],
            "window_start": w, "similar_ratio": x,
            "quantities": [{"name": n, "unit": u} for n, u, _, _ in measures], "values": {}}
    mp = compared_run(plan, scene, MP)
    cache = {}          # run path -> its window means and its members' (one read per run)

    def window(run):
        if run.path not in cache:
            cache[run.path] = _window_values(data, plan, run, w)
        return cache[run.path]

    for ax, (name, unit, k, scale) in zip(axes, measures):
        for method, view, title, reading in fams:
            key, sym = primary_of(method)
            pts, lost = [], []
            for v, r in grid_series(view, scene, method):
                own, members = window(r)
                pts.append((v, scale * own[k], [scale * m[k] for m in members
                                                if math.isfinite(m[k])], r))
                if data.status(r) != "completed":
                    lost.append((v, data.status(r)))
            pts = [p for p in pts if math.isfinite(p[1])]
            color = color_of(method) or "#333333"
            for v, _ in lost:              # a run that did not complete has no window mean
                ax.plot([v], [0.02], marker="x", color=color, ms=8,
                        transform=ax.get_xaxis_transform())
            if lost:
                why = ", ".join(sorted({st for _, st in lost}))
                ax.annotate(f"× {title}: {len(lost)} {why}, no mean",
                            (max(v for v, _ in lost), 0.02), xycoords=("data", "axes fraction"),
                            textcoords="offset points", xytext=(-4, 8), ha="right", fontsize=7,
                            color=color)
            if not pts:
                continue
            xs, ys = [p[0] for p in pts], [p[1] for p in pts]
            ax.plot(xs, ys, marker="o", ms=4, color=color, ls=READING_STYLE.get(reading, "-"),
                    label=f"{title} ({sym})")
            for v, y, ms, r in pts:
                if len(ms) > 1:
                    ax.plot([v, v], [min(ms), max(ms)], color=color, lw=3, alpha=0.35)
                ax.annotate(f"{y:.3g}", (v, y), textcoords="offset points", xytext=(4, 4),
                            fontsize=7, color=color)
                meta["values"].setdefault(name, {})[r.path] = y
            cmp_vc = compared_run(view, scene, VC) if method == VC else None
            for v, y, _, r in pts:
                if cmp_vc is not None and r.path == cmp_vc.path:
                    ax.plot([v], [y], "o", ms=11, mfc="none", mec=color, mew=1.5)
        vc_alpha = plan.config["figures"]["compare"].get(VC, {}).get(primary_of(VC)[0])
        if mp is not None and mp.path in meta["values"].get(name, {}):
            y = meta["values"][name][mp.path]
            # claim 3: the compared VC run's ring must lie on this bar
            at = float(vc_alpha) if vc_alpha is not None else float(mp.params[primary_of(MP)[0]])
            ax.fill_between([at - 0.03, at + 0.03], [y / x] * 2, [y * x] * 2, color=color_of(MP),
                            alpha=0.18, lw=0, label=f"claim 3: ×[{1 / x:.2g}, {x:g}] of {mp.label}")
            ax.plot([float(mp.params[primary_of(MP)[0]])], [y], "o", ms=11, mfc="none",
                    mec=color_of(MP), mew=1.5)
        ax.set_xlabel("α (VC) or ν_t (MP); 0 = SSPH")
        ax.set_ylabel(f"mean over t ≥ {w:g}·T ({unit})")
        ax.set_title(f"{name}, {scene}", fontsize=9)
        ax.legend(fontsize=7)
    fig.suptitle("Claims 2–3: window means along the grid (ringed: the compared pair)")
    save(fig, out, dpi, meta)


def profiles(plan, etab, runs_tab, out, dpi=None):
    """VC's two readings of eq. 10 (free_vortex, literal) at one α, with none, on the blocks."""
    scene = plan.config["figures"]["blocks_scene"]
    alpha = plan.config["figures"]["profiles_relax_factor"]
    series, status = _runs(etab), _status(runs_tab)
    reading = plan.config["figures"]["compare"].get("velocity_correction", {}).get("reading")
    pin = {"reading": reading} if reading else {}
    runs = [plan.baseline(scene)] + [plan.find("study", scene, "velocity_correction",
                                               relax_factor=alpha, profile=p, **pin)
                                     for p in ("free_vortex", "literal")]
    fig, axes = plt.subplots(1, 2, figsize=(7.6, 3.4))
    styles = ["-", "-", "--"]
    colors = ["#333333", "#d62728", "#ff7f0e"]
    for ax, q in zip(axes, ("kinetic_energy", "specific_enstrophy")):
        drawn = 0
        for run, ls, c in zip(runs, styles, colors):
            if run is not None and run.path in series:
                df = _specific(series, status, run.path) if q == "specific_enstrophy" \
                    else series[run.path]
                _plot(ax, df, status.get(run.path), run.label, q, color=c, ls=ls)
                drawn += 1
        if drawn:
            ax.set_xlabel("time (s)")
            ax.set_ylabel(f"{QUANTITY[q][0]} ({QUANTITY[q][1]})")
            ax.legend()
            _clip(ax)
        else:
            _empty(ax, "no runs")
    fig.suptitle(f"VC profile (eq. 10): free vortex vs literal, α = {alpha:g}, {scene}")
    save(fig, out, dpi)


def cost(plan, runs_tab, out, dpi=None):
    """Stacked bars: µs per fluid-particle step by phase, every finished study run."""
    rows = runs_tab[(runs_tab["group"] == "study") & runs_tab["status"].isin(
        ["completed", "diverged"])]
    phases = [c for c in runs_tab.columns if c.startswith("phase_") and c.endswith("_us")]
    fig, ax = plt.subplots(figsize=(9.0, max(2.4, 0.26 * len(rows) + 1.8)), layout="constrained")
    if not len(rows):
        _empty(ax, "no finished study runs")
    else:
        labels = [f"{r.scene}: {r.label}" + (" (diverged)" if r.status == "diverged" else "")
                  for r in rows.itertuples()]
        y = np.arange(len(rows))
        left = np.zeros(len(rows))
        cmap = plt.get_cmap("tab20")          # one colour per phase (12 and more)
        for n, p in enumerate(phases):
            vals = rows[p].fillna(0).to_numpy(dtype=float)
            ax.barh(y, vals, left=left, color=cmap(n % 20),
                    label=p[len("phase_"):-len("_us")].replace("_", " "))
            left += vals
        ax.set_yticks(y, labels)
        ax.invert_yaxis()
        ax.set_xlabel("µs per fluid-particle step (wall time, by phase)")
        fig.legend(ncol=6, loc="outside lower center", fontsize=8)
    ax.set_title("Cost per fluid-particle step")
    save(fig, out, dpi)


def radius(plan, etab, runs_tab, out, dpi=None):
    """Claim 7: E_kin/E_kin(0) of SSPH's rigid rotation at each particle radius; loss vs r."""
    series = _runs(etab)
    runs = [r for r in plan.group("radius") if r.path in series]
    fig, (a, b) = plt.subplots(1, 2, figsize=(7.6, 3.2))
    if not runs:
        _empty(a, "no radius runs")
        _empty(b, "")
    else:
        pts = []
        for run in runs:
            df = series[run.path]
            rr = dict(run.overrides).get("particle_radius")
            e = df["kinetic_energy"].to_numpy()
            a.plot(df["time"], e / e[0], label=f"r = {rr:g} m")
            pts.append((rr, 1 - e[-1] / e[0]))
        a.set_xlabel("time (s)")
        a.set_ylabel("E_kin / E_kin(0)")
        a.legend()
        pts.sort()
        r, loss = np.array(pts).T
        b.plot(r, 100 * loss, "o-", color="#333333", label="SSPH")
        if np.all(loss > 0):
            guide = loss[-1] * (r / r[-1]) ** 2
            b.plot(r, 100 * guide, ":", color="0.5", label="∝ r² (eq. 5)")
            b.set_xscale("log")
            b.set_yscale("log")
        b.set_xlabel("particle radius r (m)")
        b.set_ylabel("energy lost (%)")
        b.legend()
    fig.suptitle(f"Rigid rotation ({plan.config['checks']['radius']['scene']}): SSPH's energy loss")
    save(fig, out, dpi)


def make_all(plan, energy_csv, runs_csv, outs, style=None, dpi=None, surface_csv=None):
    """Every matplotlib figure; outs: key -> path, keys from plan.figure_specs. Returns
    {key: what the figure reports drawing} (Figure 5: the members in each run's band)."""
    use_style(style)
    etab, runs_tab = pd.read_csv(energy_csv), pd.read_csv(runs_csv)
    study = etab[etab["group"] == "study"] if len(etab) else etab
    specs = {s.key: s for s in figure_specs(plan)}
    drawn = {}
    for key, path in outs.items():
        spec = specs.get(key)
        if spec is None:
            raise ValueError(f"unknown figure {key!r}")
        if spec.kind == "figure5":                   # the runs and their ensemble members
            members = etab[etab["group"].isin(["study", "members"])] if len(etab) else etab
            drawn[key] = figure5(plan, members, runs_tab, path, dpi)
        elif spec.kind == "claims_tunnel":
            surface = pd.read_csv(surface_csv) if surface_csv else pd.DataFrame(
                columns=["path", "time", "roughness"])
            claims_tunnel(plan, etab[etab["group"].isin(["study", "members"])] if len(etab)
                          else etab, runs_tab, surface, path, dpi)
        elif spec.kind == "grid":
            grid(plan, study, runs_tab, spec.scene, spec.quantity, path, dpi)
        elif spec.kind == "profiles":
            profiles(plan, study, runs_tab, path, dpi)
        elif spec.kind == "cost":
            cost(plan, runs_tab, path, dpi)
        elif spec.kind == "radius":
            radius(plan, etab[etab["group"] == "radius"] if len(etab) else etab, runs_tab,
                   path, dpi)
    return drawn


# --- the sweeps (sph.study.sweeps): Pareto fronts and stability maps ---------------------------

_MARKERS = {"none": "o", "velocity_correction": "s", "micropolar": "^"}


def _family_label(method, others):
    return label_of(method) + (" (" + ", ".join(str(v) for _, v in others) + ")" if others else "")


_AXIS_SHORT = {"particle_radius": "r", "cfl_factor": "CFL", "density_tolerance": "tol",
               "fixed_time_step": "Δt"}


def _point_text(row, axis_columns, usual=None):
    """A short name of a run's setting: its method's primary parameter and the axis values
    that differ from the entry's usual ones (usual: column -> value; None: all of them)."""
    key, sym = primary_of(row["method"])
    parts = [label_of(row["method"]) + (f" {sym}={row[key]:g}" if key and key in row and
                                        pd.notna(row[key]) else "")]
    if row.get("initial_omega") == "vorticity":
        parts.append("ω(0)=½∇×v")
    for c in axis_columns:
        if c in row and pd.notna(row[c]) and not (usual and usual.get(c) == row[c]):
            name = c.split(".")[-1]
            parts.append(f"{_AXIS_SHORT.get(name, name)}={row[c]:g}")
    return " ".join(parts)


def _plain_log_ticks(ax):
    """Log axes labelled 1, 2, 5 × 10^k in plain numbers (the default's minor labels collide
    on a range of one or two decades)."""
    from matplotlib.ticker import FormatStrFormatter, LogLocator, NullFormatter
    for axis in (ax.xaxis, ax.yaxis):
        axis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0), numticks=40))
        axis.set_major_formatter(FormatStrFormatter("%g"))
        axis.set_minor_formatter(NullFormatter())


def pareto(table, entry, scene, out, dpi=None, axis_columns=(), results=None, spectra=None):
    """Error against cost (log–log), one marker per method family, the front drawn; one panel
    per error measure of the scene (entry: the sweep's scene entry). The 3-D Taylor–Green
    vortex, given the results folder and its spectra table (turbulence_spectra), adds a row
    of each finished run's −dE/dt and spectrum at 9 s beside the spectral reference's, and
    rows of each setting's spectrum at every frame."""
    from .sweeps import ENERGY_GAIN_LIMIT, MEASURE_TEXT, families, measures_of, pareto_front, \
        runaway
    t = table[table["entry"] == entry] if len(table) else table
    measures = [m for m in measures_of(scene) if m in t]
    curves = scene == "taylor_green_3d" and results is not None and spectra is not None
    usual = {c: t[c].mode().iloc[0] for c in axis_columns if c in t and t[c].notna().any()}
    if curves:
        # 4 columns: the error panels and the curve panels two columns wide, then one small
        # panel per setting's spectra over time
        shown = _spectra_runs(t, spectra, usual)
        nsmall = -(-max(len(shown), 1) // 4)
        fig = plt.figure(figsize=(10.8, 8.4 + 2.6 * nsmall))
        gs = fig.add_gridspec(2 + nsmall, 4, height_ratios=[4.2, 4.2] + [2.6] * nsmall)
        axes = [fig.add_subplot(gs[0, 2 * i:2 * i + 2]) for i in range(2)]
        rate, spec = fig.add_subplot(gs[1, :2]), fig.add_subplot(gs[1, 2:])
        turbulence_panels(rate, spec, t, results, spectra)
        small = [fig.add_subplot(gs[2 + i // 4, i % 4]) for i in range(max(len(shown), 1))]
        spectra_over_time(small, shown, spectra)
        # one legend for both curve panels (they share colours and lines), below them
        handles, labels = rate.get_legend_handles_labels()
        extra = [(h, lab) for h, lab in zip(*spec.get_legend_handles_labels())
                 if lab not in labels]
        fig.legend(handles + [h for h, _ in extra], labels + [lab for _, lab in extra],
                   loc="upper center", bbox_to_anchor=(0.5, 0.0), ncol=3, fontsize=7)
    else:
        ncol = max(len(measures), 1)
        fig, grid = plt.subplots(1, ncol, figsize=(5.4 * ncol, 4.2), squeeze=False)
        axes = grid[0]
    if not measures or t.empty:
        _empty(axes[0], f"no trade-off runs of {entry}")
    # usual: each axis's usual value (the one-at-a-time base); labels name only departures
    for ax, m in zip(axes, measures):
        ok = t[(t["status"] == "completed")]
        values = ok[m].astype(float) if len(ok) else pd.Series(dtype=float)
        if not ((values > 0) & np.isfinite(values)).any() or \
                not (ok["cost_seconds"].astype(float) > 0).any():
            _empty(ax, f"{entry}: no finished run has a {m.replace('_', ' ')}")
            continue
        for (method, others), rows in families(ok).items():
            df = pd.DataFrame(rows)
            c = color_of(method) or "#333333"
            # VC started from ω = ½∇×v: a diamond beside the square of the default start
            vort = any(k == "initial_omega" and v == "vorticity" for k, v in others)
            ax.scatter(df["cost_seconds"], df[m], marker="D" if vort else _MARKERS.get(method, "D"),
                       s=28,
                       facecolor="none" if any(v == "increment" for _, v in others) else c,
                       edgecolor=c, label=_family_label(method, others))
        gaining = runaway(ok)            # drawn, crossed out, off the front
        if gaining.any():
            g = ok[gaining]
            ax.scatter(g["cost_seconds"], g[m], marker="x", s=46, color="k", lw=1,
                       label=f"gains energy (> {ENERGY_GAIN_LIMIT:.0%} of E(0))")
        fair = ok[~gaining]
        front = pareto_front(fair["cost_seconds"], fair[m]) if len(fair) else []
        if front:
            f = fair.iloc[front]
            ax.step(f["cost_seconds"], f[m], where="post", color="0.3", lw=1, ls="--",
                    label="Pareto front")
            for _, row in f.iterrows():       # name the settings on the front
                ax.annotate(_point_text(row, axis_columns, usual), (row["cost_seconds"], row[m]),
                            textcoords="offset points", xytext=(4, 4), fontsize=6.5,
                            color="0.25")
        div = t[t["status"] == "diverged"]
        if len(div):
            ax.text(0.02, 0.02, f"{len(div)} diverged run(s) not drawn", transform=ax.transAxes,
                    fontsize=8, color="#b00")
        ax.set_xscale("log")
        ax.set_yscale("log")
        _plain_log_ticks(ax)
        ax.set_xlabel("cost: loop CPU time (s)")
        ax.set_ylabel(MEASURE_TEXT.get(m, m))
        ax.set_title(f"{entry}: {m.replace('_', ' ')}")
        if len(ok):
            ax.legend(fontsize=7)
    save(fig, out, dpi)


def _box_n(cfg):
    """Particles per side of a periodic box."""
    return int(round((cfg["periodic"]["max"][0] - cfg["periodic"]["min"][0])
                     / (2 * cfg["particle_radius"])))


def _reference_spectra():
    """(n of the reference, its spectra table or None)."""
    from .sweeps import TURBULENCE_REFERENCE, TURBULENCE_SPECTRA
    n_ref = TURBULENCE_REFERENCE.stem.rsplit("_", 1)[-1]
    return n_ref, pd.read_csv(TURBULENCE_SPECTRA) if TURBULENCE_SPECTRA.is_file() else None


def _nearest_frame(spec, at):
    """The rows of a run's spectra table at its frame nearest `at` s."""
    times = spec["time"].unique()
    return spec[spec["time"] == times[np.argmin(np.abs(times - at))]]


def turbulence_panels(ax_rate, ax_spec, t, results, spectra):
    """−dE/dt over 1 s windows of each finished run (colour: method, line: resolution) over
    the spectral reference's, and each run's spectrum at the frame nearest 9 s (from the
    spectra table, turbulence_spectra) over the reference's at 9 s (docs/methods.md §8)."""
    from .sweeps import DISSIPATION_WINDOW, SPECTRUM_TIME, specific_energy, turbulence_reference
    from .spectra import windowed_dissipation_rate
    ref = turbulence_reference()
    n_ref, ref_spec = _reference_spectra()
    ax_rate.plot(ref["window_time"], ref["dissipation"], color="k", lw=2.2,
                 label=f"spectral {n_ref}³ (reference)")
    ax_rate.plot(ref["time"], ref["enstrophy_dissipation"], color="k", lw=0.8, ls=":",
                 label="its 2ν⟨½|∇×v|²⟩")
    ax_rate.plot([ref["peak_time"]], [ref["peak_dissipation"]], marker="*", ms=11, color="k",
                 ls="none", label="512³ DNS's peak (van Rees et al. 2011)")
    col = f"E_t{SPECTRUM_TIME:g}"
    if ref_spec is not None and col in ref_spec:
        keep = (ref_spec["k"] > 0) & (ref_spec[col] > 0)
        ax_spec.loglog(ref_spec["k"][keep], ref_spec[col][keep], color="k", lw=2.2,
                       label=f"spectral {n_ref}³ (reference)")
    styles = ["-", "--", ":", "-."]
    radii = sorted({float(r) for r in t["particle_radius"].dropna()}) if len(t) else []
    done = t[t["status"] == "completed"] if len(t) else t
    # the axes besides the radius that the entry varies name a run in the legend
    varied = [k for k in ("cfl_factor",) if k in t and t[k].nunique() > 1]
    for _, row in done.iterrows():
        run_dir = Path(results) / row["path"]
        cfg = json.loads((run_dir / "run.json").read_text())["config"]
        energy = pd.read_csv(run_dir / "energy.csv")
        ls = styles[radii.index(float(row["particle_radius"])) % len(styles)] \
            if float(row["particle_radius"]) in radii else "-"
        c = color_of(row["method"]) or "#333333"
        name = f"{row['label']}, {_box_n(cfg)}³" + "".join(
            f", {k.split('.')[-1].replace('_factor', '')} {row[k]:g}" for k in varied)
        tt, e, _ = specific_energy(energy, cfg)
        if tt[-1] - tt[0] >= DISSIPATION_WINDOW:
            tc, eps = windowed_dissipation_rate(tt, e, DISSIPATION_WINDOW)
            ax_rate.plot(tc, eps, color=c, ls=ls, lw=1, label=name)
        spec = spectra[spectra["path"] == row["path"]]
        if len(spec):
            at = _nearest_frame(spec, SPECTRUM_TIME)
            keep = at["energy"] > 0
            ax_spec.loglog(at["k"][keep], at["energy"][keep], color=c, ls=ls, lw=1, label=name)
    # a run that gains energy fast (−dE/dt ≪ 0) would squash every other curve: the panel
    # shows −0.5 to 2.5 times the DNS's peak and says which curves leave it
    lo, hi = -0.5 * ref["peak_dissipation"], 2.5 * ref["peak_dissipation"]
    out = [line.get_label() for line in ax_rate.get_lines()
           if len(line.get_ydata()) and (np.nanmin(line.get_ydata()) < lo
                                         or np.nanmax(line.get_ydata()) > hi)]
    ax_rate.set_ylim(lo, hi)
    if out:
        note = f"{len(out)} curve(s) leave the panel: " + "; ".join(out[:3]) + \
            ("; …" if len(out) > 3 else "")
        ax_rate.text(0.02, 0.02, "\n".join(textwrap.wrap(note, 70)), transform=ax_rate.transAxes,
                     fontsize=6.5, color="#b00", va="bottom")
    ax_rate.set_xlabel("t (s)")
    ax_rate.set_ylabel(f"−dE/dt over {DISSIPATION_WINDOW:g} s windows (m²/s³)")
    ax_rate.set_title("Dissipation rate against the spectral reference")
    kk = np.array([2.0, 16.0])
    ax_spec.loglog(kk, 0.02 * kk ** (-5 / 3), color="0.5", lw=0.8, ls="--", label="k^(−5/3)")
    top = max((line.get_ydata().max() for line in ax_spec.get_lines()), default=1.0)
    ax_spec.set_ylim(1e-7 * top, 3 * top)          # the reference's empty k = 1 shell: 1e-33
    ax_spec.set_xlabel("k (1/m)")
    ax_spec.set_ylabel("E(k) (m³/s²)")
    ax_spec.set_title(f"Energy spectrum at the frame nearest {SPECTRUM_TIME:g} s")


def _spectra_runs(t, spectra, usual):
    """The rows of t drawn over time: per setting (label), its run at the entry's finest
    radius with frames, at the usual value of the other axes where it has one."""
    if not len(t) or spectra is None or not len(spectra):
        return []
    framed = t[t["path"].isin(set(spectra["path"]))]
    if not len(framed):
        return []
    finest = framed[framed["particle_radius"] == framed["particle_radius"].min()]
    shown = []
    for label in dict.fromkeys(finest["label"]):
        rows = finest[finest["label"] == label]
        at_usual = rows
        for c, v in usual.items():
            if c != "particle_radius" and c in rows and (rows[c] == v).any():
                at_usual = at_usual[at_usual[c] == v]
        shown.append((at_usual if len(at_usual) else rows).iloc[0])
    return shown


def spectra_over_time(axes, rows, spectra):
    """One panel per run (rows of the sweep table): its spectrum at every frame after the
    start, coloured by time, over the reference's spectra (black; solid: 9 s, dashed: 5 s)."""
    n_ref, ref_spec = _reference_spectra()
    if not rows:
        _empty(axes[0], "no 3-D Taylor–Green run wrote frames")
        return
    t_end = max(float(spectra["time"].max()), 1e-9)
    cmap = plt.get_cmap("viridis")
    for ax, row in zip(axes, rows):
        spec = spectra[spectra["path"] == row["path"]]
        for time, frame in spec.groupby("time"):
            keep = frame["energy"] > 0
            if time > 0 and keep.any():
                ax.loglog(frame["k"][keep], frame["energy"][keep], lw=0.9,
                          color=cmap(time / t_end))
        for col, ls in (("E_t5", "--"), ("E_t9", "-")):
            if ref_spec is not None and col in ref_spec:
                keep = (ref_spec["k"] > 0) & (ref_spec[col] > 0)
                ax.loglog(ref_spec["k"][keep], ref_spec[col][keep], color="k", lw=1.2, ls=ls)
        n = int(round(float(row["n_fluid"]) ** (1 / 3)))
        cfl = f", CFL {row['cfl_factor']:g}" if "cfl_factor" in row and \
            pd.notna(row["cfl_factor"]) else ""
        state = "" if row["status"] == "completed" else f" ({row['status']})"
        ax.set_title(f"{row['label']},\n{n}³{cfl}{state}", fontsize=7.5)   # 2 lines: 4 a row
        ax.set_xlabel("k (1/m)", fontsize=7)
        ax.set_ylim(1e-8, 0.3)
        ax.tick_params(labelsize=6.5)
    axes[0].set_ylabel("E(k) (m³/s²)", fontsize=7)
    sm = plt.cm.ScalarMappable(cmap=cmap, norm=plt.Normalize(0, t_end))
    bar = axes[-1].figure.colorbar(sm, ax=axes[len(rows) - 1], pad=0.02)
    bar.set_label("frame time t (s)", fontsize=7)
    bar.ax.tick_params(labelsize=6.5)
    for ax in axes[len(rows):]:
        ax.set_axis_off()


def stability_map(table, entry, axis, out, readings=(), dpi=None):
    """Per method family: parameter (x) against a time-step axis (y), ○ finished, × diverged
    (with the time reached), the measured boundary and VC's linear estimate beside it."""
    from .sweeps import families, linear_limit
    t = table[table["entry"] == entry] if len(table) else table
    fams = [(k, pd.DataFrame(v)) for k, v in families(t).items() if k[0] != "none"]
    base = t[t["method"] == "none"] if len(t) else t
    ncol = min(3, max(len(fams), 1))                 # rows of 3: legible at the report's width
    nrow = -(-max(len(fams), 1) // ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.8 * ncol, 3.2 * nrow + 0.4), squeeze=False,
                             sharey=True)
    for ax in axes.flat[len(fams):]:
        ax.set_axis_off()
    axes = axes.flatten()
    if not fams:
        axes[0].set_axis_on()
        _empty(axes[0], f"no extremes runs of {entry}")
    for ax, ((method, others), df) in zip(axes, fams):
        key, sym = primary_of(method)
        df = pd.concat([df, base.assign(**{key: 0.0})], ignore_index=True) if len(base) else df
        y = df[axis].astype(float) if axis in df else pd.Series(np.zeros(len(df)))
        fine = df["status"] == "completed"
        ax.scatter(df[key][fine], y[fine], marker="o", facecolor="none", edgecolor="#2a7",
                   s=40, label="finished")
        ax.scatter(df[key][~fine], y[~fine], marker="x", color="#c22", s=40, label="diverged")
        for xv, yv, tr in zip(df[key][~fine], y[~fine], df["end_time_reached"][~fine]):
            ax.annotate(f"{tr:.2g} s", (xv, yv), textcoords="offset points", xytext=(4, 3),
                        fontsize=7, color="#c22")
        # measured boundary: per y, midway between the largest finished and smallest diverged x
        for yv in sorted(set(y)):
            at = df[y == yv]
            bad = at[at["status"] == "diverged"][key]
            good = at[(at["status"] == "completed") & (at[key] < (bad.min() if len(bad) else np.inf))][key]
            if len(bad) and len(good):
                ax.plot([0.5 * (good.max() + bad.min())] * 2, [yv - 0.15 * abs(yv) - 1e-9,
                        yv + 0.15 * abs(yv) + 1e-9], color="#c22", lw=2)
        est = linear_limit(method, dict(others), readings)
        if est is not None and est > 0:
            ax.axvline(est, color="0.4", ls=":", label=f"linear limit {sym} = {est:.2g}")
        ax.set_xlabel(f"{sym} ({key})")
        ax.set_title(_family_label(method, others), fontsize=9)
        ax.legend(fontsize=7)
    for ax in axes[::ncol]:
        ax.set_ylabel(axis or "(one setting)")
    fig.suptitle(f"Stability: {entry}")
    save(fig, out, dpi)
