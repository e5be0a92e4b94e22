"""Snakemake script of rule simulate: one run, written atomically (sph.study.jobs). It reads
its params.job (the run and its resolved scene) and nothing else: no plan, no scene file."""
from pathlib import Path

from sph.study import script_setup
from sph.study.jobs import run_job

script_setup(snakemake, plan=False)  # noqa: F821  (log, Numba threads)
run_job(snakemake.params.job, Path(snakemake.output.meta).parent,  # noqa: F821
        threads=snakemake.threads,  # noqa: F821
        checkpoint_minutes=snakemake.params.checkpoint_minutes)  # noqa: F821
