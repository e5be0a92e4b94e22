"""One scene's run under two commits, side by side: what a change costs or saves.

The base commit is checked out into a git worktree (benchmarks/results/ab_<commit>/, ignored
by git); the working tree is the head. Each round runs `python -m sph run` once in each tree,
the order swapped every round, so drift on a shared machine falls on both alike. Each tree
keeps its own Numba cache, filled by a short warm-up run first. Per variant: the median and
range of the loop time and of the neighbour phase, the steps, the peak memory, and whether
the energy curves of the two trees are the same bytes (a speed change should keep them).

    python benchmarks/ab_commits.py --base 88dbf61 --scene taylor_green_3d \\
        --set scale=default --set end_time=2 --threads 1,2 --repeats 3 --name periodic_search
writes benchmarks/results/NAME.md (and NAME.csv).
"""
import argparse
import csv
import hashlib
import io
import json
import shutil
import statistics
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent))

from dam_break import parse_list, run_child  # noqa: E402  (the bare-interpreter child runner)
from sph.outputs import atomic_write_text, results_header  # noqa: E402

ROOT = HERE.parent
RESULTS = HERE / "results"


def worktree(commit):
    """A checkout of commit under benchmarks/results/ab_<short sha> (made once)."""
    sha = subprocess.check_output(["git", "rev-parse", "--short=10", commit], cwd=ROOT,
                                  text=True).strip()
    path = RESULTS / f"ab_{sha}"
    if not (path / "sph").is_dir():
        subprocess.run(["git", "worktree", "add", "--force", "--detach", str(path), sha],
                       cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
    return sha, path


def run_in(tree, argv, log_path):
    """python -m sph ... with tree's sph imported; (exit status, peak MB, wall s)."""
    rc, mem, wall, _ = run_child([sys.executable, "-m", "sph", *argv], log_path, cwd=tree,
                                 env={"PYTHONPATH": str(tree), "PATH": "/usr/bin:/bin"})
    return rc, mem, wall


def one_run(label, tree, a, threads, out):
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    argv = ["run", a.scene, "--method", a.method, "--out", str(out / "run"), "--threads",
            str(threads), "--quiet"] + [x for s in a.set for x in ("--set", s)]
    rc, mem, wall = run_in(tree, argv, out / "log.txt")
    meta_path = out / "run" / "run.json"
    if rc != 0 or not meta_path.is_file():
        sys.exit(f"{label}: exit {rc}; see {out / 'log.txt'}")
    meta = json.loads(meta_path.read_text())
    curve = hashlib.sha256((out / "run" / "energy.csv").read_bytes()).hexdigest()
    return {"variant": label, "threads": threads, "status": meta["status"],
            "n_fluid": meta["n_fluid"], "steps": meta["steps"],
            "loop_seconds": meta["loop_seconds"],
            "neighbors_seconds": meta["phase_seconds"].get("neighbors", 0.0),
            "peak_memory_mb": mem, "wall_seconds": wall, "energy_sha256": curve}


def summary(rows, threads, label):
    got = [r for r in rows if r["threads"] == threads and r["variant"] == label]
    loop = [r["loop_seconds"] for r in got]
    nb = [r["neighbors_seconds"] for r in got]
    return {"median": statistics.median(loop), "lo": min(loop), "hi": max(loop),
            "nb": statistics.median(nb), "steps": got[0]["steps"],
            "mem": statistics.median(r["peak_memory_mb"] for r in got),
            "curves": {r["energy_sha256"] for r in got}}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--base", required=True, help="the commit to compare against (git rev)")
    p.add_argument("--scene", default="taylor_green_3d")
    p.add_argument("--method", default="none")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="scene override for both trees (repeatable)")
    p.add_argument("--threads", default="1,2", help="comma list of thread counts")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--name", default="ab_commits", help="results file name (no extension)")
    a = p.parse_args(argv)
    head = results_header(f"A/B: {a.scene} at {a.base} against the working tree",
                          [sys.argv[0]] + (argv if argv is not None else sys.argv[1:]))
    sha, base_tree = worktree(a.base)
    trees = [(f"base {sha}", base_tree), ("head", ROOT)]
    runs = RESULTS / f"{a.name}_runs"
    for label, tree in trees:                 # fill each tree's Numba cache
        warm = a.set + ["end_time=0.05"]
        one_run(label, tree, argparse.Namespace(**{**vars(a), "set": warm}), 1,
                runs / f"warmup_{label.split()[0]}")
    rows = []
    for threads in parse_list(a.threads, int):
        for rep in range(a.repeats):
            order = trees if rep % 2 == 0 else trees[::-1]
            for label, tree in order:
                row = one_run(label, tree, a, threads,
                              runs / f"{label.split()[0]}_t{threads}_{rep}")
                row["round"] = rep
                rows.append(row)
                print(f"t{threads} round {rep} {label:16s} loop {row['loop_seconds']:.2f} s  "
                      f"neighbours {row['neighbors_seconds']:.2f} s  {row['steps']} steps  "
                      f"{row['peak_memory_mb']:.0f} MB", flush=True)
    lines = head + [f"Scene `{a.scene}`, method `{a.method}`, overrides "
                    f"{', '.join(f'`{s}`' for s in a.set) or 'none'}; {a.repeats} rounds "
                    "per thread count, the two trees alternated.", "",
                    "| threads | variant | steps | loop (s), median (min–max) | neighbours (s) "
                    "| peak memory (MB) | base / head loop |",
                    "|---|---|---|---|---|---|---|"]
    for threads in parse_list(a.threads, int):
        b = summary(rows, threads, trees[0][0])
        h = summary(rows, threads, "head")
        for label, s in ((trees[0][0], b), ("head", h)):
            ratio = f"{b['median'] / h['median']:.2f}×" if label == "head" else ""
            lines.append(f"| {threads} | {label} | {s['steps']} | {s['median']:.2f} "
                         f"({s['lo']:.2f}–{s['hi']:.2f}) | {s['nb']:.2f} | {s['mem']:.0f} "
                         f"| {ratio} |")
        same = b["curves"] == h["curves"] and len(b["curves"]) == 1
        lines.append(f"| {threads} | energy curves | | "
                     f"{'the same bytes in every run of both trees' if same else 'DIFFER'} "
                     "| | | |")
    text = "\n".join(lines) + "\n"
    print(text)
    atomic_write_text(RESULTS / f"{a.name}.md", text)
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(rows[0]))
    w.writeheader()
    w.writerows(rows)
    atomic_write_text(RESULTS / f"{a.name}.csv", buf.getvalue())


if __name__ == "__main__":
    main()
