# Snakemake on a SLURM cluster (snakemake-executor-plugin-slurm):
#   snakemake --profile profiles/slurm [--configfile config/paper.yaml]
# Every rule's job is submitted with sbatch (the default target only runs beside Snakemake);
# results/<study>/ must be on a file system the nodes share, and each node needs this
# repository's environment (.venv) at the same path. On this machine,
# tools/local_slurm.sh start gives a one-node cluster to try it on.
executor: slurm
jobs: 16                        # jobs in SLURM's queue at once
retries: 2                      # a job the cluster ends (scancel, a time limit, a node failure)
                                # is resubmitted; a simulation resumes from its checkpoint
latency-wait: 60                # s a finished job's outputs may take to appear on a shared FS
rerun-incomplete: true
printshellcmds: false
# the job states come from squeue, not sacct: a cluster without an accounting database
# (tools/local_slurm.sh) has nothing for sacct to read; squeue keeps a finished job's state
# for the controller's MinJobAge (3600 s on the local cluster; the plugin needs > 120 s).
# On a cluster with accounting, `sacct` (the plugin's default) also names why a job failed.
slurm-status-command: squeue
slurm-init-seconds-before-status-checks: 5
slurm-keep-successful-logs: false
# what a job asks for unless its rule says more: the simulations ask for the threads the
# study config gives (`threads`) and a memory and time estimate from their scene
# (workflows/rules/simulate.smk, sph/study/resources.py); the others are light
default-resources:
  mem_mb: 2000
  runtime: 30                   # minutes
set-resources:
  render:                       # pyvista off screen, one subprocess per panel
    mem_mb: 4000
    runtime: 60
