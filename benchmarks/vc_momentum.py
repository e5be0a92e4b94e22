"""The net linear momentum VC's velocity correction (eqs. 9-10) adds each step, on the two
paper scenes.

    python benchmarks/vc_momentum.py                      # default scale, 4 s, α = 0.4 restore
    python benchmarks/vc_momentum.py --scale ci --end-time 1.0 --relax-factor 1.0

dv_j = Σ_i g(|x_ji|) δω_i × x_ji is antisymmetric in a pair only where δω_i = δω_j: where δω
varies (next to a free surface, a wall, an emitted layer) the pairs do not cancel and the
correction pushes the fluid as a whole. Per step this measures P = Σ_j m dv_j (N s) against
the correction's own size A = Σ_j |m dv_j| and against gravity's impulse on the fluid in the
same step, M |g| Δt; over the run, the sum of the P against the fluid's momentum scale M·v_ref.
Writes benchmarks/results/vc_momentum.{csv,md} atomically.
"""
import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from sph import guards  # noqa: E402
from sph.outputs import atomic_write_text, markdown_table, results_header, table_csv  # noqa: E402
from sph.scenes import load_scene  # noqa: E402
from sph.simulate import Simulation  # noqa: E402

SCENES = ("falling_blocks", "hemisphere_tunnel")


def measure(scene_name, scale, end_time, relax_factor, reading):
    scene = load_scene(scene_name, [("scale", scale), ("end_time", end_time),
                                    ("turbulence.relax_factor", relax_factor),
                                    ("turbulence.reading", reading)],
                       method="velocity_correction")
    sim = Simulation(scene)
    st, model = sim.st, sim.model
    v_ref = guards.reference_speed(st, sim.emitter)
    g = float(np.linalg.norm(st.gravity))
    ratios, vs_gravity, total = [], [], np.zeros(3)
    status = "completed"
    while st.time < end_time - 1e-12:
        try:
            sim.step()
        except guards.Diverged as e:
            status = f"diverged at {st.time:.3g} s ({e})"
            break
        n = st.n
        mdv = st.mass * model.delta_v[:n]
        p = mdv.sum(axis=0)
        a = float(np.linalg.norm(mdv, axis=1).sum())
        total += p
        if a > 0:
            ratios.append(float(np.linalg.norm(p)) / a)
        if g > 0 and n:
            vs_gravity.append(float(np.linalg.norm(p)) / (n * st.mass * g * st.dt))
    n = st.n
    ratios, vs_gravity = np.array(ratios), np.array(vs_gravity)
    return {
        "scene": scene_name, "scale": scale, "relax_factor": relax_factor, "reading": reading,
        "status": status, "time": round(st.time, 4), "steps": sim.step_count, "n_fluid": n,
        "median_net_over_size": float(np.median(ratios)) if len(ratios) else float("nan"),
        "max_net_over_size": float(ratios.max()) if len(ratios) else float("nan"),
        "median_net_over_gravity_impulse": float(np.median(vs_gravity)) if len(vs_gravity)
        else float("nan"),
        "max_net_over_gravity_impulse": float(vs_gravity.max()) if len(vs_gravity)
        else float("nan"),
        "summed_net_over_M_vref": float(np.linalg.norm(total)) / (n * st.mass * v_ref)
        if n else float("nan"),
        "summed_net_N_s": [round(float(c), 6) for c in total],
    }


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scale", default="default")
    ap.add_argument("--end-time", type=float, default=4.0)
    ap.add_argument("--relax-factor", type=float, default=0.4)
    ap.add_argument("--reading", default="restore", choices=["restore", "increment"])
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "vc_momentum"))
    a = ap.parse_args(argv)
    header = results_header("Net linear momentum of VC's velocity correction")
    rows = []
    for name in SCENES:
        row = measure(name, a.scale, a.end_time, a.relax_factor, a.reading)
        rows.append(row)
        print(row, flush=True)
    cols = list(rows[0])
    atomic_write_text(a.out + ".csv", table_csv(rows, cols))
    text = header + [
        "", "Per step: |Σ m dv| over Σ |m dv| (how much of the correction is a net push), and "
        "over M |g| Δt (gravity's impulse on the fluid in that step); over the run: |Σ_steps "
        "Σ m dv| over M v_ref, v_ref = √(v0² + 2|g|H) (sph/guards.py).", ""] + \
        markdown_table(rows, cols) + [""]
    atomic_write_text(a.out + ".md", "\n".join(text))


if __name__ == "__main__":
    main()
