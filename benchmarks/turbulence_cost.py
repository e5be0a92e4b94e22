"""Cost of the turbulence models per step, relative to none (paper claim 6).

Two measurements on the dam break (default scale `benchmark`: r = 0.0106 m, ~97k fluid
particles, ~246k boundary particles):

1. whole runs (`python -m sph run`, interleaved none/vc/mp, `--repeats` each, best kept):
   per-step time = loop_seconds / steps from run.json, and the turbulence phase per step
   from phase_seconds. The flows differ between methods, so solver iterations (and hence the
   whole step) can differ for reasons other than the model's own cost; the model's own cost
   is the extra turbulence time, quoted as a fraction of none's step.
2. kernels in-process: after `--warm-steps` steps of none, alternate one full none step
   with one model.apply of vc and of mp on the state that step left (same particles and
   neighbour lists; v and a restored after each apply), `--kernel-repeats` times; the ratio
   of apply to step time is the model's share, immune to load drifting between runs.

    python benchmarks/turbulence_cost.py [--scale benchmark] [--end-time 0.2] [--threads 1]
prints Markdown tables and writes benchmarks/results/turbulence_cost_SCALE_Nt[_kernels].{md,json}
(N threads; _kernels with --skip-runs).
"""
import argparse
import csv
import json
import subprocess
import sys
import time
from pathlib import Path

from sph.outputs import atomic_write_text, results_header

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
METHODS = ["none", "velocity_correction", "micropolar"]


def whole_runs(a):
    best = {}
    for rep in range(a.repeats):
        for m in METHODS:
            out = RESULTS / "turbulence_cost" / f"{m}_{rep}"
            cmd = [sys.executable, "-m", "sph", "run", "dam_break", "--method", m, "--out",
                   str(out), "--threads", str(a.threads), "--quiet", "--set", f"scale={a.scale}",
                   "--set", f"end_time={a.end_time}"]
            subprocess.run(cmd, check=True, cwd=ROOT)
            meta = json.loads((out / "run.json").read_text())
            steps = meta["steps"]
            with open(out / "timing.csv") as f:
                tim = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]
            # after the first output row: excludes loading the kernels from Numba's cache
            steady = 1e3 * (tim[-1]["wall_time"] - tim[1]["wall_time"]) / \
                (tim[-1]["step"] - tim[1]["step"])
            row = {"n_fluid": meta["n_fluid"], "n_boundary": meta["n_boundary"], "steps": steps,
                   "step_ms": 1e3 * meta["loop_seconds"] / steps, "steady_step_ms": steady,
                   "turbulence_ms": 1e3 * meta["phase_seconds"]["turbulence"] / steps,
                   "phase_ms": {k: 1e3 * v / steps for k, v in meta["phase_seconds"].items()},
                   "density_iterations": meta["mean_density_iterations"],
                   "divergence_iterations": meta["mean_divergence_iterations"],
                   "command": " ".join(cmd[1:])}
            print(f"run {rep} {m:20s} {steps} steps  {row['step_ms']:.1f} ms/step "
                  f"(steady {steady:.1f})  "
                  f"turbulence {row['turbulence_ms']:.2f} ms/step", file=sys.stderr,
                  flush=True)
            if m not in best or row["step_ms"] < best[m]["step_ms"]:
                best[m] = row
    return best


def kernels(a):
    import numpy as np
    from sph import turbulence
    from sph.jit import set_threads
    from sph.scenes import load_scene
    from sph.simulate import Simulation
    set_threads(a.threads)
    scene = load_scene("dam_break", [("scale", a.scale)], method="none")
    sim = Simulation(scene)
    st = sim.st
    for _ in range(a.warm_steps):
        sim.step()
    models = {}
    for m in METHODS[1:]:
        models[m] = turbulence.create(load_scene("dam_break", [("scale", a.scale)],
                                                 method=m)["turbulence"], st.capacity)
    v0, a0 = st.v.copy(), st.a.copy()
    for m in models.values():                       # compile / load from cache
        m.apply(st)
        st.v[:] = v0
        st.a[:] = a0
    times = {m: [] for m in models}
    step_times = []
    for _ in range(a.kernel_repeats):               # interleaved: one step, then each apply
        t0 = time.perf_counter()
        sim.step()
        step_times.append(time.perf_counter() - t0)
        v0, a0 = st.v.copy(), st.a.copy()
        for name, m in models.items():
            t0 = time.perf_counter()
            m.apply(st)
            times[name].append(time.perf_counter() - t0)
            st.v[:] = v0
            st.a[:] = a0
    step = float(np.median(step_times))
    return {"n_fluid": st.n, "n_boundary": len(st.xb), "warm_steps": a.warm_steps,
            "none_step_ms_median": 1e3 * step, "none_step_ms_min": 1e3 * float(np.min(step_times)),
            "apply_ms_median": {k: 1e3 * float(np.median(v)) for k, v in times.items()},
            "apply_ms_min": {k: 1e3 * float(np.min(v)) for k, v in times.items()},
            "relative_to_none_step": {k: float(np.median(v)) / step for k, v in times.items()}}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--scale", default="benchmark")
    p.add_argument("--end-time", type=float, default=0.3)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--warm-steps", type=int, default=60,
                   help="none steps before timing (60 ≈ 0.3 s: the water is on the floor)")
    p.add_argument("--kernel-repeats", type=int, default=10)
    p.add_argument("--skip-runs", action="store_true")
    a = p.parse_args(argv)
    header = results_header("Cost of the turbulence models per step, relative to none",
                            [__file__] + (argv if argv is not None else sys.argv[1:]))
    res = {"scale": a.scale, "threads": a.threads, "end_time": a.end_time}
    lines = list(header)
    if not a.skip_runs:
        runs = whole_runs(a)
        res["runs"] = runs
        base = runs["none"]
        lines += [f"Whole runs: dam break scale={a.scale} ({base['n_fluid']} fluid, "
                  f"{base['n_boundary']} boundary particles), t_end = {a.end_time:g} s, "
                  f"{a.threads} thread(s), best of {a.repeats}", "",
                  "| method | steps | ms/step (loop_seconds/steps) | step / none | steady ms/step "
                  "(timing.csv, first row excluded) | steady / none | turbulence ms/step | "
                  "model's extra (turbulence − none's) / none's step | density / divergence "
                  "iterations |", "|---|---|---|---|---|---|---|---|---|"]
        for m in METHODS:
            x = runs[m]
            extra = (x["turbulence_ms"] - base["turbulence_ms"]) / base["step_ms"]
            lines.append(f"| {m} | {x['steps']} | {x['step_ms']:.1f} | "
                         f"{x['step_ms'] / base['step_ms']:.3f} | {x['steady_step_ms']:.1f} | "
                         f"{x['steady_step_ms'] / base['steady_step_ms']:.3f} | "
                         f"{x['turbulence_ms']:.2f} | "
                         f"{100 * extra:+.1f} % | {x['density_iterations']:.2f} / "
                         f"{x['divergence_iterations']:.2f} |")
        lines.append("")
    k = kernels(a)
    k["relative_min"] = {m: k["apply_ms_min"][m] / k["none_step_ms_min"] for m in METHODS[1:]}
    res["kernels"] = k
    lines += [f"Kernels in-process ({k['n_fluid']} fluid particles, from step {k['warm_steps']}"
              f", {a.threads} thread(s)): none's full step {k['none_step_ms_median']:.1f} ms "
              f"(median; min {k['none_step_ms_min']:.1f} ms), {a.kernel_repeats} interleaved "
              "repeats", "", "| method | model.apply ms (median / min) | median / none's median "
              "step | min / none's min step |", "|---|---|---|---|"]
    for m in METHODS[1:]:
        lines.append(f"| {m} | {k['apply_ms_median'][m]:.2f} / {k['apply_ms_min'][m]:.2f} | "
                     f"{100 * k['relative_to_none_step'][m]:.1f} % | "
                     f"{100 * k['relative_min'][m]:.1f} % |")
    text = "\n".join(lines) + "\n"
    print(text)
    stem = f"turbulence_cost_{a.scale}_{a.threads}t" + ("_kernels" if a.skip_runs else "")
    atomic_write_text(RESULTS / f"{stem}.md", text)
    atomic_write_text(RESULTS / f"{stem}.json", json.dumps(res, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
