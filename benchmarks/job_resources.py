"""How well a simulation job's cluster request (sph/study/resources.py) covers what its run used.

    .venv/bin/python benchmarks/job_resources.py results/default [results/paper ...]

Reads every finished run of the given study folders (run.json: the resolved scene, steps,
setup and loop seconds, loop CPU seconds, peak resident memory) and sets each against the
estimate its job asks for: the particles and steps the estimate assumes against the run's,
the CPU seconds per particle-step behind CPU_SECONDS_PER_PARTICLE_STEP, and the headroom
(request / use) of time and memory. A headroom below 1 is a job SLURM would have ended.
Prints a Markdown table per scene and scale and writes benchmarks/results/job_resources.md.
"""
import argparse
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from sph.outputs import atomic_write_text, git_commit, host  # noqa: E402
from sph.study import resources  # noqa: E402


def rows(folders):
    for folder in folders:
        for meta_path in sorted(Path(folder).rglob("run.json")):
            if ".partial" in meta_path.parts:
                continue
            meta = json.loads(meta_path.read_text())
            scene = meta["config"]
            est = resources.estimate(scene, meta["threads"])
            wall = meta["setup_seconds"] + meta["loop_seconds"]
            yield {
                "scene": meta["scene"], "scale": scene.get("scale", "?"),
                "status": meta["status"], "threads": meta["threads"],
                "particles": est["fluid"] + est["boundary"], "steps_est": est["steps"],
                "steps": meta["steps"],
                "cpu_per_particle_step": meta["loop_cpu_seconds"]
                / ((est["fluid"] + est["boundary"]) * est["steps"]),
                "wall_s": wall, "runtime_min": est["runtime_min"],
                "time_headroom": est["runtime_min"] * 60 / wall,
                "rss_mb": meta["peak_rss_mb"], "mem_mb": est["mem_mb"],
                "mem_headroom": est["mem_mb"] / meta["peak_rss_mb"],
            }


def table(items):
    groups = {}
    for r in items:
        groups.setdefault((r["scene"], r["scale"]), []).append(r)
    lines = ["| scene | scale | runs | particles | steps / estimate (max) | CPU s per "
             "particle-step (max) | longest run (s) | its request (min) | time headroom (smallest) "
             "| peak memory (MB, max) | request (MB) | memory headroom (smallest) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for (scene, scale), rs in sorted(groups.items()):
        longest = max(rs, key=lambda r: r["wall_s"])
        lines.append(
            f"| {scene} | {scale} | {len(rs)} | {max(r['particles'] for r in rs):,} "
            f"| {max(r['steps'] / r['steps_est'] for r in rs):.2f} "
            f"| {max(r['cpu_per_particle_step'] for r in rs):.2e} "
            f"| {longest['wall_s']:.0f} | {longest['runtime_min']} "
            f"| {min(r['time_headroom'] for r in rs):.1f} "
            f"| {max(r['rss_mb'] for r in rs):.0f} | {max(r['mem_mb'] for r in rs)} "
            f"| {min(r['mem_headroom'] for r in rs):.2f} |")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("folders", nargs="+", help="study results folders (results/<study>)")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "job_resources.md"))
    args = ap.parse_args()
    items = list(rows(args.folders))
    if not items:
        sys.exit("no run.json under " + ", ".join(args.folders))
    worst_t = min(items, key=lambda r: r["time_headroom"])
    worst_m = min(items, key=lambda r: r["mem_headroom"])
    h = host()
    text = (f"# Job resources: request against use\n\n"
            f"`python benchmarks/job_resources.py {' '.join(args.folders)}` at "
            f"{git_commit()}, {h.get('cpu')} ({h.get('cores')} cores), "
            f"{time.strftime('%Y-%m-%d')}; {len(items)} runs.\n\n"
            f"Constants (sph/study/resources.py): {resources.CPU_SECONDS_PER_PARTICLE_STEP:g} "
            f"CPU s per particle-step, ×{resources.TIME_MARGIN:g} time margin, "
            f"{resources.STARTUP_MINUTES:g} min start-up; memory "
            f"{resources.BASE_MEMORY_MB:g} MB + {resources.BYTES_PER_FLUID_PARTICLE:g} B per "
            f"fluid and {resources.BYTES_PER_BOUNDARY_PARTICLE:g} B per boundary particle, "
            f"×{resources.MEMORY_MARGIN:g}.\n\n"
            f"{table(items)}\n\n"
            f"Smallest time headroom: {worst_t['time_headroom']:.1f} ({worst_t['scene']}, "
            f"{worst_t['wall_s']:.0f} s against {worst_t['runtime_min']} min); smallest memory "
            f"headroom: {worst_m['mem_headroom']:.2f} ({worst_m['scene']}, "
            f"{worst_m['rss_mb']:.0f} MB against {worst_m['mem_mb']} MB). Wall time is the "
            f"run's setup and loop; a job adds Snakemake's start (a few seconds).\n")
    print(text)
    atomic_write_text(Path(args.out), text)


if __name__ == "__main__":
    main()
