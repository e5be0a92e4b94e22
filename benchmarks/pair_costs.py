#!/usr/bin/env python
"""Cost per neighbour pair of the step's pair loops, on the benchmark dam break's own state.

Runs the dam break (`--scale`, default `benchmark`: 97k fluid particles) to `--warm-time` s of
simulated time, then times `--steps` further steps with every pair kernel wrapped: its seconds
per step, calls per step, pair visits per step (the lists' sizes that step) and nanoseconds
per pair per thread, and its share of the step. Then, on the state those steps left, it times the
density solve's pressure pass (`pressure_velocity`, ~40 % of the solver's pair work) as
written against alternatives, `--repeats` calls each, alternated, median kept:

- as written: f per pair, ∇W_ij = f·(x_i − x_j) rebuilt from the positions;
- stored ∇W: three doubles per pair (the layout before the lists were cut down to one f per
  pair to save memory);
- float32 f: half the bytes of f per pair (other bits);
- reassociated: the engine's loop compiled with fastmath reassoc, free to vectorise (other
  bits).

Each alternative's largest deviation from the engine's pass is printed beside its time.

    python benchmarks/pair_costs.py [--scale benchmark] [--threads 2] [--warm-time 0.2]
                                    [--steps 10] [--repeats 30]

Writes benchmarks/results/pair_costs_SCALE_tN.{md,json}.
"""
import argparse
import statistics
import sys
import time
from pathlib import Path

import numba
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import sph.neighbors as nb  # noqa: E402
import sph.simulate as sim_mod  # noqa: E402
import sph.solvers.dfsph as dfsph  # noqa: E402
from sph.jit import pnjit, prange, set_threads  # noqa: E402
from sph.outputs import atomic_write_json, atomic_write_text, git_commit, results_header  # noqa: E402
from sph.scenes.loader import load_scene  # noqa: E402

# (module, kernel, which pairs it loops over: "ff", "fb" or "both"; None: the list it builds)
KERNELS = [(nb, "scan_neighbors", None), (nb, "write_pairs", None),
           (dfsph, "compute_factors", "both"), (dfsph, "velocity_divergence", "both"),
           (dfsph, "pressure_velocity", "ff"), (dfsph, "jacobi_update", "ff"),
           (sim_mod, "add_viscosity", "ff")]


@pnjit
def pressure_stored_gradient(n, vol, k, start, index, grad, grad_sum, dv):
    """pressure_velocity reading ∇W per pair from grad (3, nnz) instead of rebuilding it."""
    for i in prange(n):
        ax = 0.0
        ay = 0.0
        az = 0.0
        for m in range(start[i], start[i + 1]):
            kj = k[index[m]]
            ax += kj * grad[0, m]
            ay += kj * grad[1, m]
            az += kj * grad[2, m]
        ki = k[i]
        dv[i, 0] = -(ki * grad_sum[i, 0] + vol * ax)
        dv[i, 1] = -(ki * grad_sum[i, 1] + vol * ay)
        dv[i, 2] = -(ki * grad_sum[i, 2] + vol * az)


# The engine's own pass compiled with reassociation allowed (its sums may vectorise).
pressure_reassociated = numba.njit(parallel=True, fastmath={"reassoc", "nsz"})(
    dfsph.pressure_velocity.py_func)


def wrap_kernels(sim, record):
    """Replace each kernel by a timer that adds (seconds, pairs) to record[label]."""
    st = sim.st
    originals = []
    for mod, name, over in KERNELS:
        f = getattr(mod, name)
        originals.append((mod, name, f))

        def timed(*a, _f=f, _name=name, _over=over):
            t = time.perf_counter()
            out = _f(*a)
            dt = time.perf_counter() - t
            if _over is None:                     # the list being built: ff or fb
                lst = "ff" if any(x is st.ff.hits for x in a) else "fb"
                label = f"{_name} ({lst})"
                pairs = None                      # filled from the list after the build
            else:
                label = _name
                pairs = st.ff.nnz + (st.fb.nnz if _over == "both" else 0)
            record.setdefault(label, []).append([dt, pairs])
            return out
        setattr(mod, name, timed)
    return originals


def per_pair_table(sim, steps, threads):
    record = {}
    originals = wrap_kernels(sim, record)
    t0 = time.perf_counter()
    try:
        for _ in range(steps):
            before = {k: len(v) for k, v in record.items()}
            sim.step()
            for label, calls in record.items():    # a build: its list's pairs, once a step
                if label.endswith("(ff)") or label.endswith("(fb)"):
                    lst = sim.st.ff if label.endswith("(ff)") else sim.st.fb
                    for k, c in enumerate(calls[before.get(label, 0):]):
                        c[1] = lst.nnz if k == 0 else 0     # a rescan finds no new pairs
    finally:
        for mod, name, f in originals:
            setattr(mod, name, f)
    loop = time.perf_counter() - t0
    rows = []
    for label, calls in record.items():
        secs = sum(c[0] for c in calls)
        pairs = sum(c[1] for c in calls)
        rows.append({"kernel": label, "calls_per_step": len(calls) / steps,
                     "ms_per_step": 1e3 * secs / steps, "pair_visits_per_step": pairs / steps,
                     "ns_per_pair_thread": 1e9 * secs * threads / pairs if pairs else None,
                     "share_of_step": secs / loop})
    rows.sort(key=lambda r: -r["share_of_step"])
    return rows, loop / steps


def pressure_variants(sim, repeats):
    st = sim.st
    ff = st.ff
    n, nnz = st.n, ff.nnz
    k = st.k
    grad = ff.gradients()
    f32 = ff.f[:nnz].astype(np.float32)
    out = np.zeros((n, 3))
    ref = np.zeros((n, 3))
    dfsph.pressure_velocity(n, st.vol, k, ff.start, ff.index, ff.grad, st.grad_sum, ref)
    grad32 = (f32,) + tuple(ff.grad[1:])          # the engine's pass, f read as float32
    variants = {
        "as written": lambda: dfsph.pressure_velocity(n, st.vol, k, ff.start, ff.index, ff.grad,
                                                      st.grad_sum, out),
        "stored ∇W (3 doubles a pair)": lambda: pressure_stored_gradient(
            n, st.vol, k, ff.start, ff.index, grad, st.grad_sum, out),
        "float32 f": lambda: dfsph.pressure_velocity(n, st.vol, k, ff.start, ff.index, grad32,
                                                     st.grad_sum, out),
        "reassociated (fastmath reassoc)": lambda: pressure_reassociated(
            n, st.vol, k, ff.start, ff.index, ff.grad, st.grad_sum, out),
    }
    scale = float(np.max(np.abs(ref))) or 1.0
    times = {name: [] for name in variants}
    deviation = {}
    for name, fn in variants.items():             # compile, and the deviation
        fn()
        deviation[name] = float(np.max(np.abs(out - ref))) / scale
    for _ in range(repeats):
        for name, fn in variants.items():
            t = time.perf_counter()
            fn()
            times[name].append(time.perf_counter() - t)
    threads = numba.get_num_threads()
    return [{"variant": name, "ms_per_call": 1e3 * statistics.median(v),
             "ns_per_pair_thread": 1e9 * statistics.median(v) * threads / nnz,
             "max_deviation": deviation[name]} for name, v in times.items()], nnz


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scale", default="benchmark")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--warm-time", type=float, default=0.2, help="simulated s before timing")
    ap.add_argument("--steps", type=int, default=10, help="steps timed kernel by kernel")
    ap.add_argument("--repeats", type=int, default=30, help="calls per pressure-pass variant")
    a = ap.parse_args(argv)
    if a.steps < 1 or a.repeats < 1 or a.warm_time < 0:
        ap.error("--steps and --repeats must be ≥ 1, --warm-time ≥ 0")
    threads = set_threads(a.threads)
    header = results_header(f"Cost per pair, dam break `{a.scale}`, {threads} threads",
                            [__file__] + (argv if argv is not None else sys.argv[1:]))
    sim = sim_mod.Simulation(load_scene("dam_break", [("scale", a.scale)]))
    print(f"dam break {a.scale}: {sim.st.n} fluid, {len(sim.st.xb)} boundary particles; "
          f"stepping to {a.warm_time} s ...", file=sys.stderr, flush=True)
    while sim.st.time < a.warm_time:
        sim.step()
    sim.step()                                    # compiled and warm before the timed steps
    rows, step_s = per_pair_table(sim, a.steps, threads)
    variants, nnz = pressure_variants(sim, a.repeats)

    lines = header + [
             f"State: t = {sim.st.time:.3f} s, {sim.st.n} fluid, "
             f"{sim.st.ff.nnz} fluid–fluid and {sim.st.fb.nnz} fluid–wall pairs; "
             f"{1e3 * step_s:.1f} ms per step over {a.steps} steps.", "",
             "Pair visits: the pairs a kernel loops over in a step (a list build: its list's "
             "pairs once, a rescan of overflowing blocks adds time but no pairs).", "",
             "| kernel | calls / step | ms / step | pair visits / step | ns / pair / thread | share of step |",
             "|---|---|---|---|---|---|"]
    for r in rows:
        ns = "–" if r["ns_per_pair_thread"] is None else f"{r['ns_per_pair_thread']:.2f}"
        lines.append(f"| {r['kernel']} | {r['calls_per_step']:.1f} | {r['ms_per_step']:.2f} | "
                     f"{r['pair_visits_per_step']:,.0f} | {ns} | {100 * r['share_of_step']:.1f} % |")
    lines += ["", f"## The pressure pass (`pressure_velocity`), {nnz:,} pairs, {a.repeats} calls "
              "each, alternated, median", "",
              "| variant | ms / call | ns / pair / thread | largest deviation from the engine's |",
              "|---|---|---|---|"]
    for v in variants:
        lines.append(f"| {v['variant']} | {v['ms_per_call']:.2f} | {v['ns_per_pair_thread']:.2f} | "
                     f"{v['max_deviation']:.1e} |")
    md = "\n".join(lines) + "\n"
    out = ROOT / "benchmarks" / "results" / f"pair_costs_{a.scale}_t{threads}"
    out.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(out.with_suffix(".md"), md)
    atomic_write_json(out.with_suffix(".json"), {"kernels": rows, "pressure_pass": variants,
                                                 "step_seconds": step_s, "git": git_commit()})
    print(md)
    print(f"wrote {out}.md and .json", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
