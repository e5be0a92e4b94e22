#!/usr/bin/env python
"""Benchmark dam break (a 1 m water cube collapsing in a closed 4 m × 3 m × 1.5 m tank, see
config/scenes/dam_break.yaml): throughput, iterations, memory, phase split.

Each configuration (scale × method × threads) runs in its own fresh child process
(`python -m sph run dam_break ...`), so every row gets its own peak resident memory: the
child is reaped with os.wait4, whose rusage belongs to that child alone (ru_maxrss, KiB on
Linux), unlike RUSAGE_CHILDREN, which is a running maximum over all children so far. A
bare interpreter forks it (LAUNCHER), since a process's ru_maxrss starts at the size of the
process that forked it.

Before the timed runs, one tiny warm-up child per method fills Numba's disk cache, so the
timed loops contain no compilation.

Writes OUT/dam_break.csv and OUT/dam_break.md (OUT = benchmarks/results by default;
`--quick` writes dam_break_quick.* instead, so a smoke check never clobbers the real table)
and keeps each child's run directory under OUT/dam_break_runs/.

    python benchmarks/dam_break.py                         # benchmark scale, none, 1 and 2 threads
    python benchmarks/dam_break.py --methods none,mp,vc --threads 2
    python benchmarks/dam_break.py --scales benchmark_20k,benchmark,benchmark_300k
    python benchmarks/dam_break.py --quick                 # 20k particles, 0.1 s: smoke check
"""
import argparse
import csv
import io
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from sph import turbulence  # noqa: E402
from sph.outputs import atomic_write_text, results_header  # noqa: E402
from sph.schema import ConfigError  # noqa: E402

from sph.simulate import PHASES  # noqa: E402

# SPlisHSPlasH 2.16 figures published with the benchmark scene (C++, OpenMP, AVX2, float32,
# Akinci boundary particles, this 2-core machine, best undisturbed run of several).
# NOT measured by this script. Keyed by our scale preset; per thread count.
REFERENCE = {
    "benchmark_20k": {"r": 0.0181, "n_fluid": 19683, "n_boundary": "85k",
                      1: dict(steps=161, loop=9.1, fps=0.35e6), 2: dict(steps=161, loop=5.0, fps=0.63e6),
                      "iters": (3.2, 3.9), "memory_mb": 77},
    "benchmark": {"r": 0.0106, "n_fluid": 97336, "n_boundary": "246k",
                  1: dict(steps=249, loop=107.3, fps=0.23e6), 2: dict(steps=249, loop=58.9, fps=0.41e6),
                  "iters": (6.5, 2.4), "memory_mb": 256},
    "benchmark_300k": {"r": 0.00735, "n_fluid": 300763, "n_boundary": "513k",
                       1: dict(steps=405, loop=502.0, fps=0.24e6), 2: dict(steps=401, loop=278.0, fps=0.43e6),
                       "iters": (7.1, 1.2), "memory_mb": 639},
}
REFERENCE_NOTES = [
    "Neighbour search took 45–49 % of a step, the density solve 19–36 %, the divergence solve "
    "9–22 %, non-pressure forces ~3 %.",
    "Repeats on the shared machine varied by up to ±25 %; compare ratios measured in one sitting.",
]

COLUMNS = ["scale", "method", "threads", "status", "n_fluid", "n_boundary", "end_time", "steps",
           "mean_density_iterations", "mean_divergence_iterations", "loop_seconds",
           "setup_seconds", "child_wall_seconds", "child_cpu_seconds", "cpu_per_wall", "fluid_particle_steps_per_second",
           "simulated_seconds_per_wall_second", "peak_memory_mb",
           "load_before", "load_after"] + [f"share_{p}" for p in PHASES] + ["share_other"] + \
          [f"seconds_{p}" for p in PHASES]


def parse_list(text, conv=str):
    return [conv(s.strip()) for s in text.split(",") if s.strip()]


def resolve_methods(names):
    """Canonical names of the known methods; unknown ones are reported and skipped."""
    out = []
    for name in names:
        try:
            canon = turbulence.canonical(name)
        except ConfigError as e:
            print(f"skipping method {name!r}: {e}", file=sys.stderr)
            continue
        if canon not in out:
            out.append(canon)
    return out


def short(method):
    inv = {v: k for k, v in turbulence.ALIASES.items() if k != "ssph"}
    return inv.get(method, method)


# Linux starts a new process's ru_maxrss at the resident size of the process that forked it
# (kept across exec), so a child of this script (~100 MB with NumPy and Numba loaded) could
# never read below that. The child is therefore forked by a bare interpreter (python -S,
# ~10 MB), which reaps it with wait4 and writes its exit status and rusage to a file.
LAUNCHER = """import os, sys
pid = os.fork()
if pid == 0:
    os.execvp(sys.argv[2], sys.argv[2:])
_, status, ru = os.wait4(pid, 0)
with open(sys.argv[1], "w") as f:
    f.write(f"{os.waitstatus_to_exitcode(status)} {ru.ru_maxrss} {ru.ru_utime + ru.ru_stime}")
"""


def run_child(args, log_path, cwd=ROOT, env=None):
    """Run argv as a child (in cwd, with env if given); returns (exit status, peak RSS in MB,
    wall s, CPU s) for it alone."""
    result = Path(f"{log_path}.rusage")
    result.unlink(missing_ok=True)
    t0 = time.perf_counter()
    with open(log_path, "wb") as log:
        rc = subprocess.call([sys.executable, "-S", "-c", LAUNCHER, str(result)] + list(args),
                             stdout=log, stderr=subprocess.STDOUT, cwd=cwd, env=env)
    wall = time.perf_counter() - t0
    if not result.is_file():
        return (rc or 1), 0.0, wall, 0.0
    code, maxrss, cpu = result.read_text().split()
    return int(code), int(maxrss) / 1024.0, wall, float(cpu)


def sph_argv(scale, method, threads, out, end_time, overrides=()):
    a = [sys.executable, "-m", "sph", "run", "dam_break", "--method", method,
         "--set", f"scale={scale}", "--out", str(out), "--threads", str(threads), "--quiet"]
    if end_time is not None:
        a += ["--set", f"end_time={end_time}"]
    for o in overrides:                        # KEY=VALUE scene overrides
        a += ["--set", o]
    return a


def loadavg():
    try:
        return "/".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:
        return ""


def measure(scale, method, threads, end_time, runs_dir, overrides=()):
    out = runs_dir / f"{scale}_{short(method)}_t{threads}"
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    load_before = loadavg()
    rc, mem, wall, cpu = run_child(sph_argv(scale, method, threads, out / "run", end_time,
                                            overrides), out / "log.txt")
    load_after = loadavg()
    row = {"scale": scale, "method": short(method), "threads": threads, "peak_memory_mb": mem,
           "child_wall_seconds": wall, "child_cpu_seconds": cpu,
           "cpu_per_wall": cpu / wall if wall > 0 else 0.0, "load_before": load_before, "load_after": load_after}
    run_json = out / "run" / "run.json"
    if rc != 0 or not run_json.is_file():
        tail = (out / "log.txt").read_text(errors="replace")[-2000:]
        print(f"  FAILED (exit {rc}); log tail:\n{tail}", file=sys.stderr)
        row["status"] = f"failed (exit {rc})"
        return row
    d = json.loads(run_json.read_text())
    loop = d["loop_seconds"]
    row.update(status=d["status"], n_fluid=d["n_fluid"], n_boundary=d["n_boundary"],
               end_time=d["config"]["end_time"], steps=d["steps"],
               mean_density_iterations=d["mean_density_iterations"],
               mean_divergence_iterations=d["mean_divergence_iterations"],
               loop_seconds=loop, setup_seconds=d["setup_seconds"],
               fluid_particle_steps_per_second=d["fluid_particle_steps_per_second"],
               simulated_seconds_per_wall_second=d["simulated_seconds_per_wall_second"])
    ph = d["phase_seconds"]
    for p in PHASES:
        row[f"seconds_{p}"] = ph.get(p, 0.0)
        row[f"share_{p}"] = 100.0 * ph.get(p, 0.0) / loop if loop > 0 else 0.0
    row["share_other"] = 100.0 - sum(row[f"share_{p}"] for p in PHASES)
    return row


def warm_up(method, runs_dir):
    """A few steps at the ci scale: fills the Numba disk cache for this method."""
    out = runs_dir / f"warmup_{short(method)}"
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    argv = sph_argv("ci", method, 1, out / "run", 0.02)
    rc, mem, wall, _ = run_child(argv, out / "log.txt")
    print(f"warm-up {short(method)}: {wall:.1f} s (exit {rc})", flush=True)


def fmt(v, spec):
    if v is None or v == "":
        return "–"
    return format(v, spec)


def table_rows(rows):
    """Rows of the printed/markdown table (our measurements)."""
    head = ["scale", "method", "thr", "n_fluid", "n_boundary", "steps", "iters dens/div",
            "loop s", "FPS/s (M)", "sim s/wall s", "peak MB", "CPU/wall", "load before→after"] + \
           [f"{p} %" for p in PHASES] + ["other %"]
    body = []
    for r in rows:
        ok = "loop_seconds" in r
        cells = [r["scale"], r["method"], str(r["threads"]),
                 fmt(r.get("n_fluid"), ","), fmt(r.get("n_boundary"), ","), fmt(r.get("steps"), "d"),
                 (f"{r['mean_density_iterations']:.2f} / {r['mean_divergence_iterations']:.2f}"
                  if ok else r.get("status", "")),
                 fmt(r.get("loop_seconds"), ".1f"),
                 fmt(r["fluid_particle_steps_per_second"] / 1e6, ".3f") if ok else "–",
                 fmt(r.get("simulated_seconds_per_wall_second"), ".4f"),
                 fmt(r.get("peak_memory_mb"), ".0f"), fmt(r.get("cpu_per_wall"), ".2f"),
                 f"{r['load_before'].split('/')[0]}→{r['load_after'].split('/')[0]}"]
        cells += [fmt(r.get(f"share_{p}"), ".1f") for p in PHASES + ["other"]]
        body.append(cells)
    return head, body


def reference_rows(scales, threads):
    head = ["fluid particles (boundary)", "r (m)", "threads", "steps",
            "iters dens/div", "loop s", "FPS/s (M)", "peak MB"]
    body = []
    for s in scales:
        ref = REFERENCE.get(s)
        if not ref:
            continue
        for t in threads:
            if t not in ref:
                continue
            x = ref[t]
            body.append([f"{ref['n_fluid']:,} ({ref['n_boundary']})", f"{ref['r']}", str(t),
                         str(x["steps"]), f"{ref['iters'][0]} / {ref['iters'][1]}",
                         f"{x['loop']:.1f}", f"{x['fps'] / 1e6:.2f}", str(ref["memory_mb"])])
    return head, body


def markdown(head, body):
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(c) + " |" for c in body]
    return "\n".join(lines)


def plain(head, body):
    widths = [max(len(h), *(len(c[i]) for c in body)) if body else len(h)
              for i, h in enumerate(head)]
    out = ["  ".join(h.rjust(w) for h, w in zip(head, widths))]
    out += ["  ".join(c.rjust(w) for c, w in zip(cells, widths)) for cells in body]
    return "\n".join(out)


def comparison(rows):
    """Our FPS / reference FPS at the same scale and thread count."""
    lines = []
    for r in rows:
        ref = REFERENCE.get(r["scale"], {}).get(r["threads"])
        if ref and "fluid_particle_steps_per_second" in r:
            ratio = r["fluid_particle_steps_per_second"] / ref["fps"]
            lines.append(f"- {r['scale']}, {r['method']}, {r['threads']} thread(s): "
                         f"{r['fluid_particle_steps_per_second'] / 1e6:.3f} M vs "
                         f"{ref['fps'] / 1e6:.2f} M → {ratio:.2f}× the reference")
    return lines


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scales", default=None,
                    help="comma list of dam_break scale presets (default: benchmark)")
    ap.add_argument("--methods", default="none",
                    help="comma list of methods, e.g. none,mp,vc (unknown ones are skipped)")
    ap.add_argument("--threads", default="1,2", help="comma list of thread counts (default 1,2)")
    ap.add_argument("--end-time", type=float, default=None,
                    help="override the simulated end time (s), e.g. for a quick check")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results"),
                    help="output directory (default benchmarks/results)")
    ap.add_argument("--quick", action="store_true",
                    help="smoke check: benchmark_20k for 0.1 s (writes dam_break_quick.*)")
    ap.add_argument("--no-warmup", action="store_true", help="skip the Numba-cache warm-up runs")
    a = ap.parse_args(argv)

    scales = parse_list(a.scales) if a.scales else (["benchmark_20k"] if a.quick else ["benchmark"])
    end_time = a.end_time if a.end_time is not None else (0.1 if a.quick else None)
    if end_time is not None and end_time <= 0:
        ap.error("--end-time must be > 0")
    try:
        threads = parse_list(a.threads, int)
    except ValueError:
        ap.error(f"--threads: expected a comma list of integers, got {a.threads!r}")
    if not threads or min(threads) < 1:
        ap.error("--threads: need at least one integer ≥ 1")
    methods = resolve_methods(parse_list(a.methods))
    if not methods:
        print("no known method to run", file=sys.stderr)
        return 2
    out = Path(a.out)
    stem = "dam_break_quick" if a.quick else "dam_break"
    runs_dir = out / f"{stem}_runs"
    runs_dir.mkdir(parents=True, exist_ok=True)

    header = results_header("Benchmark dam break",
                            [__file__] + (argv if argv is not None else sys.argv[1:]))
    load_start = loadavg()
    print(f"load average (1/5/15 min) at start: {load_start}; cores: {os.cpu_count()}", flush=True)
    if not a.no_warmup:
        for m in methods:
            warm_up(m, runs_dir)
    rows = []
    for scale in scales:
        for m in methods:
            for t in threads:
                print(f"running {scale} {short(m)} threads={t} ...", flush=True)
                row = measure(scale, m, t, end_time, runs_dir)
                rows.append(row)
                if "loop_seconds" in row:
                    print(f"  {row['steps']} steps, loop {row['loop_seconds']:.1f} s, "
                          f"{row['fluid_particle_steps_per_second'] / 1e6:.3f} M FPS/s, "
                          f"peak {row['peak_memory_mb']:.0f} MB, load {row['load_before']} → "
                          f"{row['load_after']}", flush=True)
    load_end = loadavg()

    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=COLUMNS, extrasaction="ignore", lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    atomic_write_text(out / f"{stem}.csv", buf.getvalue())

    head, body = table_rows(rows)
    rhead, rbody = reference_rows(scales, threads)
    cmp_lines = comparison(rows)
    print()
    print(plain(head, body))
    if rbody:
        print("\nSPlisHSPlasH 2.16, figures published with the benchmark scene (not measured here):")
        print(plain(rhead, rbody))
    if cmp_lines:
        print("\n" + "\n".join(cmp_lines))
    print(f"\nload average at start {load_start}, at end {load_end}")

    md = header + [
          f"Load average (1/5/15 min) at end: {load_end}.  ",
          "Each row is one fresh `python -m sph run` process; loop s is the stepping loop only; "
          "FPS/s = fluid-particle-steps per second; peak MB = the child's max resident set "
          "(includes the Python interpreter, NumPy and Numba/LLVM); phase shares are % of the "
          "loop time, `other` = loop time not inside a timed phase; CPU/wall = the child's "
          "user+system CPU seconds over its wall seconds (well below the thread count means "
          "it was starved by other load).",
          "", "## Measured (this engine)", "", markdown(head, body), ""]
    if rbody:
        md += ["## Reference: SPlisHSPlasH 2.16 — figures published with the benchmark scene, "
               "NOT measured by this script", "", markdown(rhead, rbody), ""]
        md += ["- " + n for n in REFERENCE_NOTES] + [""]
    if cmp_lines:
        md += ["## Ratio to the reference (same scale and thread count)", ""] + cmp_lines + [""]
    atomic_write_text(out / f"{stem}.md", "\n".join(md))
    print(f"wrote {out / (stem + '.csv')} and {out / (stem + '.md')}")
    return 0 if all("loop_seconds" in r for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
