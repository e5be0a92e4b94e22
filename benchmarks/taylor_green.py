"""Taylor–Green decay against the exact E0·exp(−16π²νt/L²) at two resolutions.

    python benchmarks/taylor_green.py [--end-time 1.0] [--threads 2]
Prints and writes benchmarks/results/taylor_green.md.
"""
import argparse
import math
from pathlib import Path

from sph.outputs import atomic_write_text, results_header
from sph.jit import set_threads
from sph.scenes import load_scene
from sph.runner import run


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--end-time", type=float, default=1.0)
    ap.add_argument("--threads", type=int, default=None)
    ap.add_argument("--clamped", action="store_true",
                    help="also run with the free-surface clamps (solver.allow_tension=false)")
    a = ap.parse_args()
    set_threads(a.threads)
    header = results_header("Taylor–Green decay against the exact E0·exp(−16π²νt/L²)")
    lines = ["| scale | r (m) | n_fluid | allow_tension | E_sim/E_exact at t_end | steps | loop s |",
             "|---|---|---|---|---|---|---|"]
    for scale in ("ci", "fine"):
        for tension in ([True, False] if a.clamped else [True]):
            sc = load_scene("taylor_green", [("scale", scale), ("end_time", a.end_time),
                                             ("solver.allow_tension", tension)])
            rows, _, s, _ = run(sc)
            e0 = rows[0]["kinetic_energy"]
            t = rows[-1]["time"]
            exact = e0 * math.exp(-16 * math.pi ** 2 * sc["viscosity"] * t / 1.0)
            ratio = rows[-1]["kinetic_energy"] / exact
            lines.append(f"| {scale} | {sc['particle_radius']:.5f} | {s['n_fluid']} | {tension} | "
                         f"{ratio:.4g} (t = {t:.3f} s) | {s['steps']} | {s['loop_seconds']:.1f} |")
            print(lines[-1], flush=True)
    out = Path(__file__).parent / "results" / "taylor_green.md"
    atomic_write_text(out, "\n".join(header + lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
