"""Start-up cost of `python -m sph run` on a `ci` scene: cold (empty Numba cache: every kernel
compiled) and cached (the disk cache every later process, Snakemake jobs included, reads).

    python benchmarks/startup.py                 # dam_break at scale ci, 0.02 s simulated
    python benchmarks/startup.py --runs 7 --scene hemisphere_tunnel --method vc

Each figure is a whole child process, from start to exit (interpreter, imports, cache loading
or compilation, set-up, a few steps, output), timed here with a monotonic clock; peak memory
is the child's own (os.wait4). The cold run uses a fresh NUMBA_CACHE_DIR, so the project's
own cache is neither used nor disturbed; the cached runs then reuse that directory. Writes
benchmarks/results/startup.{csv,md} atomically.
"""
import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from sph.outputs import atomic_write_text, results_header, table_csv  # noqa: E402


def timed(cmd, env):
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    err = proc.stderr.read().decode()
    proc.stderr.close()
    code = os.waitstatus_to_exitcode(status)
    if code != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({code}):\n{err}")
    return wall, usage.ru_maxrss / 1024.0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scene", default="dam_break")
    ap.add_argument("--method", default="none")
    ap.add_argument("--end-time", default="0.02", help="simulated seconds (default 0.02)")
    ap.add_argument("--runs", type=int, default=5, help="cached runs (default 5)")
    ap.add_argument("--threads", default="2")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results"))
    a = ap.parse_args(argv)
    header = results_header(f"Start-up of `python -m sph run {a.scene} --method {a.method}` "
                            f"(scale ci, {a.end_time} s simulated, {a.threads} threads)",
                            [__file__] + (argv if argv is not None else sys.argv[1:]))
    out = Path(a.out)
    rows = []
    with tempfile.TemporaryDirectory(prefix="sph-numba-cache-") as cache, \
            tempfile.TemporaryDirectory(prefix="sph-startup-") as work:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        cmd = [sys.executable, "-m", "sph", "run", a.scene, "--method", a.method, "--set",
               "scale=ci", "--set", f"end_time={a.end_time}", "--threads", a.threads, "--quiet"]
        for k in range(a.runs + 1):
            kind = "cold" if k == 0 else "cached"
            wall, peak = timed(cmd + ["--out", str(Path(work) / f"run{k}")], env)
            rows.append({"kind": kind, "run": k, "wall_seconds": wall, "peak_mb": peak})
            print(f"{kind:6s} run {k}: {wall:6.2f} s, peak {peak:.0f} MB", flush=True)
    cold = rows[0]["wall_seconds"]
    cached = [r["wall_seconds"] for r in rows[1:]]
    md = header + [
          "| | wall s (whole process) |", "|---|---|",
          f"| cold (empty Numba cache, every kernel compiled) | {cold:.2f} |",
          f"| cached, median of {len(cached)} (min–max) | {statistics.median(cached):.2f} "
          f"({min(cached):.2f}–{max(cached):.2f}) |", ""]
    atomic_write_text(out / "startup.csv", table_csv(rows))
    atomic_write_text(out / "startup.md", "\n".join(md))
    print("\n".join(md))


if __name__ == "__main__":
    main()
