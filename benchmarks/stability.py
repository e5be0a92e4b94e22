"""Stability at the extremes: the dam break at α = 1 (both eq. 10 profiles) and
ν_t ∈ {0.6, 2, 5}, at CFL factor 1.0, against none.

For each run: whether it stayed finite (run.json status; the engine's guard stops a run whose
speed exceeds 10·v_ref or turns non-finite and records `diverged` with the time), the largest
max|v| seen, and the late-time kinetic energy (mean over the last second) relative to none.

The runs are 10 s simulated by default; at the benchmark resolution that is hours per run on
this 2-core machine, so the default is `scale=ci` (r = 0.03 m, 4096 fluid particles).

    python benchmarks/stability.py [--scale ci] [--end-time 10] [--threads 1] [--jobs 1]
prints a Markdown table and writes benchmarks/results/stability.{md,csv} plus each run's
directory under benchmarks/results/stability/.
"""
import argparse
import csv
import json
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from sph.outputs import atomic_write_text, results_header, table_csv

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"

CASES = [
    ("none", "none", {}),
    ("VC α=1 free_vortex", "velocity_correction",
     {"turbulence.relax_factor": 1.0, "turbulence.profile": "free_vortex"}),
    ("VC α=1 literal", "velocity_correction",
     {"turbulence.relax_factor": 1.0, "turbulence.profile": "literal"}),
    ("MP ν_t=0.6", "micropolar", {"turbulence.transfer_coefficient": 0.6}),
    ("MP ν_t=2", "micropolar", {"turbulence.transfer_coefficient": 2.0}),
    ("MP ν_t=5", "micropolar", {"turbulence.transfer_coefficient": 5.0}),
]


def tag(label):
    return (label.replace(" ", "_").replace("=", "").replace("α", "a").replace("ν_t", "nut"))


def run_case(label, method, params, a):
    out = RESULTS / "stability" / tag(label)
    sets = {"scale": a.scale, "end_time": a.end_time, "cfl_factor": a.cfl, **params}
    cmd = [sys.executable, "-m", "sph", "run", "dam_break", "--method", method, "--out", str(out),
           "--threads", str(a.threads), "--quiet"]
    for k, v in sets.items():
        cmd += ["--set", f"{k}={json.dumps(v) if not isinstance(v, str) else v}"]
    if a.cases is None or label in a.cases or not (out / "run.json").exists():
        subprocess.run(cmd, check=True, cwd=ROOT)
    meta = json.loads((out / "run.json").read_text())
    if meta["config"]["end_time"] != a.end_time or meta["config"]["scale"] != a.scale:
        raise SystemExit(f"{out}: an earlier run with other settings; rerun it (--cases)")
    with open(out / "energy.csv") as f:
        rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]
    t_end = rows[-1]["time"]
    late = [r["kinetic_energy"] for r in rows if r["time"] >= a.end_time - 1.0 - 1e-9]
    res = {
        "case": label, "method": method, "status": meta["status"], "t_reached": t_end,
        "reason": meta["reason"], "steps": meta["steps"], "n_fluid": meta["n_fluid"],
        "max_speed": max(r["max_speed"] for r in rows), "speed_limit": meta["speed_limit"],
        "late_ke": sum(late) / len(late) if (late and meta["status"] == "completed") else
        float("nan"),
        "max_rot": max(r["rotational_energy"] for r in rows),
        "loop_seconds": meta["loop_seconds"], "command": " ".join(cmd[1:]),
    }
    print(f"{label:20s} {res['status']:9s} t={t_end:.3f} vmax={res['max_speed']:.3f} "
          f"late KE={res['late_ke']:.4g} ({res['loop_seconds']:.0f} s)", file=sys.stderr,
          flush=True)
    return res


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--scale", default="ci")
    p.add_argument("--end-time", type=float, default=10.0)
    p.add_argument("--cfl", type=float, default=1.0)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--jobs", type=int, default=1, help="runs at once")
    p.add_argument("--cases", nargs="*", default=None,
                   help="rerun only these case labels; the others are read from their "
                        "existing run directories")
    a = p.parse_args(argv)
    header = results_header("Stability at the extremes",
                            [__file__] + (argv if argv is not None else sys.argv[1:]))
    with ThreadPoolExecutor(a.jobs) as ex:
        res = list(ex.map(lambda c: run_case(*c, a), CASES))
    base = res[0]["late_ke"]
    lines = header + [
             f"Dam break (scale={a.scale}, {res[0]['n_fluid']} fluid particles), "
             f"t_end = {a.end_time:g} s, CFL factor {a.cfl:g}; late KE = mean E_kin over the "
             f"last second; speed bound {res[0]['speed_limit']:.3g} m/s", "",
             "| case | status | finite | max |v| (m/s) | late KE (J) | late KE / none | "
             "max E_rot (J) | steps | loop s |", "|---|---|---|---|---|---|---|---|---|---|"]
    for x in res:
        st = "completed" if x["status"] == "completed" else \
            f"{x['status']} at t = {x['t_reached']:.3f} s ({x['reason']})"
        rel = x["late_ke"] / base if base == base and base > 0 else float("nan")
        lines.append(f"| {x['case']} | {st} | {'yes' if x['status'] == 'completed' else 'no'} | "
                     f"{x['max_speed']:.3f} | {x['late_ke']:.4g} | {rel:.3f} | "
                     f"{x['max_rot']:.3g} | {x['steps']} | {x['loop_seconds']:.0f} |")
    text = "\n".join(lines) + "\n"
    print(text)
    atomic_write_text(RESULTS / "stability.md", text)
    atomic_write_text(RESULTS / "stability.csv", table_csv(res))
    return 0


if __name__ == "__main__":
    sys.exit(main())
