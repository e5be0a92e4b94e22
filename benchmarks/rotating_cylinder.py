"""Rotating cylinder (the paper's Figure 2 argument, eq. 5): fraction of kinetic energy kept.

Rigid rotation Ω = 2 rad/s about y in a closed frictionless cylinder (R = 0.5 m, H = 0.3 m),
no gravity; SPH viscosity vanishes on a rigid rotation, so every loss is numerical. Rows:
none at r and 2r, VC (α = 0.2, 0.6, 1.0) and MP (ν_t = 0.2, 0.6) at the coarse radius 2r.

The scene is run as its file defines it, at particle_radius r and 2r. (Before the
wall-fitted cylinder fill in sph/scenes/build.py, the lattice's outer ring and top layer sat
d/2 from the wall samples, ρ reached 1.57 ρ0 at t = 0 and every method diverged in its first
step; the script checks the start density and stops if it sees that again.)

    python benchmarks/rotating_cylinder.py [--fine 0.02] [--end-time 2.0] [--threads 1]
prints a Markdown table and writes benchmarks/results/rotating_cylinder.{md,csv} plus each
run's directory under benchmarks/results/rotating_cylinder/.
"""
import argparse
import csv
import json
import subprocess
import sys
from pathlib import Path

from sph.outputs import atomic_write_text, results_header, table_csv

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"


def start_density(r):
    """(max ρ/ρ0, fluid particles) of the scene's initial fill at radius r."""
    from sph.scenes import load_scene
    from sph.simulate import Simulation
    sim = Simulation(load_scene("rotating_cylinder", [("particle_radius", r)]))
    st = sim.st
    return float(st.rho[:st.n].max() / st.density0), st.n


def run_case(label, method, r, params, end_time, threads, outdir):
    sets = dict(particle_radius=r, end_time=end_time, **params)
    cmd = [sys.executable, "-m", "sph", "run", "rotating_cylinder", "--method", method,
           "--out", str(outdir), "--threads", str(threads), "--quiet"]
    for k, v in sets.items():
        cmd += ["--set", f"{k}={json.dumps(v)}"]
    subprocess.run(cmd, check=True, cwd=ROOT)
    meta = json.loads((outdir / "run.json").read_text())
    with open(outdir / "energy.csv") as f:
        rows = list(csv.DictReader(f))
    E = [float(x["kinetic_energy"]) for x in rows]
    return {
        "case": label, "method": method, "r": r, "n_fluid": meta["n_fluid"],
        "mean_neighbors": float(rows[0]["mean_neighbors"]),
        "status": meta["status"], "t_end": float(rows[-1]["time"]),
        "E0": E[0], "kept": E[-1] / E[0], "max_over_E0": max(E) / E[0],
        "rot_end": float(rows[-1]["rotational_energy"]), "steps": meta["steps"],
        "reason": meta["reason"], "command": " ".join(cmd[1:]),
    }


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--fine", type=float, default=0.02, help="fine radius r (coarse is 2r)")
    p.add_argument("--end-time", type=float, default=2.0)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--literal", action="store_true", help="also VC with profile literal")
    a = p.parse_args(argv)
    header = results_header("Rotating cylinder: fraction of kinetic energy kept",
                            [__file__] + (argv if argv is not None else sys.argv[1:]))
    r, R2 = a.fine, 2 * a.fine
    for rad in (r, R2):
        rho_max, n = start_density(rad)
        print(f"r = {rad:g} m: {n} fluid particles, start max ρ/ρ0 = {rho_max:.3f}",
              file=sys.stderr)
        if rho_max > 1.05:
            raise SystemExit(f"rotating_cylinder at r = {rad:g} m starts at {rho_max:.2f} ρ0: "
                             "the fluid lattice overlaps the walls (see the docstring)")
    cases = [("none, r", "none", r, {}), ("none, 2r", "none", R2, {})]
    cases += [(f"VC α={x}", "velocity_correction", R2, {"turbulence.relax_factor": x})
              for x in (0.2, 0.6, 1.0)]
    if a.literal:
        cases += [(f"VC literal α={x}", "velocity_correction", R2,
                   {"turbulence.relax_factor": x, "turbulence.profile": "literal"})
                  for x in (0.2, 0.6, 1.0)]
    cases += [(f"MP ν_t={x}", "micropolar", R2, {"turbulence.transfer_coefficient": x})
              for x in (0.2, 0.6)]
    out = RESULTS / "rotating_cylinder"
    res = []
    for label, method, rad, params in cases:
        tag = label.replace(" ", "_").replace(",", "").replace("=", "").replace("α", "a")
        tag = tag.replace("ν_t", "nut")
        res.append(run_case(label, method, rad, params, a.end_time, a.threads, out / tag))
        x = res[-1]
        print(f"{label:18s} r={rad:<5g} N={x['n_fluid']:<5d} {x['status']:9s} "
              f"kept={x['kept']:.4f} max/E0={x['max_over_E0']:.4f}", file=sys.stderr, flush=True)
    lines = header + [
             f"Rotating cylinder, Ω = 2 rad/s, R = 0.5 m, H = 0.3 m, t_end = {a.end_time:g} s; "
             "E0 = E_kin at t = 0 (the lattice fills the tank to 1.1 d from the walls)", "",
             "| case | r (m) | fluid particles | mean neighbours | status | E(t_end)/E0 | "
             "max E/E0 | E_rot(t_end) (J) |", "|---|---|---|---|---|---|---|---|"]
    for x in res:
        st = x["status"] if x["status"] == "completed" else \
            f"{x['status']} at t={x['t_end']:.3f} s"
        lines.append(f"| {x['case']} | {x['r']:g} | {x['n_fluid']} | {x['mean_neighbors']:.1f} | "
                     f"{st} | {x['kept']:.4f} | {x['max_over_E0']:.4f} | {x['rot_end']:.4g} |")
    text = "\n".join(lines) + "\n"
    print(text)
    atomic_write_text(RESULTS / "rotating_cylinder.md", text)
    atomic_write_text(RESULTS / "rotating_cylinder.csv", table_csv(res))
    return 0


if __name__ == "__main__":
    sys.exit(main())
