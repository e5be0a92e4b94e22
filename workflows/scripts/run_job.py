"""Snakemake script of rule simulate: one run, written atomically (sph.study.jobs)."""
from pathlib import Path

from sph.study import script_setup
from sph.study.jobs import run_job

script_setup(snakemake)  # noqa: F821  (log, Numba threads)
run_job(snakemake.params.run, Path(snakemake.output.meta).parent,  # noqa: F821
        threads=snakemake.threads,  # noqa: F821
        checkpoint_minutes=snakemake.config["checkpoint_minutes"])  # noqa: F821
