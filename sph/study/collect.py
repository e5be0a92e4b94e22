"""Gather every run of the plan into tidy tables (CSV, written atomically).

Under results/<study>/tables/:
energy.csv   one row per run and output time: scene, method, parameters, status and every
             energy.csv column (the input of every figure)
runs.csv     one row per planned run (including ones not run): status, steps, wall time,
             throughput, solver iterations, per-phase cost
surface.csv  free-surface roughness per stored frame (runs that write frames)
"""
import io
import json
import math
from pathlib import Path

import numpy as np
import pandas as pd

from .. import outputs
from .plan import REPORT_GROUPS, primary_of, swept_methods

KEYS = ["group", "scene", "method", "label", "tag", "path"]


def param_keys(plan):
    keys = []
    for r in plan.runs.values():
        for k in sorted(r.params):
            if k not in keys:
                keys.append(k)
    for k in (primary_of(m)[0] for m in swept_methods()):
        if k not in keys:
            keys.append(k)
    return keys


def read_run(results, run):
    """(meta dict, energy DataFrame) of one finished run; meta None if it did not finish."""
    d = Path(results) / run.path
    try:
        meta = json.loads((d / "run.json").read_text())
    except FileNotFoundError:
        return None, None
    energy = pd.read_csv(d / "energy.csv")
    return meta, energy


def write_csv(path, df):
    buf = io.StringIO()
    df.to_csv(buf, index=False, float_format=None)
    outputs.atomic_write_text(path, buf.getvalue())


def collect(plan, results, energy_out, runs_out, surface_out):
    results = Path(results)
    pkeys = param_keys(plan)
    frames, rows, surf = [], [], []
    for run in plan.runs.values():
        if run.group not in REPORT_GROUPS:   # references: update_references; sweeps: sweeps.py
            continue
        base = {"group": run.group, "scene": run.scene, "method": run.method,
                "label": run.label, "tag": run.tag, "path": run.path}
        params = {k: run.params.get(k, np.nan) for k in pkeys}
        meta, energy = read_run(results, run)
        if meta is None:
            rows.append({**base, **params, "status": "missing",
                         "reason": "no run.json (job not run or failed)"})
            continue
        e = energy.copy()
        for k, v in reversed(list({**base, **params, "status": meta.get("status")}.items())):
            e.insert(0, k, v)
        frames.append(e)
        rows.append({**base, **params, **cost_row(meta, energy)})
        surf += surface_rows(results / run.path, meta, base)
    for s in plan.skipped:
        if s["group"] not in REPORT_GROUPS:
            continue
        rows.append({"group": s["group"], "scene": s["scene"], "method": s["method"],
                     "label": s["method"], "tag": "", "path": "",
                     **{k: s["params"].get(k, np.nan) for k in pkeys},
                     "status": "not_run", "reason": s["reason"]})
    energy_cols = KEYS + pkeys + ["status"] + outputs.ENERGY_COLUMNS
    etab = pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(columns=energy_cols)
    write_csv(energy_out, etab[energy_cols])
    write_csv(runs_out, pd.DataFrame(rows))
    scols = KEYS + ["time", "roughness", "surface_columns", "n_fluid"]
    write_csv(surface_out, pd.DataFrame(surf, columns=scols))
    return etab


def cost_row(meta, energy):
    """Cost and solver figures of one run; per-phase cost in µs per fluid-particle step."""
    steps = int(meta.get("steps") or 0)
    loop = float(meta.get("loop_seconds") or 0.0)
    fps = float(meta.get("fluid_particle_steps_per_second") or 0.0)
    particle_steps = fps * loop
    cfg = meta.get("config", {})
    row = {
        "status": meta.get("status"), "reason": meta.get("reason", ""),
        "particle_radius": cfg.get("particle_radius"), "density0": cfg.get("density0"),
        "fluid_volume_factor": cfg.get("fluid_volume_factor", 1.0), "end_time": cfg.get("end_time"),
        "end_time_reached": meta.get("end_time_reached", float(energy["time"].iloc[-1])),
        "steps": steps, "n_fluid_final": int(energy["n_fluid"].iloc[-1]),
        "n_fluid_mean": float(energy["n_fluid"].mean()),
        "setup_seconds": meta.get("setup_seconds"), "loop_seconds": loop,
        "loop_cpu_seconds": meta.get("loop_cpu_seconds"),
        "ms_per_step": 1e3 * loop / steps if steps else math.nan,
        "fluid_particle_steps_per_second": fps,
        "us_per_particle_step": 1e6 / fps if fps > 0 else math.nan,
        "mean_density_iterations": meta.get("mean_density_iterations"),
        "mean_divergence_iterations": meta.get("mean_divergence_iterations"),
        "mean_neighbors": float(energy["mean_neighbors"].mean()),
        "threads": meta.get("threads"), "git_commit": meta.get("git_commit"),
    }
    for phase, sec in (meta.get("phase_seconds") or {}).items():
        row[f"phase_{phase}_us"] = 1e6 * sec / particle_steps if particle_steps > 0 else math.nan
    return row


# --- free-surface roughness (claim 2's second measure) ------------------------------------

def frame_list(run_dir):
    """[(time, fluid file, solids file or None)] from run_dir/frames/frames.json, or []."""
    index = Path(run_dir) / "frames" / "frames.json"
    if not index.is_file():
        return []
    out = []
    for f in json.loads(index.read_text()):
        fluid = index.parent / f["fluid"]
        solids = index.parent / f["solids"] if f.get("solids") else None
        out.append((float(f["time"]), fluid, solids))
    return out


def read_points(path):
    """(points, point arrays) of a VTK PolyData file."""
    import pyvista as pv
    mesh = pv.read(str(path))
    return np.asarray(mesh.points), {k: np.asarray(mesh.point_data[k]) for k in mesh.point_data}


def surface_roughness(points, cell, up=1, gap=None, min_stack=1, inside=None):
    """RMS of the free surface's height about its local 3 × 3-column mean (m).

    Particles are binned into vertical columns of width `cell` on the two horizontal axes.
    A column's particles split into stacks wherever two neighbours in height are more than
    `gap` apart (None: one stack); its surface height is the top of its highest stack of at
    least `min_stack` particles, so a droplet or a thin spray above the water does not count.
    Only the region `inside` ((lo, hi) on the horizontal axes; None: every particle) is
    binned, and only columns whose 8 neighbours all have a surface count, so walls and the
    fluid's edge do not. Returns (roughness, number of columns counted).
    """
    hor = [a for a in range(3) if a != up]
    if inside is not None:
        lo, hi = (np.asarray(v, dtype=float) for v in inside)
        keep = np.all((points[:, hor] >= lo) & (points[:, hor] < hi), axis=1)
        points = points[keep]
    if len(points) == 0:
        return math.nan, 0
    origin = lo if inside is not None else points[:, hor].min(axis=0)
    ij = np.floor((points[:, hor] - origin) / cell).astype(np.int64)
    nx, nz = ij.max(axis=0) + 1
    flat = (ij[:, 0] + 1) * (nz + 2) + (ij[:, 1] + 1)
    order = np.lexsort((points[:, up], flat))
    col, y = flat[order], points[order, up]
    starts = np.r_[True, col[1:] != col[:-1]]
    if gap is not None:
        starts |= np.r_[True, np.diff(y) > gap]
    stack = np.cumsum(starts) - 1                       # stack id of each particle, by height
    size = np.bincount(stack)
    ends = np.r_[stack[1:] != stack[:-1], True]         # the top particle of each stack
    ok = ends & (size[stack] >= min_stack)
    top = np.full((nx + 2) * (nz + 2), -np.inf)
    np.maximum.at(top, col[ok], y[ok])                  # the highest qualifying stack's top
    top[~np.isfinite(top)] = np.nan
    h = top.reshape(nx + 2, nz + 2)
    core = h[1:-1, 1:-1]
    neigh = np.stack([h[1 + di:h.shape[0] - 1 + di, 1 + dj:h.shape[1] - 1 + dj]
                      for di in (-1, 0, 1) for dj in (-1, 0, 1) if (di, dj) != (0, 0)])
    ok = np.isfinite(core) & np.all(np.isfinite(neigh), axis=0)
    if not ok.any():
        return math.nan, 0
    dev = core[ok] - neigh[:, ok].mean(axis=0)
    return float(np.sqrt(np.mean(dev ** 2))), int(ok.sum())


def surface_region(cfg, up, cell):
    """(lo, hi) on the horizontal axes of the walls' interior (box_walls) less one column
    on every side, where the fluid climbing or spilling over a wall would count; None
    without walls."""
    hor = [a for a in range(3) if a != up]
    walls = [b for b in cfg.get("boundaries", []) if b.get("type") == "box_walls"]
    if not walls:
        return None
    lo = np.max([np.asarray(b["min"], dtype=float)[hor] for b in walls], axis=0) + cell
    hi = np.min([np.asarray(b["max"], dtype=float)[hor] for b in walls], axis=0) - cell
    return (lo, hi) if np.all(hi > lo) else None


def surface_rows(run_dir, meta, base):
    frames = frame_list(run_dir)
    if not frames:
        return []
    cfg = meta.get("config", {})
    r = float(cfg.get("particle_radius", 0.025))
    g = np.asarray(cfg.get("gravity", [0, -9.81, 0]), dtype=float)
    up = int(np.argmax(np.abs(g))) if np.any(g) else 1
    cell = 4 * r     # two spacings: a column holds about 4 particles per layer
    out = []
    for t, fluid, _ in frames:
        try:
            pts, _ = read_points(fluid)
        except Exception as e:  # a damaged frame is reported, not fatal
            print(f"warning: {fluid}: {e}")
            continue
        rough, ncol = surface_roughness(pts, cell, up, gap=cell, min_stack=4,
                                        inside=surface_region(cfg, up, cell))
        out.append({**base, "time": t, "roughness": rough, "surface_columns": ncol,
                    "n_fluid": len(pts)})
    return out
