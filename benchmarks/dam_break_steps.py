#!/usr/bin/env python
"""Why the benchmark dam break takes the steps it takes: the CFL step over time, the fastest
particle (where, how fast, its neighbour counts) per 0.05 s window, mean solver iterations,
for our fluid mass (fluid_volume_factor 1) and the reference library's (0.8, its lattice
starts 20 % under-dense). Compare with the SPlisHSPlasH 2.16 figures published with the
benchmark scene: 161 steps at 20k, 247–249 at 97k.

    python benchmarks/dam_break_steps.py [--scale benchmark_20k] [--factors 1.0,0.8] [--threads 2]
Prints and writes benchmarks/results/dam_break_steps.md.
"""
import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from sph.jit import set_threads  # noqa: E402
from sph.outputs import atomic_write_text, results_header  # noqa: E402
from sph.scenes import load_scene  # noqa: E402
from sph.simulate import Simulation  # noqa: E402


def trace(scale, factor):
    scene = load_scene("dam_break", [("scale", scale), ("fluid_volume_factor", factor)])
    sim = Simulation(scene)
    st = sim.st
    rows = []
    while st.time < scene["end_time"] - 1e-12:
        sim.step()
        speed = np.linalg.norm(st.v[:st.n], axis=1)
        i = int(speed.argmax())
        rows.append((st.time, st.dt, float(speed[i]), *st.x[i], st.ff.start[i + 1] - st.ff.start[i],
                     st.fb.start[i + 1] - st.fb.start[i], sim.last["density_iterations"],
                     sim.last["divergence_iterations"]))
    return np.array(rows, dtype=float), st.n


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--scale", default="benchmark")
    ap.add_argument("--factors", default="1.0,0.8")
    ap.add_argument("--threads", type=int, default=None)
    a = ap.parse_args()
    set_threads(a.threads)
    lines = results_header("Why the benchmark dam break takes the steps it takes")
    for f in (float(x) for x in a.factors.split(",")):
        r, n = trace(a.scale, f)
        first = len(lines)
        early = r[r[:, 0] <= 0.1 + 1e-9]
        k = int(r[:, 2].argmax())
        lines += [f"## {a.scale}, fluid_volume_factor {f:g} ({n} fluid particles)", "",
                  f"steps {len(r)}, mean Δt {1e3 * r[:, 1].mean():.3f} ms, mean iterations "
                  f"{r[:, 8].mean():.2f} (density) + {r[:, 9].mean():.2f} (divergence); max "
                  f"speed over the first 0.1 s {early[:, 2].max():.2f} m/s; fastest "
                  f"{r[k, 2]:.2f} m/s at t = {r[k, 0]:.3f} s at x = "
                  f"({r[k, 3]:.3f}, {r[k, 4]:.3f}, {r[k, 5]:.3f}) m", "",
                  "| window (s) | steps | mean Δt (ms) | max speed (m/s) | where (m) | fluid / wall "
                  "neighbours | iterations |", "|---|---|---|---|---|---|---|"]
        for t0 in np.arange(0.0, r[-1, 0] - 1e-9, 0.05):
            w = r[(r[:, 0] > t0) & (r[:, 0] <= t0 + 0.05 + 1e-12)]
            if not len(w):
                continue
            j = int(w[:, 2].argmax())
            lines.append(f"| {t0:.2f}–{t0 + 0.05:.2f} | {len(w)} | {1e3 * w[:, 1].mean():.2f} | "
                         f"{w[j, 2]:.2f} | ({w[j, 3]:.3f}, {w[j, 4]:.3f}, {w[j, 5]:.3f}) | "
                         f"{w[j, 6]:.0f} / {w[j, 7]:.0f} | {w[:, 8].mean():.1f} + {w[:, 9].mean():.1f} |")
        lines.append("")
        print("\n".join(lines[first:]), flush=True)
    atomic_write_text(ROOT / "benchmarks" / "results" / "dam_break_steps.md", "\n".join(lines))


if __name__ == "__main__":
    main()
