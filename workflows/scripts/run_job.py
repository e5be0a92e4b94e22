"""Snakemake script of rule simulate: one run, written atomically (sph.study.jobs). It reads
its params.job (the run and its resolved scene) and nothing else: no plan, no scene file."""
from pathlib import Path

from sph.study import script_setup
from sph.study.jobs import run_job

script_setup(snakemake, plan=False)  # noqa: F821  (log, Numba threads)
res = snakemake.resources  # noqa: F821
# what a cluster gave the job: a run over it is ended by the cluster (time: SIGTERM, then a
# checkpoint here; memory: killed, "exceeded memory limit" in the SLURM log)
print(f"requested {getattr(res, 'mem_mb', '?')} MB and {getattr(res, 'runtime', '?')} min "
      "(sph/study/resources.py)", flush=True)
run_job(snakemake.params.job, Path(snakemake.output.meta).parent,  # noqa: F821
        threads=snakemake.threads,  # noqa: F821
        checkpoint_minutes=snakemake.params.checkpoint_minutes)  # noqa: F821
