"""Matplotlib figures of the study (Agg, one style file, PNGs written atomically).

Each function takes the plan, the collected tables and an output path; a figure whose
runs are missing still gets a PNG that says what is missing, so the report never breaks.
"""
import io
import math

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from .. import outputs  # noqa: E402
from .plan import (color_of, compare_runs, figure_specs, grid_series, label_of,  # noqa: E402
                   primary_of, swept_methods)

QUANTITY = {"kinetic_energy": ("kinetic energy E_kin", "J"),
            "enstrophy": ("enstrophy Σ ½m|∇×v|²", "kg/s²"),
            "rotational_energy": ("stored rotational energy Σ ½m r²|ω|²", "J"),
            "potential_energy": ("potential energy", "J")}


def use_style(path):
    if path:
        plt.style.use(str(path))


def save(fig, path, dpi=None):
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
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


def _clip(*axes):
    """Fit the y range to the runs that did not diverge (a blow-up would flatten the rest)."""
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


def figure5(plan, etab, runs_tab, out, dpi=None):
    """Falling blocks: kinetic energy over time, none vs MP vs VC (the compared pair), each
    with its ensemble's min–max band (etab: the runs' and their members' rows). Returns
    {run label: members in its band (1: no band)}."""
    scene = plan.config["figures"]["blocks_scene"]
    series, status = _runs(etab), _status(runs_tab)
    fig, ax = plt.subplots(figsize=(7, 3.6))
    drawn = {}
    for run in compare_runs(plan, scene):
        if run is None or run.path not in series:
            continue
        n = _band(ax, plan, run, series, status, "kinetic_energy", color_of(run.method))
        _plot(ax, series[run.path], status.get(run.path),
              run.label + (f" (band: {n} members)" if n > 1 else ""), color=color_of(run.method))
        drawn[run.label] = n
    if not drawn:
        _empty(ax, f"no finished runs of {scene}")
    else:
        ax.set_xlabel("time (s)")
        ax.set_ylabel("fluid kinetic energy (J)")
        ax.legend()
        _clip(ax)
    ax.set_title(f"Figure 5: kinetic energy of the fluid, {scene}")
    save(fig, out, dpi)
    return drawn


def grid(plan, etab, runs_tab, scene, quantity, out, dpi=None):
    """One panel per method: the quantity over time for each grid value (0 = none)."""
    series, status = _runs(etab), _status(runs_tab)
    name, unit = QUANTITY[quantity]
    methods = swept_methods()
    fig, axes = plt.subplots(1, len(methods), figsize=(3.8 * max(len(methods), 1), 3.4),
                             sharey=True)
    for ax, method in zip(np.atleast_1d(axes), methods):
        key, sym = primary_of(method)
        pts = [(v, r) for v, r in grid_series(plan, scene, method) if r.path in series]
        vmax = max([v for v, _ in pts] + [1e-9])
        cmap = plt.get_cmap("viridis")
        for v, r in pts:
            _plot(ax, series[r.path], status.get(r.path), f"{sym} = {v:g}" +
                  (" (none)" if r.method == "none" else ""), quantity,
                  color=cmap(0.85 * v / vmax) if r.method != "none" else "#333333")
        ax.set_title(f"{label_of(method)}: {scene}")
        if len(pts) <= 1:
            _empty(ax, f"no {label_of(method)} runs finished" if not pts else
                   f"only the none run: {label_of(method)} not run")
            if pts:
                ax.legend()
            continue
        ax.set_xlabel("time (s)")
        ax.legend()
    _clip(*np.atleast_1d(axes))
    np.atleast_1d(axes)[0].set_ylabel(f"{name} ({unit})")
    save(fig, out, dpi)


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
    for ax, q in zip(axes, ("kinetic_energy", "enstrophy")):
        drawn = 0
        for run, ls, c in zip(runs, styles, colors):
            if run is not None and run.path in series:
                _plot(ax, series[run.path], status.get(run.path), run.label, q, color=c, ls=ls)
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
    fig, ax = plt.subplots(figsize=(7.6, max(2.4, 0.28 * len(rows) + 1.2)))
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
        ax.legend(ncol=4, loc="upper center", bbox_to_anchor=(0.5, -0.18 - 0.6 / max(len(rows), 1)))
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


def make_all(plan, energy_csv, runs_csv, outs, style=None, dpi=None):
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


def pareto(table, entry, scene, out, dpi=None, axis_columns=()):
    """Error against cost (log–log), one marker per method family, the front drawn; one panel
    per error measure of the scene (entry: the sweep's scene entry)."""
    from .sweeps import MEASURE_TEXT, families, measures_of, pareto_front
    t = table[table["entry"] == entry] if len(table) else table
    measures = [m for m in measures_of(scene) if m in t]
    fig, axes = plt.subplots(1, max(len(measures), 1), figsize=(5.4 * max(len(measures), 1), 4.2),
                             squeeze=False)
    axes = axes[0]
    if not measures or t.empty:
        _empty(axes[0], f"no trade-off runs of {entry}")
    # the usual value of each axis (the one-at-a-time base): labels name only departures
    usual = {c: t[c].mode().iloc[0] for c in axis_columns if c in t and t[c].notna().any()}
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
        front = pareto_front(ok["cost_seconds"], ok[m]) if len(ok) else []
        if front:
            f = ok.iloc[front]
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
