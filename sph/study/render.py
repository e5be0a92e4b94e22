"""Particle renders (Figures 1 and 4) with PyVista off screen, degrading to a placeholder.

VTK segfaults, rather than raising, when EGL or Mesa is missing. So the parent process
never draws: it first runs a tiny probe render in a subprocess, then the real renders in
another (`python -m sph.study.render JOB.json PANEL_DIR`), and composes the panel images
with matplotlib. Any failure (probe crash, render crash, timeout, no frames) gives a
placeholder PNG that states the reason, and a status JSON the report reads.
"""
import io
import json
import math
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from .. import outputs
from .collect import frame_list
from .plan import (RENDER_SCENE, compared_run, grid_series, label_of, panel_families,
                   primary_of)

ENV = {"VTK_DEFAULT_OPENGL_WINDOW": "vtkEGLRenderWindow", "PYVISTA_OFF_SCREEN": "true"}

PROBE_CODE = """
import numpy as np, pyvista as pv
p = pv.Plotter(off_screen=True, window_size=(64, 48))
p.add_mesh(pv.PolyData(np.random.default_rng(0).random((50, 3))), render_points_as_spheres=True,
           point_size=4)
p.render()
img = p.screenshot(return_img=True)
p.close()
assert img.shape[:2] == (48, 64), img.shape
print("render-ok")
"""


def _env():
    env = dict(os.environ)
    env.update(ENV)
    return env


def _describe_failure(proc_rc, stderr):
    if proc_rc < 0:
        try:
            name = signal.Signals(-proc_rc).name
        except ValueError:
            name = f"signal {-proc_rc}"
        return f"VTK crashed with {name} (off-screen OpenGL unavailable: EGL or Mesa missing?)"
    tail = [line for line in (stderr or "").strip().splitlines() if line.strip()][-1:]
    return f"exit status {proc_rc}" + (f": {tail[0][:300]}" if tail else "")


def probe(timeout=120):
    """(ok, reason): can this machine render off screen? Run in a subprocess."""
    try:
        proc = subprocess.run([sys.executable, "-c", PROBE_CODE], env=_env(), timeout=timeout,
                              capture_output=True, text=True)
    except subprocess.TimeoutExpired:
        return False, f"the probe render did not finish in {timeout} s"
    if proc.returncode == 0 and "render-ok" in proc.stdout:
        return True, ""
    return False, "probe render failed: " + _describe_failure(proc.returncode, proc.stderr)


# --- which panels -----------------------------------------------------------------------------

def figure1_panels(plan):
    """One row per swept method, VC once per reading of eq. 8 (MP ν_t = 0 …, VC α = 0 …;
    0 = none), tunnel scene."""
    cfg = plan.config
    scene = cfg["figures"]["tunnel_scene"]
    t = cfg["renders"]["figure1_time"]
    rows = []
    for method, view, short, _ in panel_families(plan):
        key, sym = primary_of(method)
        series = grid_series(view, scene, method)
        row = [{"title": f"{short} {sym} = {v:g}" + (" (SSPH)" if r.method == "none"
                                                              else ""),
                "run": r.path, "time": t, "when": "last frame" if t is None else f"t ≈ {t:g} s"}
               for v, r in series]
        planned = set(v for v, _ in series)
        for g in cfg["grid"]:
            if g["method"] == method:
                for v in g["params"].get(key, []):
                    if float(v) not in planned:
                        row.append({"title": f"{short} {sym} = {v:g}", "run": None,
                                    "time": t, "when": "",
                                    "note": f"{label_of(method)} not run in this build"})
        rows.append(row)
    return rows


def compared_panels(plan, scene):
    """[(title, run or None, note)]: none, MP and VC under each reading of eq. 8 (the
    compared runs, figures.compare)."""
    out = [("SSPH (none)", plan.baseline(scene), "")]
    for method, view, short, reading in panel_families(plan):
        run = compared_run(view, scene, method)
        title = run.label if run else short
        if run and reading and reading not in title:
            title += f" ({reading})"
        out.append((title, run, "" if run else f"{label_of(method)} not run"))
    return out


def figure4_panels(plan):
    """One row per compared run (none, MP, VC per reading) at the configured times, blocks."""
    cfg = plan.config
    scene = cfg["figures"]["blocks_scene"]
    rows = []
    for title, run, note in compared_panels(plan, scene):
        rows.append([{"title": title, "when": f"t ≈ {t:g} s",
                      "run": run.path if run else None, "time": t,
                      **({"note": note} if note else {})}
                     for t in cfg["renders"]["figure4_times"]])
    return rows


def surface_panels(plan, scene, t):
    """One row per compared run (none, MP, VC per reading) at time t (None: the last frame):
    the lit fluid surface with the solids, and beside it the particles coloured by vorticity
    magnitude, the same camera and colour scale in every row."""
    when = "last frame" if t is None else f"t ≈ {t:g} s"
    return [[{"title": f"{title}: {mode}", "run": run.path if run else None, "time": t,
              "when": when, "mode": mode, **({"note": note} if note else {})}
             for mode in ("surface", "vorticity")]
            for title, run, note in compared_panels(plan, scene)]


def panels_of(which, plan):
    """The panel rows of a render (RENDERS)."""
    cfg = plan.config
    if which == "figure1":
        return figure1_panels(plan)
    if which == "figure4":
        return figure4_panels(plan)
    scene = cfg["figures"][RENDER_SCENE[which]]
    t = cfg["renders"]["surface_tunnel_time" if which == "surface_tunnel"
                       else "surface_blocks_time"]
    return surface_panels(plan, scene, t)


def resolve(rows, results):
    """Attach frame files (nearest stored time) to each panel; note panels without."""
    results = Path(results)
    for row in rows:
        for p in row:
            if p.get("note"):
                continue
            run_dir = results / p["run"]
            meta = run_dir / "run.json"
            if not meta.is_file():
                p["note"] = "run did not finish"
                continue
            meta = json.loads(meta.read_text())
            status = meta.get("status")
            # tank and channel walls (box_walls) would hide the fluid: draw only the objects
            p["wall_bodies"] = [n for n, b in enumerate(meta.get("config", {}).get("boundaries",
                                                                                   []))
                                if b.get("type") == "box_walls"]
            frames = frame_list(run_dir)
            if not frames:
                p["note"] = "no frames (this scene writes none)"
                continue
            times = np.array([f[0] for f in frames])
            i = len(frames) - 1 if p["time"] is None else int(np.argmin(np.abs(times - p["time"])))
            p["frame_time"], fluid, solids = frames[i]
            p["fluid"] = str(fluid)
            p["solids"] = str(solids) if solids else None
            p["when"] = f"t = {p['frame_time']:.2f} s"
            p["spacing"] = 2 * float(meta.get("config", {}).get("particle_radius", 0.0))
            if status == "diverged":
                p["when"] += f" (run diverged at {meta.get('end_time_reached', math.nan):.2f} s)"
    return rows


# --- composition and placeholders ---------------------------------------------------------------

def _save_fig(fig, path):
    import matplotlib.pyplot as plt
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    outputs.atomic_write_bytes(path, buf.getvalue())


def placeholder(out_png, title, reason):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 2.2))
    ax.set_axis_off()
    ax.text(0.5, 0.62, f"{title}: not rendered", ha="center", va="center", fontsize=12,
            weight="bold", transform=ax.transAxes)
    ax.text(0.5, 0.32, reason, ha="center", va="center", fontsize=9, wrap=True,
            transform=ax.transAxes, color="0.3")
    _save_fig(fig, out_png)


def compose(rows, panel_dir, out_png, title, clim, cmap, window, bar_label="speed (m/s)"):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    nrow, ncol = len(rows), max(len(r) for r in rows)
    w, h = window
    dpi = 100
    # the report shows the figure ~1050 px wide: the text scales with the figure so that it
    # is ~12 px there
    font = max(8.0, 12.0 * (ncol * w + 120) / 1050 * 72 / dpi)
    fig, axes = plt.subplots(nrow, ncol, figsize=(ncol * w / dpi + 1.2, nrow * (h / dpi + 0.45)
                                                  + 0.5 + font / 36), squeeze=False, dpi=dpi,
                             layout="constrained")
    for i in range(nrow):
        for j in range(ncol):
            ax = axes[i][j]
            ax.set_xticks([])
            ax.set_yticks([])
            if j >= len(rows[i]):
                ax.set_axis_off()
                continue
            p = rows[i][j]
            img = Path(panel_dir) / f"panel_{i}_{j}.png"
            if img.is_file():
                ax.imshow(plt.imread(str(img)))
            else:
                ax.set_facecolor("0.93")
                ax.text(0.5, 0.5, p.get("note", "not rendered"), ha="center", va="center",
                        transform=ax.transAxes, fontsize=8, color="0.35", wrap=True)
            ax.set_title(p["title"] + ("\n" + p["when"] if p.get("when") else ""), fontsize=font)
    sm = plt.cm.ScalarMappable(cmap=cmap, norm=plt.Normalize(*clim))
    bar = fig.colorbar(sm, ax=axes, shrink=0.6)
    bar.set_label(bar_label, fontsize=font)
    bar.ax.tick_params(labelsize=0.9 * font)
    fig.suptitle(title, fontsize=1.25 * font)
    _save_fig(fig, out_png)


# --- the figure rules' entry point ---------------------------------------------------------------

def render_figure(which, plan, results, out_png, out_json, theme=None):
    """Render one of RENDERS (Figure 1 or 4 as particles, or a scene's surface and vorticity
    figure) to out_png; status to out_json."""
    cfg = plan.config["renders"]
    fams = panel_families(plan)
    rows = " / ".join(title for _, _, title, _ in fams)
    title = {"figure1": f"Figure 1: hemisphere tunnel, one row per method ({rows}, top to bottom)",
             "figure4": f"Figure 4: falling blocks, SSPH / {rows}",
             "surface_tunnel": f"Hemisphere tunnel: fluid surface and vorticity, SSPH / {rows}",
             "surface_blocks": f"Falling blocks: fluid surface and vorticity, SSPH / {rows}"}[which]
    surfaces = which.startswith("surface_")
    t0 = time.perf_counter()
    status = {"figure": which, "status": "placeholder", "reason": "",
              "readings": [r for *_, r in fams if r is not None]}

    def give_up(reason):
        placeholder(out_png, title.split(":")[0], reason)
        status.update(reason=reason, seconds=round(time.perf_counter() - t0, 2))
        outputs.atomic_write_json(out_json, status)
        return status

    if not cfg["enabled"]:
        return give_up("renders.enabled is false in the config")
    rows = resolve(panels_of(which, plan), results)
    with_frames = [p for row in rows for p in row if p.get("fluid")]
    if not with_frames:
        notes = sorted({p.get("note", "") for row in rows for p in row})
        return give_up("no run to draw has frames: " + "; ".join(n for n in notes if n))
    ok, reason = probe()
    if not ok:
        return give_up(reason)
    theme = _theme(theme)
    with tempfile.TemporaryDirectory(prefix="sph-render-") as tmp:
        job = {"rows": rows, "window": cfg["surface_window_size" if surfaces else "window_size"],
               "point_size": cfg["point_size"],
               "zoom": cfg["surface_zoom" if surfaces else "zoom"],
               # the surface figures' colour map is |∇×v|: speed_max is not its top
               "speed_max": None if surfaces else cfg["speed_max"], "view": cfg["view"],
               "theme": theme}
        job_path = Path(tmp) / "job.json"
        job_path.write_text(json.dumps(job))
        try:
            proc = subprocess.run([sys.executable, "-m", "sph.study.render", str(job_path), tmp],
                                  env=_env(), timeout=cfg["timeout"], capture_output=True,
                                  text=True)
        except subprocess.TimeoutExpired:
            return give_up(f"rendering took longer than renders.timeout = {cfg['timeout']:g} s")
        if proc.returncode != 0:
            return give_up("render failed: " + _describe_failure(proc.returncode, proc.stderr))
        done = json.loads((Path(tmp) / "done.json").read_text())
        compose(rows, tmp, out_png, title, done["clim"],
                theme["vorticity_cmap" if surfaces else "cmap"],
                cfg["surface_window_size" if surfaces else "window_size"],
                "vorticity |∇×v| (1/s), right column" if surfaces else "speed (m/s)")
    status.update(status="rendered", reason="", panels=len(with_frames),
                  missing=[p["title"] + ": " + p["note"] for row in rows for p in row
                           if p.get("note")],
                  clim=done["clim"], seconds=round(time.perf_counter() - t0, 2))
    outputs.atomic_write_json(out_json, status)
    return status


def _theme(path):
    import yaml
    theme = {"background": "white", "cmap": "viridis", "vorticity_cmap": "YlOrRd",
             "surface_color": [0.35, 0.6, 0.85], "surface_specular": 0.4, "surface_opacity": 0.6,
             "surface_solid_color": [0.45, 0.45, 0.5], "fluid_opacity": 1.0,
             "solid_color": [0.55, 0.55, 0.58], "solid_opacity": 1.0, "solid_point_size": 2.0,
             "lighting": True, "show_walls": False, "outline_color": [0.2, 0.2, 0.2],
             "outline_width": 1.5}
    if path and Path(path).is_file():
        theme.update(yaml.safe_load(Path(path).read_text()) or {})
    return theme


# --- the worker (runs in its own process: a VTK crash ends only it) ------------------------

def _speed(mesh):
    if "speed" in mesh.point_data:
        return np.asarray(mesh.point_data["speed"], dtype=float)
    for name in ("velocity", "v"):
        if name in mesh.point_data:
            return np.linalg.norm(np.asarray(mesh.point_data[name], dtype=float), axis=1)
    return np.zeros(mesh.n_points)


def _colour_values(mesh, mode):
    """What a panel's colour map spans: speed, or the vorticity magnitude; none for a
    surface panel (one colour)."""
    if mode == "surface":
        return np.zeros(0)
    if mode == "vorticity":
        return np.asarray(mesh.point_data["vorticity"], dtype=float) \
            if "vorticity" in mesh.point_data else np.zeros(mesh.n_points)
    return _speed(mesh)


def fluid_surface(points, spacing, cells_per_spacing=2, sigma=1.2, level=0.5):
    """The fluid's free surface: particles binned to a grid of spacing/cells_per_spacing,
    the volume fraction (1 in the bulk: one particle per spacing³) smoothed by a Gaussian of
    sigma cells, and its isosurface at `level`; a lone droplet (peak < level) leaves none.
    Returns a triangle mesh with normals, or None."""
    import pyvista as pv
    if len(points) == 0 or spacing <= 0:
        return None
    h = spacing / cells_per_spacing
    pad = 4 * h
    lo = points.min(axis=0) - pad
    dims = np.ceil((points.max(axis=0) + pad - lo) / h).astype(int) + 1
    ijk = np.rint((points - lo) / h).astype(np.int64)                   # the nearest node
    flat = ijk[:, 0] + dims[0] * (ijk[:, 1] + dims[1] * ijk[:, 2])       # x fastest (VTK order)
    count = np.bincount(flat, minlength=int(np.prod(dims))).astype(np.float32)
    grid = pv.ImageData(dimensions=tuple(int(d) for d in dims), spacing=(h, h, h),
                        origin=tuple(lo))
    grid.point_data["fraction"] = count * float(cells_per_spacing ** 3)
    smooth = grid.gaussian_smooth(radius_factor=2.5, std_dev=sigma, scalars="fraction")
    surf = smooth.contour([level], scalars="fraction")
    if surf.n_points == 0:
        return None
    return surf.compute_normals(auto_orient_normals=False, consistent_normals=True,
                                split_vertices=False)


def _worker(job_path, out_dir):
    import pyvista as pv
    job = json.loads(Path(job_path).read_text())
    theme = job["theme"]
    panels = [(i, j, p) for i, row in enumerate(job["rows"]) for j, p in enumerate(row)
              if p.get("fluid")]
    meshes, lo, hi, speeds = {}, np.full(3, np.inf), np.full(3, -np.inf), []
    top = -np.inf          # the highest fluid (99.5th percentile) or object of any panel
    for i, j, p in panels:
        fluid = pv.read(p["fluid"])
        solids = pv.read(p["solids"]) if p.get("solids") and Path(p["solids"]).is_file() else None
        frame = []   # what fixes the camera: the walls (tank, channel) if any, else the fluid
        walls = False
        if solids is not None and "body" in solids.point_data and p.get("wall_bodies"):
            wall = np.isin(np.asarray(solids.point_data["body"]).astype(int), p["wall_bodies"])
            frame.append(np.asarray(solids.points)[wall])
            walls = bool(wall.any())
            if not theme.get("show_walls"):
                solids = pv.PolyData(np.asarray(solids.points)[~wall]) if (~wall).any() else None
        if solids is not None and solids.n_points:
            frame.append(np.asarray(solids.points))
            top = max(top, float(np.asarray(solids.points)[:, 1].max()))
        if fluid.n_points:
            # robust to the few particles a diverging run flings away
            pts = np.percentile(np.asarray(fluid.points), [0.5, 99.5], axis=0)
            top = max(top, float(pts[1, 1]))
            if not walls:
                frame.append(pts)
        meshes[(i, j)] = (fluid, solids, walls)
        for pts in frame:
            if len(pts):
                lo, hi = np.minimum(lo, pts.min(axis=0)), np.maximum(hi, pts.max(axis=0))
        speeds.append(_colour_values(fluid, p.get("mode")))
    walled = any(w for _, _, w in meshes.values())
    if walled and np.isfinite(top):
        # a tall tank (the blocks' lid at 12 m) is cut above what moves in it: the walls'
        # edges up to the highest fluid or object, plus a tenth of the tank's width
        hi[1] = min(hi[1], top + 0.1 * float(max(hi[0] - lo[0], hi[2] - lo[2])))
    outline = pv.Box(bounds=(lo[0], hi[0], lo[1], hi[1], lo[2], hi[2])).outline() \
        if walled else None
    allv = np.concatenate(speeds) if speeds else np.zeros(1)
    vmax = job["speed_max"] or (float(np.percentile(allv, 99)) if allv.size else 1.0)
    vmax = vmax if vmax and math.isfinite(vmax) and vmax > 0 else 1.0
    clim = [0.0, vmax]
    center = 0.5 * (lo + hi)
    bounds = [float(lo[0]), float(hi[0]), float(lo[1]), float(hi[1]), float(lo[2]), float(hi[2])]
    diag = float(np.linalg.norm(hi - lo)) or 1.0
    view = np.asarray(job["view"], dtype=float)
    view /= np.linalg.norm(view) or 1.0
    w, h = job["window"]
    pl = pv.Plotter(off_screen=True, window_size=(w, h))   # one GL context for every panel
    for i, j, p in panels:
        fluid, solids, _ = meshes[(i, j)]
        fluid.point_data["speed"] = _speed(fluid)
        pl.clear_actors()
        pl.set_background(theme["background"])
        mode = p.get("mode")
        if fluid.n_points and mode == "surface":
            surf = fluid_surface(np.asarray(fluid.points, dtype=float), p.get("spacing", 0.0))
            if surf is not None:       # see-through, so that the solids inside show
                pl.add_mesh(surf, color=theme["surface_color"], smooth_shading=True,
                            specular=theme["surface_specular"], specular_power=20,
                            opacity=theme["surface_opacity"], show_scalar_bar=False)
        elif fluid.n_points:
            scalars = "vorticity" if mode == "vorticity" else "speed"
            if scalars not in fluid.point_data:
                fluid.point_data[scalars] = _colour_values(fluid, mode)
            pl.add_mesh(fluid, scalars=scalars, clim=clim,
                        cmap=theme["vorticity_cmap" if mode == "vorticity" else "cmap"],
                        render_points_as_spheres=True, point_size=job["point_size"],
                        opacity=theme["fluid_opacity"], show_scalar_bar=False,
                        lighting=theme["lighting"])
        if solids is not None and solids.n_points:
            surface = solids.n_cells > 0 and solids.n_cells != solids.n_verts
            pl.add_mesh(solids, color=theme["surface_solid_color" if mode in ("surface",
                                                                              "vorticity")
                                            else "solid_color"],
                        opacity=theme["solid_opacity"],
                        render_points_as_spheres=not surface,
                        point_size=theme["solid_point_size"],
                        style="surface" if surface else "points", show_scalar_bar=False)
        if outline is not None:
            pl.add_mesh(outline, color=theme["outline_color"], line_width=theme["outline_width"])
        # the same camera in every panel: along `view`, fitted to the union of all panels
        pl.camera.focal_point = tuple(center)
        pl.camera.position = tuple(center + diag * view)
        pl.camera.up = (0.0, 1.0, 0.0)
        pl.reset_camera(bounds=bounds)
        pl.camera.zoom(job["zoom"])
        pl.render()
        pl.screenshot(str(Path(out_dir) / f"panel_{i}_{j}.png"))
    pl.close()
    (Path(out_dir) / "done.json").write_text(json.dumps({"clim": clim, "panels": len(panels)}))


if __name__ == "__main__":
    _worker(sys.argv[1], sys.argv[2])
