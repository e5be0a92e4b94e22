#!/usr/bin/env python
"""Time-to-solution against the C++ reference (SPlisHSPlasH), side by side, runs alternated.

Both codes run the benchmark dam break (a 1 m water cube released in a closed 4 m × 3 m ×
1.5 m tank) from the same scene table: the reference's scene JSON is written here from
config/scenes/dam_break.yaml at each scale (particle radius, tank, fluid block, ρ0, g, ν, CFL
factor, step cap, DFSPH tolerances and iteration bounds), so neither code gets a setting the
other lacks. Per scale and thread count, `--repeats` rounds run every variant (below) back to
back, each as a fresh process reaped with os.wait4 (its own peak resident set; forked by a
bare interpreter, dam_break.LAUNCHER, so that it does not start at this script's size).

    python benchmarks/reference.py --reference /path/to/SPHSimulator
    python benchmarks/reference.py --reference BIN --scales benchmark_20k,benchmark,benchmark_300k
    python benchmarks/reference.py --reference BIN --reference-boundary particles --chebyshev-rho 0
    python benchmarks/reference.py                 # no binary: says so and exits 0

Each repeat runs every variant once, the order rotated by one per repeat: the reference with
each `--reference-boundary` mode (`particles`: Akinci et al. 2012's boundary particles, as
ours; `volume_maps`: Bender et al. 2019's volume maps, the reference's default, with no
boundary particles at all) and ours with each `--chebyshev-rho` (the scene default, and 0:
plain relaxed Jacobi like the reference's), so a reader sees what the solver acceleration
contributes.

Figures per run: loop seconds (ours: run.json's stepping loop; the reference: its `SimStep`
time sum, the same span), steps, mean density and divergence iterations, fluid particles,
fluid-particle-steps/s, peak memory (interpreter or process included). Time-to-solution
ratio = reference loop s / our loop s for the same simulated time, per pair and as the median.

The two density-error measures are the same quantity: the mean over fluid particles of
max(−r_i, 0), r_i = (1 − ρ*_i/ρ0) − (A κ)_i the Jacobi residual before the iteration's update,
stopped when it is ≤ the tolerance (ours: `density_tolerance`, a fraction; the reference:
`maxError` in percent of ρ0); the divergence solve likewise per Δt (ours:
`divergence_tolerance`/Δt; the reference: `maxErrorV`/h in percent). Both means run over every
fluid particle. The divergence solves differ in two details (SPlisHSPlasH 2.16,
TimeStepDFSPH.cpp). Ours clamps the source Dρ/Dt at ≥ 0 (unless tension is allowed) and gives a
particle with fewer than 20 neighbours (fluid and wall) a zero source, in every iteration
(`divergence_source`). The reference clamps only the copy that decides the warm start (a
particle not compressing starts at κ = 0); its iterations use the unclamped source, and a
particle with fewer than 20 neighbours still has its κ updated, only its residual is left out
of the error mean. Both clamp κ at ≥ 0 after each update. The difference is small: a scratch
variant of ours doing as the reference (not kept) took 248 steps against 253 on the benchmark
dam break (97k, 0.5 s), 3.60 / 1.78 mean density / divergence iterations against 3.39 / 1.91,
and ended at E_kin 1366 J against 1358 J (+0.6 %), the same peak 1539 J.

Writes OUT/reference.csv (one row per run) and OUT/reference.md (every repeat, the medians,
the ratios), OUT = benchmarks/results by default; the runs' directories under
OUT/reference_runs/.
"""
import argparse
import csv
import io
import json
import os
import re
import shutil
import statistics
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent))

import dam_break as ours  # noqa: E402  (the same child runner and our own measurement)
from sph.outputs import atomic_write_text, results_header  # noqa: E402
from sph.scenes.loader import load_scene  # noqa: E402
from sph.scenes.schema import SOLVER  # noqa: E402

# SPlisHSPlasH's fluid particle volume, 0.8 (2r)³: its blocks start 20 % under-dense
REFERENCE_VOLUME_FACTOR = 0.8
WARM_UP_SECONDS = 0.01   # simulated s of the reference's warm-up run (its wall sampling)
# the reference's boundary handling (Simulation::BoundaryHandlingMethods in 2.16)
BOUNDARY_METHODS = {"particles": 0, "volume_maps": 2}

REFERENCE_TIMERS = ("neighborhood_search", "precomputeValues", "pressureSolve", "divergenceSolve",
                    "computeNonPressureForces", "computeDFSPHFactor")
# The step's parts, matched: (name, column, our phases (run.json), the reference's timers). The
# reference computes its per-pair kernel values after the search (precomputeValues); ours are
# written with the lists, so both go in the first part. The rest: the loop less the parts.
PARTS = [
    ("neighbour lists and pair values", "neighbours", ("neighbors",),
     ("neighborhood_search", "precomputeValues")),
    ("density solve", "density_solve", ("density_solve",), ("pressureSolve",)),
    ("divergence solve", "divergence_solve", ("divergence_solve",), ("divergenceSolve",)),
    ("densities and DFSPH factors", "factors", ("density", "factors"), ("computeDFSPHFactor",)),
    ("non-pressure forces", "forces", ("gravity", "turbulence", "viscosity"),
     ("computeNonPressureForces",)),
]

COLUMNS = ["code", "variant", "scale", "threads", "repeat", "status", "chebyshev_rho",
           "boundary", "n_fluid",
           "n_boundary", "end_time",
           "steps", "mean_density_iterations", "mean_divergence_iterations", "loop_seconds",
           "fluid_particle_steps_per_second", "peak_memory_mb", "child_wall_seconds",
           "load_before", "load_after"] + \
          [f"part_seconds_{c}" for _, c, _, _ in PARTS] + ["part_seconds_rest"] + \
          [f"reference_ms_{n}" for n in REFERENCE_TIMERS]

# the unit cube [-0.5, 0.5]³, outward-facing triangles; scaled and moved onto the tank
UNIT_BOX_OBJ = """# unit cube, written by benchmarks/reference.py
v -0.5 -0.5 0.5
v 0.5 -0.5 0.5
v -0.5 0.5 0.5
v 0.5 0.5 0.5
v -0.5 0.5 -0.5
v 0.5 0.5 -0.5
v -0.5 -0.5 -0.5
v 0.5 -0.5 -0.5
f 1 2 3
f 3 2 4
f 3 4 5
f 5 4 6
f 5 6 7
f 7 6 8
f 7 8 1
f 1 8 2
f 2 8 4
f 4 8 6
f 7 1 5
f 5 1 3
"""


def reference_scene(scale, box_obj, end_time=None, boundary="particles"):
    """The reference's scene JSON for our dam_break table at `scale` (same settings), its
    walls handled by `boundary` (a BOUNDARY_METHODS key)."""
    sc = load_scene("dam_break", [("scale", scale)] + ([("end_time", end_time)] if end_time else []))
    if sc["fluid_volume_factor"] != REFERENCE_VOLUME_FACTOR:
        # the reference's particles hold 0.8 d³: a start at another volume is another scene
        raise SystemExit(f"reference.py: scale {scale!r} has fluid_volume_factor "
                         f"{sc['fluid_volume_factor']:g}; the reference fills its blocks at "
                         f"{REFERENCE_VOLUME_FACTOR:g} (use a benchmark scale)")
    walls = [b for b in sc["boundaries"] if b["type"] == "box_walls"]
    blocks = [b for b in sc["fluid_blocks"] if b["type"] == "box"]
    if len(walls) != 1 or len(sc["boundaries"]) != 1 or len(blocks) != 1 or len(sc["fluid_blocks"]) != 1:
        raise SystemExit("reference.py: expects one box_walls tank and one box fluid block")
    lo, hi = walls[0]["min"], walls[0]["max"]
    s = sc["solver"]
    cfg = {
        "particleRadius": sc["particle_radius"],
        "simulationMethod": 4,                                   # DFSPH
        "gravitation": list(sc["gravity"]),
        "timeStepSize": sc["max_time_step"],
        "cflMethod": 1,
        "cflFactor": sc["cfl_factor"],
        "cflMaxTimeStepSize": sc["max_time_step"],
        "boundaryHandlingMethod": BOUNDARY_METHODS[boundary],    # 0 Akinci, 2 volume maps
        "stopAt": sc["end_time"],
        "enablePartioExport": False,
        "enableVTKExport": False,
        "DFSPH": {
            "minIterations": s["density_min_iterations"],
            "maxIterations": s["density_max_iterations"],
            "maxError": 100.0 * s["density_tolerance"],          # percent of ρ0
            "maxIterationsV": s["divergence_max_iterations"],
            "maxErrorV": 100.0 * s["divergence_tolerance"],      # percent of ρ0 per Δt
            "enableDivergenceSolver": True,
        },
    }
    return {
        "Configuration": cfg,
        "Materials": [{"id": "Fluid", "density0": sc["density0"], "viscosityMethod": 1,
                       "Standard viscosity": {"viscosity": sc["viscosity"]}}],
        "RigidBodies": [{"geometryFile": str(box_obj),
                         "translation": [(a + b) / 2 for a, b in zip(lo, hi)],
                         "rotationAxis": [1, 0, 0], "rotationAngle": 0,
                         "scale": [b - a for a, b in zip(lo, hi)],
                         "isDynamic": False, "isWall": True, "mapInvert": True,
                         "mapThickness": 0.0, "mapResolution": [40, 30, 15]}],
        "FluidBlocks": [{"denseMode": 0, "start": list(blocks[0]["min"]),
                         "end": list(blocks[0]["max"]), "translation": [0, 0, 0],
                         "scale": [1, 1, 1]}],
    }, sc


_NUM = r"([-+0-9.eE]+)"


def parse_reference_log(text):
    """Figures from the reference's exit statistics (Timing/Counting sums and averages)."""
    def last(pattern):
        m = re.findall(pattern, text)
        return float(m[-1]) if m else None
    step_sum = last(r"Time sum: SimStep: " + _NUM + " ms")
    step_avg = last(r"Average time: SimStep: " + _NUM + " ms")
    out = {
        "loop_seconds": step_sum / 1000.0 if step_sum is not None else None,
        "steps": int(round(step_sum / step_avg)) if step_sum and step_avg else None,
        "mean_density_iterations": last(r"Average number: DFSPH - iterations: " + _NUM),
        "mean_divergence_iterations": last(r"Average number: DFSPH - iterationsV: " + _NUM),
        "n_fluid": last(r"Number of fluid particles: " + _NUM),
        "n_boundary": last(r"Number of boundary particles: " + _NUM),
        "phase_ms": {name: last(r"Time sum: " + re.escape(name) + ": " + _NUM + " ms")
                     for name in REFERENCE_TIMERS},
    }
    for key in ("n_fluid", "n_boundary"):
        if out[key] is not None:
            out[key] = int(out[key])
    return out


def variant_label(code, value):
    """The table's name of a run variant: ours at a Chebyshev ρ, the reference by boundary."""
    if code == "ours":
        return "ours, plain Jacobi" if value == 0 else f"ours, Chebyshev ρ {value:g}"
    return "reference, " + value.replace("_", " ")


def run_reference(binary, scene_json, threads, out, end_time, boundary="particles"):
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    argv = [str(binary), "--no-gui", "--no-initial-pause", "--stopAt", str(end_time),
            "--output-dir", str(out), str(scene_json)]
    env_threads = os.environ.get("OMP_NUM_THREADS")
    os.environ["OMP_NUM_THREADS"] = str(threads)
    try:
        load_before = ours.loadavg()
        rc, mem, wall, _ = ours.run_child(argv, out / "log.txt")
        load_after = ours.loadavg()
    finally:
        if env_threads is None:
            os.environ.pop("OMP_NUM_THREADS", None)
        else:
            os.environ["OMP_NUM_THREADS"] = env_threads
    row = {"code": "SPlisHSPlasH", "variant": variant_label("ref", boundary),
           "boundary": boundary, "threads": threads, "peak_memory_mb": mem,
           "child_wall_seconds": wall, "load_before": load_before, "load_after": load_after,
           "end_time": end_time}
    figures = parse_reference_log((out / "log.txt").read_text(errors="replace"))
    if rc != 0 or figures["loop_seconds"] is None:
        row["status"] = f"failed (exit {rc})"
        return row
    row.update(status="finished", **{k: v for k, v in figures.items() if k != "phase_ms"})
    row.update({f"reference_ms_{k}": v for k, v in figures["phase_ms"].items()})
    add_parts(row, lambda name: (figures["phase_ms"].get(name) or 0.0) / 1000.0, 3)
    if figures["n_fluid"] and figures["steps"]:
        row["fluid_particle_steps_per_second"] = figures["n_fluid"] * figures["steps"] / row["loop_seconds"]
    return row


def add_parts(row, seconds, which):
    """row[part_seconds_*]: each part of the step, summed over its timers (seconds(name));
    which: 2 (our phases) or 3 (the reference's timers) in PARTS."""
    total = 0.0
    for part in PARTS:
        v = sum(seconds(name) for name in part[which])
        row[f"part_seconds_{part[1]}"] = v
        total += v
    row["part_seconds_rest"] = row["loop_seconds"] - total


def run_ours(scale, threads, end_time, runs_dir, chebyshev_rho):
    extra = [f"solver.chebyshev_rho={chebyshev_rho}"]
    row = ours.measure(scale, "none", threads, end_time, runs_dir, extra)
    row["code"] = "this project"
    row["variant"] = variant_label("ours", chebyshev_rho)
    row["chebyshev_rho"] = chebyshev_rho
    row["end_time"] = end_time
    if row.get("loop_seconds"):
        add_parts(row, lambda name: row[f"seconds_{name}"], 2)
    return row


def fmt(v, spec):
    return "–" if v is None or v == "" else format(v, spec)


def _median(rows, key):
    return statistics.median(r[key] for r in rows)


def report(rows, scales, threads, header, chebyshev_rhos, boundaries):
    ours_v = [variant_label("ours", c) for c in chebyshev_rhos]
    ref_v = [variant_label("ref", b) for b in boundaries]
    lines = header + [
             "Pressure solves: the reference's plain relaxed Jacobi; ours "
             + ", ".join(f"`solver.chebyshev_rho` = {c:g}" for c in chebyshev_rhos)
             + " (0: plain relaxed Jacobi, weight ½). The reference's walls: "
             + ", ".join(b.replace("_", " ") for b in boundaries)
             + " (particles: Akinci et al. 2012, as ours; volume maps: Bender et al. 2019, "
               "its default, no boundary particles).  ",
             "Loop s: the stepping loop only (ours: run.json; the reference: its SimStep time sum). "
             "Ratio: reference loop s / our loop s for the same simulated time (> 1: we are faster), "
             "per repeat (the variants of a repeat run back to back, their order rotated by one "
             "each repeat). Both solvers stop at the same mean density error, max(−residual, 0) "
             "averaged over the fluid (the module docstring gives both definitions).", "",
             "| scale | threads | repeat | variant | boundary particles | steps | iters dens / div | "
             "loop s | M FPS/s | peak MB | load |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        it = (f"{r['mean_density_iterations']:.2f} / {r['mean_divergence_iterations']:.2f}"
              if r.get("mean_density_iterations") is not None else r.get("status", ""))
        fps = r.get("fluid_particle_steps_per_second")
        nb = r.get("n_boundary")
        lines.append(f"| {r['scale']} | {r['threads']} | {r['repeat']} | {r['variant']} | "
                     f"{fmt(nb, ',d') if nb is not None else '–'} | "
                     f"{fmt(r.get('steps'), 'd')} | {it} | {fmt(r.get('loop_seconds'), '.1f')} | "
                     f"{fmt(fps / 1e6 if fps else None, '.3f')} | {fmt(r.get('peak_memory_mb'), '.0f')} | "
                     f"{r.get('load_before', '')} → {r.get('load_after', '')} |")
    lines += ["", "## Medians and ratios", "",
              "| scale | threads | ours | reference | ours loop s | reference loop s | "
              "time-to-solution ratios (per repeat) | median ratio | memory ours / reference |",
              "|---|---|---|---|---|---|---|---|---|"]
    for s in scales:
        for t in threads:
            sel = [r for r in rows if r["scale"] == s and r["threads"] == t and r.get("loop_seconds")]
            for ov in ours_v:
                for rv in ref_v:
                    a = {r["repeat"]: r for r in sel if r["variant"] == ov}
                    b = {r["repeat"]: r for r in sel if r["variant"] == rv}
                    pairs = sorted(set(a) & set(b))
                    if not pairs:
                        continue
                    A, B = [a[k] for k in pairs], [b[k] for k in pairs]
                    ratios = [y["loop_seconds"] / x["loop_seconds"] for x, y in zip(A, B)]
                    mem = _median(A, "peak_memory_mb") / _median(B, "peak_memory_mb")
                    lines.append(f"| {s} | {t} | {ov} | {rv} | {_median(A, 'loop_seconds'):.1f} | "
                                 f"{_median(B, 'loop_seconds'):.1f} | "
                                 f"{', '.join(f'{x:.2f}' for x in ratios)} | "
                                 f"{statistics.median(ratios):.2f} | {mem:.2f} |")
    lines += ["", "## Where the time goes", "",
              f"Seconds per part of the step, the median over the repeats, {ours_v[0]} / each "
              "reference variant (ratio: reference / ours). Ours from run.json's phases, the "
              "reference's from its exit timers: "
              + "; ".join(f"{name}: {' + '.join(ph)} / {' + '.join(tm)}"
                          for name, _, ph, tm in PARTS) + "; the rest: the loop less these.", "",
              "| scale | threads | reference | part | ours s | reference s | ratio |",
              "|---|---|---|---|---|---|---|"]
    for s in scales:
        for t in threads:
            sel = [r for r in rows if r["scale"] == s and r["threads"] == t
                   and r.get("part_seconds_rest") is not None]
            a = {r["repeat"]: r for r in sel if r["variant"] == ours_v[0]}
            for rv in ref_v:
                b = {r["repeat"]: r for r in sel if r["variant"] == rv}
                pairs = sorted(set(a) & set(b))
                if not pairs:
                    continue
                for name, col in [(p[0], p[1]) for p in PARTS] + [("rest of the step", "rest")]:
                    x = _median([a[k] for k in pairs], f"part_seconds_{col}")
                    y = _median([b[k] for k in pairs], f"part_seconds_{col}")
                    lines.append(f"| {s} | {t} | {rv} | {name} | {x:.2f} | {y:.2f} | "
                                 f"{fmt(y / x if x > 0 else None, '.2f')} |")
    return "\n".join(lines) + "\n"


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--reference", default=None,
                    help="path to the reference's SPHSimulator binary (headless build)")
    ap.add_argument("--scales", default="benchmark", help="comma list of dam_break presets")
    ap.add_argument("--threads", default="1,2", help="comma list of thread counts")
    ap.add_argument("--repeats", type=int, default=3, help="pairs per scale and thread count")
    ap.add_argument("--end-time", type=float, default=None, help="simulated s (default: the preset's)")
    ap.add_argument("--out", default=str(HERE / "results"), help="output directory")
    ap.add_argument("--chebyshev-rho", default=None,
                    help="comma list of our solves' Chebyshev ρ (solver.chebyshev_rho; "
                         "default: the scene schema's default and 0, plain Jacobi like the "
                         "reference's)")
    ap.add_argument("--reference-boundary", default="particles,volume_maps",
                    help="comma list of the reference's wall handling: particles (Akinci "
                         "2012, as ours), volume_maps (Bender 2019, its default)")
    a = ap.parse_args(argv)
    binary = Path(a.reference) if a.reference else None
    if binary is None or not binary.is_file() or not os.access(binary, os.X_OK):
        what = "no --reference given" if binary is None else f"{binary} is not an executable file"
        print(f"reference.py: skipped ({what}). Build SPlisHSPlasH 2.16's headless SPHSimulator "
              "(version 2.16, commit c5a063d, built headless: benchmarks/README.md) and pass its path with --reference.")
        return 0
    if a.repeats < 1:
        ap.error("--repeats must be ≥ 1")
    try:
        rhos = ([SOLVER["chebyshev_rho"].default, 0.0] if a.chebyshev_rho is None
                else ours.parse_list(a.chebyshev_rho, float))
    except ValueError:
        ap.error(f"--chebyshev-rho: expected a comma list of numbers, got {a.chebyshev_rho!r}")
    if not rhos or not all(0.0 <= c < 1.0 for c in rhos):
        ap.error("--chebyshev-rho: each value must be in [0, 1)")
    boundaries = ours.parse_list(a.reference_boundary)
    unknown = [b for b in boundaries if b not in BOUNDARY_METHODS]
    if not boundaries or unknown:
        ap.error(f"--reference-boundary: unknown {', '.join(unknown) or '(empty)'}; allowed: "
                 + ", ".join(BOUNDARY_METHODS))
    scales = ours.parse_list(a.scales)
    threads = ours.parse_list(a.threads, int)
    out = Path(a.out).resolve()           # the reference opens its scene by absolute path
    runs_dir = out / "reference_runs"
    runs_dir.mkdir(parents=True, exist_ok=True)
    box_obj = runs_dir / "unit_box.obj"
    atomic_write_text(box_obj, UNIT_BOX_OBJ)
    header = results_header("Time-to-solution against SPlisHSPlasH", [__file__] + argv)

    ours.warm_up("none", runs_dir)
    scenes = {}
    for s in scales:
        for b in boundaries:
            scene, table = reference_scene(s, box_obj.resolve(), a.end_time, b)
            scenes[s, b] = (runs_dir / f"scene_{s}_{b}.json", table["end_time"])
            atomic_write_text(scenes[s, b][0], json.dumps(scene, indent=2))
            # the reference samples its walls (or builds their volume map) once per radius,
            # cached: keep that out of the timings. The scene's stopAt overrides --stopAt
            # (SimulatorBase reads the scene after the command line), so the warm-up's short
            # end time goes into a scene of its own.
            warm, _ = reference_scene(s, box_obj.resolve(), WARM_UP_SECONDS, b)
            warm_json = runs_dir / f"scene_{s}_{b}_warmup.json"
            atomic_write_text(warm_json, json.dumps(warm, indent=2))
            run_reference(binary, warm_json, max(threads), runs_dir / f"warmup_{s}_{b}",
                          WARM_UP_SECONDS, b)

    variants = [("ref", b) for b in boundaries] + [("ours", c) for c in rhos]
    rows = []
    for s in scales:
        for t in threads:
            for k in range(a.repeats):
                for code, value in variants[k % len(variants):] + variants[:k % len(variants)]:
                    label = variant_label(code, value)
                    print(f"{s} threads={t} repeat {k}: {label} ...", flush=True)
                    if code == "ref":
                        path, end_time = scenes[s, value]
                        row = run_reference(binary, path, t,
                                            runs_dir / f"ref_{s}_{value}_t{t}_r{k}", end_time, value)
                    else:
                        end_time = scenes[s, boundaries[0]][1]
                        row = run_ours(s, t, end_time, runs_dir / f"ours_rho{value:g}_r{k}", value)
                    row.update(scale=s, threads=t, repeat=k)
                    rows.append(row)
                    print(f"  {row.get('status')}: loop {fmt(row.get('loop_seconds'), '.1f')} s, "
                          f"{fmt(row.get('steps'), 'd')} steps, peak {row['peak_memory_mb']:.0f} MB",
                          flush=True)

    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=COLUMNS, extrasaction="ignore", lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    atomic_write_text(out / "reference.csv", buf.getvalue())
    md = report(rows, scales, threads, header, rhos, boundaries)
    atomic_write_text(out / "reference.md", md)
    print(md)
    print(f"wrote {out / 'reference.csv'} and {out / 'reference.md'}")
    return 0 if all(r.get("loop_seconds") for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
