"""What a simulation job asks a cluster for: memory and run time, estimated from its scene.

The estimate rests on two numbers the scene fixes before it runs:
- particles N = fluid (the initial blocks, plus every layer an inflow can emit by end_time)
  + boundary particles (each solid's sampled sheets), as the engine allocates them;
- steps S = end_time / Δt_est with Δt_est the engine's own CFL rule (sph.simulate
  time_step) at the reference speed v_ref = √(v0² + 2|g|H) (sph.guards): the fastest a
  particle moves if it starts at the larger of the initial and inflow speed and falls the
  height H that the fluid and solids span. The default study's runs took 0.7-1.6 S steps
  (the most: VC runs on the tunnel that outran v_ref); the time margin covers it.

The constants below rest on the default study's 158 runs (AMD EPYC, 2 cores, 1 thread per
job; `benchmarks/job_resources.py`, benchmarks/results/job_resources.md): their loop CPU
seconds per estimated particle-step were at most 5.0e-7 at the default scale (the tunnel)
and up to 4e-5 on runs of a few seconds, where compiling dominates; the paper-scale
tunnel's 630-781 s of loop on 2 threads is about 1.1e-6. Peak memory was 205-398 MB, the
interpreter and the compiler most of it; the benchmark dam break (97 k fluid and 246 k
boundary particles) peaks at 256 MB (benchmarks/results/dam_break.md), under 600 B per fluid
particle above the interpreter, so the per-particle terms below are generous. A job that exceeds its request is ended by the
cluster with the resource named (SLURM state TIMEOUT, or "exceeded memory limit" in the
SLURM log); a time limit leaves a checkpoint that the resubmitted job resumes.
"""
import json
import math
from functools import lru_cache

# CPU seconds per particle-step of the estimate (N × S): above the largest measured at scale
# (5.0e-7 default, ~1.1e-6 paper; see the module docstring)
CPU_SECONDS_PER_PARTICLE_STEP = 2.0e-6
# a job's fixed cost: interpreter, imports, loading the Numba cache (cold: compiling), frames
STARTUP_MINUTES = 3.0
TIME_MARGIN = 3.0            # × the estimate: the estimate is from one machine's throughput
# resident memory: the interpreter with numba, numpy and pandas loaded, plus bytes per
# allocated fluid particle (its fields, the neighbour lists, the model's arrays) and per
# boundary particle (position, volume, its cell list)
BASE_MEMORY_MB = 400.0       # the largest measured process of a small run: 398 MB
BYTES_PER_FLUID_PARTICLE = 3000.0
BYTES_PER_BOUNDARY_PARTICLE = 300.0
MEMORY_MARGIN = 1.5


def particle_counts(scene):
    """(fluid capacity, boundary particles) the engine allocates for a resolved scene."""
    return _counts(json.dumps(_geometry(scene), sort_keys=True))


def _geometry(scene):
    keys = ("particle_radius", "boundary_spacing", "fluid_blocks", "boundaries", "emitter",
            "end_time")
    return {k: scene[k] for k in keys}


@lru_cache(maxsize=256)
def _counts(geometry_json):
    from ..boundary.sampling import sample_shape
    from ..scenes.build import fluid_lattice
    from ..scenes.emitter import Emitter
    g = json.loads(geometry_json)
    r = g["particle_radius"]
    fluid = sum(len(fluid_lattice(block, 2 * r)) for block in g["fluid_blocks"])
    if g["emitter"]["enabled"]:
        fluid += Emitter(g["emitter"], 2 * r).capacity(g["end_time"])
    s = g["boundary_spacing"] * r
    boundary = sum(len(sample_shape(shape, s, 4 * r)[0]) for shape in g["boundaries"])
    return fluid, boundary


def reference_speed(scene):
    """v_ref (m/s) from the scene table alone (sph.guards.reference_speed on the built state)."""
    g = math.sqrt(sum(c * c for c in scene["gravity"]))
    ys = [y for table in scene["fluid_blocks"] + scene["boundaries"] for y in _y_extent(table)]
    height = (max(ys) - min(ys)) if ys else 0.0
    v0 = max([math.sqrt(sum(c * c for c in b["velocity"])) for b in scene["fluid_blocks"]],
             default=0.0)
    if scene["emitter"]["enabled"]:
        v0 = max(v0, scene["emitter"]["speed"])
    iv = scene["initial_velocity"]
    if iv["type"] == "taylor_green":
        v0 = max(v0, iv["amplitude"])
    elif iv["type"] == "rigid_rotation":        # |ω| × the farthest corner of a block
        om = math.sqrt(sum(c * c for c in iv["angular_velocity"]))
        for b in scene["fluid_blocks"]:
            far = (math.sqrt(sum(max(abs(lo - c), abs(hi - c)) ** 2
                                 for lo, hi, c in zip(b["min"], b["max"], iv["center"])))
                   if "min" in b else b["radius"] + math.dist(b["center"], iv["center"]))
            v0 = max(v0, om * far)
    return max(math.sqrt(v0 * v0 + 2 * g * height), 1e-3)


def _y_extent(table):
    """The heights a block or solid spans: a box's corners, a cylinder's base centre to
    base + height, a sphere's centre ± radius (a hemisphere's dome points up from its base)."""
    if "min" in table:
        return [table["min"][1], table["max"][1]]
    c = table["center"][1]
    if "height" in table:
        return [c, c + table["height"]]
    return [c if table["type"] == "hemisphere" else c - table["radius"], c + table["radius"]]


def step_estimate(scene):
    """Steps to end_time at the CFL step of v_ref (sph.simulate.Simulation.time_step)."""
    if scene["fixed_time_step"] > 0:
        dt = scene["fixed_time_step"]
    else:
        d = 2 * scene["particle_radius"]
        dt = min(scene["max_time_step"], scene["cfl_factor"] * 0.4 * d / reference_speed(scene))
        if scene["viscosity"] > 0:
            dt = min(dt, 0.125 * d * d / scene["viscosity"])
    return int(math.ceil(scene["end_time"] / dt))


def estimate(scene, threads=1):
    """{particles, steps, mem_mb, runtime_min} a job of this resolved scene asks for."""
    fluid, boundary = particle_counts(scene)
    particles = fluid + boundary
    steps = step_estimate(scene)
    cpu = CPU_SECONDS_PER_PARTICLE_STEP * particles * steps
    runtime = STARTUP_MINUTES + TIME_MARGIN * cpu / max(1, threads) / 60.0
    mem = MEMORY_MARGIN * (BASE_MEMORY_MB + (BYTES_PER_FLUID_PARTICLE * fluid
                                             + BYTES_PER_BOUNDARY_PARTICLE * boundary) / 2**20)
    return {"fluid": fluid, "boundary": boundary, "steps": steps,
            "mem_mb": int(math.ceil(mem)), "runtime_min": int(math.ceil(runtime))}
