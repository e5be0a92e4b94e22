#!/usr/bin/env python
"""Accuracy against cost on the Taylor–Green vortex (a first slice of a study of accuracy
against cost across methods and resolutions): every method × resolution, the velocity field's
L2 error against the exact solution u = U e^(−2νk²t) (sin kx cos ky, −cos kx sin ky, 0) at
t = 0.5 s and 1 s, the error of the energy curve against E0 e^(−16π²νt/L²) over the run, and
the cost (loop seconds, fluid-particle steps) measured in this process, one run after another.

    python benchmarks/tradeoff_taylor_green.py [--per-period 24,32,48] [--threads 2]
Prints a Markdown table and writes benchmarks/results/tradeoff_taylor_green.{md,csv}.
"""
import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from sph.jit import set_threads  # noqa: E402
from sph.outputs import atomic_write_text, markdown_table, results_header, table_csv  # noqa: E402
from sph.guards import Diverged  # noqa: E402
from sph.scenes import load_scene  # noqa: E402
from sph.scenes.build import taylor_green_velocity  # noqa: E402
from sph.simulate import Simulation  # noqa: E402
from sph.study.sweeps import relative_l2  # noqa: E402

METHODS = [("none", "none", {}),
           ("VC α=0.2", "velocity_correction", {"relax_factor": 0.2}),
           ("VC α=0.4", "velocity_correction", {"relax_factor": 0.4}),
           ("MP ν_t=0.2", "micropolar", {"transfer_coefficient": 0.2})]
SAMPLES = (0.5, 1.0)


def one(per_period, method, params):
    over = [("scale", "ci"), ("particle_radius", 1.0 / (2 * per_period)), ("end_time", SAMPLES[-1])]
    over += [(f"turbulence.{k}", v) for k, v in params.items()]
    scene = load_scene("taylor_green", over, method=method)
    iv = scene["initial_velocity"]
    U, L, nu = iv["amplitude"], iv["period"], scene["viscosity"]
    sim = Simulation(scene)
    st = sim.st
    e0 = float((0.5 * st.mass * (st.v[:st.n] ** 2).sum(axis=1)).sum())
    out = {"n_fluid": st.n}
    energy_err, steps, particle_steps, loop = [], 0, 0, 0.0
    for t_sample in SAMPLES:
        while st.time < t_sample - 1e-12:
            t0 = time.perf_counter()
            try:
                sim.step()
            except Diverged as e:
                out.update(status="diverged", time=st.time, reason=str(e))
                break
            finally:
                loop += time.perf_counter() - t0
            steps += 1
            particle_steps += st.n
            e = float((0.5 * st.mass * (st.v[:st.n] ** 2).sum(axis=1)).sum())
            exact_e = e0 * math.exp(-16 * math.pi ** 2 * nu * st.time / L ** 2)
            energy_err.append(abs(e / exact_e - 1.0))
            if not np.isfinite(e) or e > 100 * e0:
                out.update(status="diverged", time=st.time)
                break
        if out.get("status") == "diverged":
            break
        u = taylor_green_velocity(st.x[:st.n], U, L, nu, st.time)
        out[f"l2_error_t{t_sample:g}"] = relative_l2(st.v[:st.n], u)
        out[f"energy_ratio_t{t_sample:g}"] = e / exact_e
    out.setdefault("status", "completed")
    out.setdefault("time", st.time)
    out.update(mean_energy_error=float(np.mean(energy_err)) if energy_err else math.nan,
               steps=steps, fluid_particle_steps=particle_steps, loop_seconds=loop)
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--per-period", default="24,32,48")
    ap.add_argument("--threads", type=int, default=None)
    a = ap.parse_args()
    set_threads(a.threads)
    header = results_header("Accuracy against cost on the Taylor–Green vortex")
    rows = []
    for per in (int(s) for s in a.per_period.split(",")):
        for label, method, params in METHODS:
            r = {"particles_per_period": per, "method": label, **one(per, method, params)}
            rows.append(r)
            print(r, flush=True)
    cols = ["particles_per_period", "method", "n_fluid", "status", "time", "l2_error_t0.5",
            "l2_error_t1", "energy_ratio_t1", "mean_energy_error", "steps", "loop_seconds"]
    lines = markdown_table(rows, cols)
    out = ROOT / "benchmarks" / "results"
    atomic_write_text(out / "tradeoff_taylor_green.md", "\n".join(header + lines) + "\n")
    atomic_write_text(out / "tradeoff_taylor_green.csv", table_csv(rows, cols))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
