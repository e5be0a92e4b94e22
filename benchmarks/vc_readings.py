#!/usr/bin/env python
"""VC's readings of eq. 8 and starts of ω against the exact answers of two validation scenes,
with none and MP beside them:

- rotating_cylinder (rigid rotation, Ω = 2 rad/s; nothing should be lost): E_kin(T)/E_kin(0);
- taylor_green (ci: 32 particles per period): E_kin(T)/E_exact(T), E_exact = E0 e^(−16π²νt/L²);
- dam_break with MP at ν = 0.01 and ν = 0.2 > ν_t/2 (linearised, MP's ω–v exchange grows when
  ν_t > 2ν): E_kin over the last second against none's.

    python benchmarks/vc_readings.py [--end-time 1.0] [--dam-end-time 6.0] [--threads 2]
Prints a Markdown table and writes benchmarks/results/vc_readings.{md,csv}.
"""
import argparse
import math
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from sph.jit import set_threads  # noqa: E402
from sph.outputs import atomic_write_text, markdown_table, results_header, table_csv  # noqa: E402
from sph.runner import run  # noqa: E402
from sph.scenes import load_scene  # noqa: E402

CASES = [("none", "none", {})] + [
    (f"VC α={a} {reading} ω(0)={start}", "velocity_correction",
     {"relax_factor": a, "reading": reading, "initial_omega": start})
    for a in (0.2, 0.4) for reading in ("restore", "increment") for start in ("zero", "vorticity")
] + [("MP ν_t=0.2", "micropolar", {"transfer_coefficient": 0.2}),
     ("MP ν_t=0.2, no wall terms", "micropolar",
      {"transfer_coefficient": 0.2, "boundary_terms": False})]


def one(scene, scale, end_time, method, params, extra=()):
    over = [("scale", scale), ("end_time", end_time), *extra] + \
        [(f"turbulence.{k}", v) for k, v in params.items()]
    t0 = time.perf_counter()
    rows, _, s, _ = run(load_scene(scene, over, method=method))
    return rows, s, time.perf_counter() - t0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--end-time", type=float, default=1.0)
    ap.add_argument("--dam-end-time", type=float, default=6.0)
    ap.add_argument("--threads", type=int, default=None)
    a = ap.parse_args()
    set_threads(a.threads)
    header = results_header("VC's readings of eq. 8 and starts of ω against exact answers")
    table = []
    for label, method, params in CASES:
        row = {"case": label}
        rows, s, wall = one("rotating_cylinder", "ci", a.end_time, method, params)
        row["cylinder_E_over_E0"] = rows[-1]["kinetic_energy"] / rows[0]["kinetic_energy"]
        row["cylinder_status"] = s["status"]
        if method != "micropolar" or params.get("boundary_terms", True):
            rows, s, wall2 = one("taylor_green", "ci", a.end_time, method,
                                 {k: v for k, v in params.items() if k != "boundary_terms"})
            t = rows[-1]["time"]
            exact = rows[0]["kinetic_energy"] * math.exp(-16 * math.pi ** 2 * 0.01 * t)
            row["taylor_green_E_over_exact"] = rows[-1]["kinetic_energy"] / exact
            row["taylor_green_status"] = s["status"]
            wall += wall2
        row["wall_s"] = wall
        table.append(row)
        print(row, flush=True)
    settle = []
    for label, method, params, nu in (("none ν=0.01", "none", {}, 0.01),
                                      ("MP ν_t=0.2, ν=0.01", "micropolar",
                                       {"transfer_coefficient": 0.2}, 0.01),
                                      ("none ν=0.2", "none", {}, 0.2),
                                      ("MP ν_t=0.2, ν=0.2", "micropolar",
                                       {"transfer_coefficient": 0.2}, 0.2)):
        rows, s, wall = one("dam_break", "ci", a.dam_end_time, method, params,
                            extra=[("viscosity", nu)])
        late = [r["kinetic_energy"] for r in rows if r["time"] >= a.dam_end_time - 1.0]
        settle.append({"case": label, "status": s["status"],
                       "late_mean_E_kin": sum(late) / len(late), "final_E_kin": rows[-1]["kinetic_energy"],
                       "wall_s": wall})
        print(settle[-1], flush=True)
    cols = ["case", "cylinder_E_over_E0", "cylinder_status", "taylor_green_E_over_exact",
            "taylor_green_status", "wall_s"]
    lines = header + [f"rotating_cylinder and taylor_green at scale ci, {a.end_time:g} s", ""] + \
        markdown_table(table, cols)
    lines += ["", f"dam_break ci, {a.dam_end_time:g} s: kinetic energy over the last second", "",
              "| case | status | late mean E_kin (J) | final E_kin (J) | wall s |", "|---|---|---|---|---|"]
    for r in settle:
        lines.append(f"| {r['case']} | {r['status']} | {r['late_mean_E_kin']:.4g} | "
                     f"{r['final_E_kin']:.4g} | {r['wall_s']:.0f} |")
    out = ROOT / "benchmarks" / "results"
    atomic_write_text(out / "vc_readings.md", "\n".join(lines) + "\n")
    atomic_write_text(out / "vc_readings.csv", table_csv(table, cols))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
