#!/usr/bin/env python
"""What a coarser sampling of the solids buys and costs (scene key `boundary_spacing`).

For each spacing s (in particle radii r; 1 is the default, 2 the fluid's spacing d):
- cost: the benchmark dam break (97k fluid particles, 0.5 s) and the falling blocks (the
  blocks enter the water at 0.55 s and reach the floor at 0.85 s; 1 s), each in a fresh child
  process: boundary particles, steps, loop seconds, fluid-particle-steps per second, peak
  resident memory (os.wait4, that child alone);
- accuracy: the hydrostatic column over 3 s (the floor pressure and the pressure gradient,
  mean pressure over the last second, against ρ0·g·H and ρ0·g; the residual top speed over
  √(gH)), the thin tank's start (E_kin/E_pot at 5 ms, the largest rise of E_kin + E_pot, fluid
  particles outside the tank over 0.2 s), the dam break's kinetic energy (its peak and at
  0.5 s) and the fluid particles inside a falling block at 1 s (the blocks' shells leak).

The children are forked by a bare interpreter (dam_break.LAUNCHER): Linux starts a new
process's ru_maxrss at the size of the process that forked it, so a child of this script
after its in-process runs (~330 MB) would read at least that.

Writes OUT/boundary_spacing.md and .csv (OUT = benchmarks/results).

    python benchmarks/boundary_spacing.py                      # s = 1, 1.5, 2; 2 threads
    python benchmarks/boundary_spacing.py --spacings 1,2 --threads 1
"""
import argparse
import csv
import io
import json
import math
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from dam_break import run_child  # noqa: E402
from sph import diagnostics  # noqa: E402
from sph.outputs import atomic_write_text, results_header  # noqa: E402
from sph.runner import run  # noqa: E402
from sph.scenes import load_scene  # noqa: E402
from sph.simulate import Simulation  # noqa: E402

COST_RUNS = {   # label: (scene, --set overrides)
    "dam break 97k, 0.5 s": ("dam_break", ["scale=benchmark"]),
    "falling blocks (paper scale), 1 s": ("falling_blocks", ["scale=paper", "end_time=1.0",
                                                             "frames.fps=1"]),
}


def inside_blocks(run_dir, scene):
    """Fluid particles strictly inside a falling block (by more than r) in the last frame."""
    from sph.boundary.motion import fall_drop
    from sph.simulate import WALL_GAP
    from sph.study.collect import frame_list, read_points
    t, fluid, _ = frame_list(run_dir)[-1]
    x, _ = read_points(fluid)
    r = scene["particle_radius"]
    n = 0
    for b in scene["boundaries"]:
        if b.get("motion") != "fall":
            continue
        dy, _ = fall_drop(b, t, -scene["gravity"][1], 2 * WALL_GAP * 2 * r)   # gap as simulate
        lo = np.array(b["min"]) - [0, dy, 0] + r
        hi = np.array(b["max"]) - [0, dy, 0] - r
        n += int(np.all((x > lo) & (x < hi), axis=1).sum())
    return t, n


def cost(spacing, threads, runs_dir, repeat):
    rows = []
    for label, (name, sets) in COST_RUNS.items():
        out = runs_dir / f"{name}_s{spacing:g}_t{threads}_{repeat}"
        shutil.rmtree(out, ignore_errors=True)
        out.mkdir(parents=True)
        argv = [sys.executable, "-m", "sph", "run", name, "--out", str(out / "run"),
                "--threads", str(threads), "--quiet", "--set", f"boundary_spacing={spacing}"]
        for s in sets:
            argv += ["--set", s]
        rc, mem, wall, _ = run_child(argv, out / "log.txt")
        run_json = out / "run" / "run.json"
        if rc != 0 or not run_json.is_file():
            print((out / "log.txt").read_text(errors="replace")[-2000:], file=sys.stderr)
            rows.append({"run": label, "spacing": spacing, "status": f"failed (exit {rc})"})
            continue
        d = json.loads(run_json.read_text())
        e = pd.read_csv(out / "run" / "energy.csv")
        row = {"run": label, "spacing": spacing, "repeat": repeat, "threads": threads,
               "status": d["status"],
               "n_fluid": d["n_fluid"], "n_boundary": d["n_boundary"], "steps": d["steps"],
               "loop_seconds": d["loop_seconds"], "setup_seconds": d["setup_seconds"],
               "fps_million": d["fluid_particle_steps_per_second"] / 1e6,
               "peak_memory_mb": mem, "child_wall_seconds": wall,
               "ekin_peak_j": float(e.kinetic_energy.max()),
               "ekin_end_j": float(e.kinetic_energy.iloc[-1])}
        if name == "falling_blocks":
            cfg = d["config"]
            row["frame_time"], row["fluid_in_blocks"] = inside_blocks(out / "run", cfg)
        rows.append(row)
        print(f"  {label}, s = {spacing:g} r: {row['n_boundary']:,} boundary, {row['steps']} "
              f"steps, loop {row['loop_seconds']:.1f} s, peak {mem:.0f} MB", flush=True)
    return rows


def hydrostatic(spacing):
    from sph.study.collect import frame_list, read_points
    scene = load_scene("hydrostatic", [("end_time", 3.0), ("frames.fps", 1.0),
                                       ("boundary_spacing", spacing)])
    with tempfile.TemporaryDirectory() as d:
        rows, _, summary, sim = run(scene, frame_dir=d)
        st, walls = sim.st, scene["boundaries"][0]
        _, fluid, _ = frame_list(d)[-1]
        x, arrays = read_points(fluid)
    p_floor, slope, H = diagnostics.hydrostatic_fit(x.astype(float),
                                                    arrays["pressure_mean"].astype(float),
                                                    walls["min"], walls["max"], st.radius,
                                                    st.support)
    g = 9.81
    return {"status": summary["status"], "n_boundary": len(st.xb),
            "floor_pressure_error": p_floor / (st.density0 * g * H) - 1,
            "gradient_error": -slope / (st.density0 * g) - 1,
            "residual_speed": rows[-1]["max_speed"] / math.sqrt(g * H)}


def thin_tank(spacing):
    scene = load_scene("thin_tank", [("boundary_spacing", spacing)])
    tank = scene["boundaries"][0]
    return diagnostics.collapse_start(Simulation(scene), tank["min"], tank["max"],
                                      scene["end_time"])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--spacings", default="1,1.5,2", help="comma list, in particle radii r")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=2,
                    help="rounds of every spacing's runs, alternated (the table: the fastest)")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results"))
    a = ap.parse_args(argv)
    spacings = [float(s) for s in a.spacings.split(",")]
    out = Path(a.out).resolve()
    runs_dir = out / "boundary_spacing_runs"
    runs_dir.mkdir(parents=True, exist_ok=True)
    header = results_header("Boundary spacing: cost and accuracy",
                            [__file__] + (argv if argv is not None else sys.argv[1:]))
    # one tiny run per scene first: the timed children find Numba's cache filled
    for name in ("dam_break", "falling_blocks"):
        run_child([sys.executable, "-m", "sph", "run", name, "--out", str(runs_dir / "warm"),
                   "--quiet", "--set", "scale=ci", "--set", "end_time=0.02"],
                  runs_dir / "warm.log")
    costs, accuracy = [], []
    for k in range(a.repeats):
        for s in spacings:
            print(f"boundary_spacing {s:g}, round {k + 1}:", flush=True)
            costs += cost(s, a.threads, runs_dir, k)
    for s in spacings:
        acc = {"spacing": s, **{f"hydrostatic_{k}": v for k, v in hydrostatic(s).items()},
               **{f"thin_tank_{k}": v for k, v in thin_tank(s).items()}}
        accuracy.append(acc)
        print(f"  hydrostatic floor {acc['hydrostatic_floor_pressure_error']:+.4f}, gradient "
              f"{acc['hydrostatic_gradient_error']:+.4f}, residual speed "
              f"{acc['hydrostatic_residual_speed']:.4f} √(gH); thin tank start "
              f"{acc['thin_tank_start_ratio']:.5f}, outside {acc['thin_tank_outside']}",
              flush=True)

    buf = io.StringIO()
    keys = sorted({k for r in costs for k in r}, key=lambda k: list(costs[0]).index(k)
                  if k in costs[0] else 99)
    w = csv.DictWriter(buf, fieldnames=keys, lineterminator="\n")
    w.writeheader()
    for r in costs:
        w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    atomic_write_text(out / "boundary_spacing.csv", buf.getvalue())

    best = {}                              # (run, spacing) -> its fastest completed repeat
    for r in costs:
        key = (r["run"], r["spacing"])
        if "loop_seconds" in r and (key not in best
                                    or r["loop_seconds"] < best[key]["loop_seconds"]):
            best[key] = r
    base = {run: r for (run, s), r in best.items() if s == spacings[0]}
    md = header + [
        f"Threads {a.threads}. Each cost row is the fastest of {a.repeats} fresh `python -m sph "
        "run` processes (rounds alternated; every repeat in boundary_spacing.csv); loop s is "
        "the stepping loop; FPS/s = fluid-particle-steps per second; peak MB = the child's "
        "max resident set (interpreter, NumPy and Numba/LLVM included; the largest of the "
        "repeats).", "",
        "## Cost", "",
        "| run | s (r) | boundary | steps | loop s | × first s | FPS/s (M) | peak MB | "
        "E_kin peak (J) | E_kin end (J) | fluid in blocks |",
        "|---|---|---|---|---|---|---|---|---|---|---|"]
    for label, s in ((label, s) for label in COST_RUNS for s in spacings):
        r = best.get((label, s))
        if r is None:
            md.append(f"| {label} | {s:g} | failed |" + " |" * 8)
            continue
        mem = max(c["peak_memory_mb"] for c in costs
                  if c["run"] == label and c["spacing"] == s and "peak_memory_mb" in c)
        b = base.get(label)
        ratio = f"{r['loop_seconds'] / b['loop_seconds']:.2f}" if b else "–"
        md.append(f"| {label} | {s:g} | {r['n_boundary']:,} | {r['steps']} | "
                  f"{r['loop_seconds']:.1f} | {ratio} | {r['fps_million']:.3f} | "
                  f"{mem:.0f} | {r['ekin_peak_j']:.4g} | {r['ekin_end_j']:.4g} | "
                  f"{r.get('fluid_in_blocks', '–')} |")
    md += ["", "## Accuracy", "",
           "| s (r) | hydrostatic boundary | floor pressure | gradient | residual speed / √(gH) "
           "| thin tank E_kin/E_pot at 5 ms | E rise | outside |",
           "|---|---|---|---|---|---|---|---|"]
    for r in accuracy:
        md.append(f"| {r['spacing']:g} | {r['hydrostatic_n_boundary']:,} | "
                  f"{100 * r['hydrostatic_floor_pressure_error']:+.2f} % | "
                  f"{100 * r['hydrostatic_gradient_error']:+.2f} % | "
                  f"{r['hydrostatic_residual_speed']:.4f} | {r['thin_tank_start_ratio']:.5f} | "
                  f"{r['thin_tank_energy_rise']:+.1e} | {r['thin_tank_outside']} |")
    atomic_write_text(out / "boundary_spacing.md", "\n".join(md) + "\n")
    print("\n".join(md))
    return 0


if __name__ == "__main__":
    sys.exit(main())
