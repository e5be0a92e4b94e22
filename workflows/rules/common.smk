# Validate the config (before any job starts), plan the runs, name the targets.
import os
import sys
from pathlib import Path

from snakemake.exceptions import WorkflowError

sys.path.insert(0, str(workflow.basedir))  # the sph package beside the Snakefile

from sph.outputs import engine_hash  # noqa: E402
from sph.schema import ConfigError  # noqa: E402
from sph.scenes.loader import SCENES_DIR  # noqa: E402
from sph.study.jobs import run_document  # noqa: E402
from sph.study.plan import (RENDER_SCENE, REPORT_GROUPS, SWEEPS, VARIANTS, entry_id, figure_specs,  # noqa: E402
                            load_run_scene, study_results, validate_config)
from sph.study.resources import estimate  # noqa: E402
from sph.study.sweeps import TURBULENCE_REFERENCE as TURBULENCE_CURVE, TURBULENCE_SPECTRA  # noqa: E402

try:
    # sph.study.config_schema (defaults filled in place), then the plan; the scenes are
    # checked (and resolved) once, by the Snakemake process that plans the DAG: a job that
    # Snakemake starts for one rule (a cluster job, a subprocess) does not check them again
    PLAN = validate_config(config, check=workflow.is_main_process)
except ConfigError as e:
    raise WorkflowError(f"config: {e}")

REPO = Path(workflow.basedir)
STUDY = config["study"]
RESULTS = study_results(config)   # results/<study>/: two studies never share a file
LOGS = f"logs/{STUDY}"
RUN_PATTERN = r"(runs|checks/[a-z_]+)/[^/]+/[^/]+/[^/]+"
REPORTS = REPO / "reports"
STUDY_RUNS = [r for r in PLAN.runs.values() if r.group in REPORT_GROUPS]
REFERENCE_RUNS = PLAN.group("reference")
REF_DIR = Path(config["references"]["dir"])
REF_DIR = REF_DIR if REF_DIR.is_absolute() else REPO / REF_DIR
SCENES = [s["name"] for s in config["scenes"]]


ENGINE_HASH = engine_hash(SCENES_DIR)   # reference runs rerun when the engine or a scene changes


def plan_run(run):
    try:
        return PLAN.runs[run]
    except KeyError:
        raise WorkflowError(f"{RESULTS}/{run}: not a run of this study's plan")


def resolved_scene(run):
    """The run's resolved scene (checked when the plan was made)."""
    return load_run_scene(plan_run(run), PLAN)


def run_job_document(run):
    """What the run's simulate job reads (sph.study.jobs.run_document)."""
    return run_document(plan_run(run), resolved_scene(run))


def run_estimate(run):
    """A simulation job's cluster request {mem_mb, runtime_min, ...} (sph.study.resources);
    the scene is resolved where the plan did not (a job's own process)."""
    return estimate(resolved_scene(run), config["threads"])


def run_files(runs, name="run.json"):
    return [f"{RESULTS}/{r.path}/{name}" for r in runs]


def scene_file(wildcards):
    return str(Path(SCENES_DIR) / f"{plan_run(wildcards.run).scene}.yaml")


def figure_outputs():
    """key -> path of every matplotlib figure (figures.smk's `plots`; sph.study.plan)."""
    return {s.key: f"{RESULTS}/figures/{s.file}" for s in figure_specs(PLAN)}


RENDERS = list(RENDER_SCENE)
# the tables, figures and report rerun when the study code that makes them changes
# (the simulations do not: they depend on the engine, the scene and the run's parameters)
STUDY_CODE = sorted(str(p) for p in (REPO / "sph" / "study").glob("*.py"))


def render_inputs(wildcards, name="run.json"):
    scene = config["figures"][RENDER_SCENE[wildcards.fig]]
    return run_files(PLAN.study(scene), name)


def sweep_inputs(variant, sweep=None):
    """The tables and figures of the sweeps' given variant (those with runs):
    {"tables": [...], "figures": [...]}."""
    tables, figures = [], []
    for s in ([sweep] if sweep else SWEEPS):
        cfg = config[s][variant]
        if not (cfg["enabled"] and PLAN.group(f"{s}_{variant}")):
            continue
        tables.append(f"{RESULTS}/tables/{s}_{variant}.csv")
        figures += [f"{RESULTS}/figures/{s}_{variant}_{entry_id(sc)}.png" for sc in cfg["scenes"]]
    return {"tables": tables, "figures": figures}


def turbulence_runs(variant):
    """The trade-off variant's 3-D Taylor–Green runs (their frames give the spectra table)."""
    return [r for r in PLAN.group(f"tradeoff_{variant}") if r.scene == "taylor_green_3d"]


def spectra_input(wildcards):
    """A trade-off figure's spectra table: only the 3-D Taylor–Green entry's figure reads it."""
    if wildcards.sweep != "tradeoff":
        return []
    scene = next(sc["name"] for sc in config["tradeoff"][wildcards.variant]["scenes"]
                 if entry_id(sc) == wildcards.entry)
    return [f"{RESULTS}/tables/tradeoff_{wildcards.variant}_spectra.csv"] \
        if scene == "taylor_green_3d" else []


def get_final_output():
    return [f"{RESULTS}/report/index.html"]
