"""The study through a real SLURM: tools/local_slurm.sh starts a one-node cluster (slurm-wlm
and munge from Debian's packages, installed when missing), the tiny study runs through
Snakemake's SLURM executor (profiles/slurm), and its outputs equal the local run's.

- every run's energy.csv equals, byte for byte, the same run's from the local tiny study
  (the session's `study` fixture, 2 local cores), and the claims have the same verdicts;
- a simulation cancelled with scancel midway is resubmitted by Snakemake (the profile's
  retries), resumes from its checkpoint, and ends with the uninterrupted curve.

Skipped only where the packages cannot be installed (no root, no package source) or the
machine has a SLURM configuration of its own; the test starts the cluster and stops it again. About 6 minutes on 2 cores: each job starts two
Snakemake processes (the batch script's and its job step's), ~5 s before the run begins.
"""
import json
import os
import subprocess
import sys

import pytest

from conftest import (CI_CONFIG, HANG_TIMEOUT, RESUME_CONFIG, RESUME_RUN, ROOT, snakemake,
                      uninterrupted_resume_curve, wait_for_checkpoint)

SCRIPT = ROOT / "tools" / "local_slurm.sh"
PROFILE = ROOT / "profiles" / "slurm"

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def cluster():
    start = subprocess.run(["bash", str(SCRIPT), "start"], capture_output=True, text=True,
                           timeout=HANG_TIMEOUT)
    # skipped only where the packages cannot be installed, or where the machine has a SLURM
    # of its own, which the script never touches
    if start.returncode != 0 and any(why in start.stderr for why in (
            "could not install", "run as root to install", "a SLURM configuration of its own")):
        pytest.skip(f"no local SLURM on this machine: {start.stderr.strip()}")
    assert start.returncode == 0, start.stdout + start.stderr
    status = subprocess.run(["bash", str(SCRIPT), "status"], capture_output=True, text=True)
    assert status.returncode == 0 and "idle" in status.stdout, status.stdout
    yield
    stop = subprocess.run(["bash", str(SCRIPT), "stop"], capture_output=True, text=True,
                          timeout=HANG_TIMEOUT)
    assert stop.returncode == 0, stop.stdout + stop.stderr


def squeue(*args):
    out = subprocess.run(["squeue", "-h", "--states=all", *args], capture_output=True,
                         text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    return [line.split("|") for line in out.stdout.split()]


def energy_files(results):
    return sorted(p.relative_to(results) for p in results.rglob("energy.csv")
                  if "tables" not in p.parts)


# The one-node cluster answers at once: the first status check 1 s after a submission, not the
# profile's 5 s (the plugin adds 10 s to each check that finds no job finished).
FAST_CHECKS = ["--slurm-init-seconds-before-status-checks", "1"]

# The tiny study less its trade-off sweep (13 of its 54 jobs; the extremes sweep's jobs run
# the same sweep rules through sbatch): a cluster job costs ~8 s of Snakemake start-up.
NO_TRADEOFF = "tradeoff: {small: {enabled: false}}\n"


def test_tiny_study_through_slurm_equals_the_local_run(cluster, study, tmp_path):
    local = study[0] / "results" / "ci"
    work = tmp_path / "cluster"
    cfg = tmp_path / "no_tradeoff.yaml"
    cfg.write_text(NO_TRADEOFF)
    res = snakemake(work, "--profile", str(PROFILE), *FAST_CHECKS, "--configfile",
                    str(CI_CONFIG), str(cfg))
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-5000:]
    log = res.stdout + res.stderr
    # every job but the default target went through sbatch, each rule's at least once
    submitted = log.count("has been submitted with SLURM jobid")
    for rule in ("simulate", "readings", "collect", "claims", "plots", "render", "report",
                 "sweep_table", "sweep_figure"):
        assert f"rule {rule}:" in log and f"rule_{rule}" in log, rule
    assert "localrule simulate" not in log
    results = work / "results" / "ci"
    files = energy_files(results)
    assert files == [f for f in energy_files(local) if "tradeoff_small" not in f.parts]
    assert len(files) >= 25
    assert submitted >= len(files) + 9, submitted
    differ = [str(f) for f in files if (results / f).read_bytes() != (local / f).read_bytes()]
    assert not differ, differ
    # the claims: the same verdicts; the same evidence but claim 6's (CPU time)
    ours = json.loads((results / "tables" / "claims.json").read_text())
    theirs = json.loads((local / "tables" / "claims.json").read_text())
    assert [c["verdict"] for c in ours] == [c["verdict"] for c in theirs]
    assert [c["evidence"] for c in ours if c["id"] != 6] == \
        [c["evidence"] for c in theirs if c["id"] != 6]
    assert (results / "report" / "index.html").stat().st_size > 10_000


def test_cancelled_job_is_resubmitted_and_resumes(cluster, tmp_path):
    """scancel a simulation job once its checkpoint holds a step; Snakemake resubmits it
    (retries), it resumes there, and the curve is the uninterrupted run's."""
    cfg = tmp_path / "cancel.yaml"
    cfg.write_text(RESUME_CONFIG)
    run = RESUME_RUN
    target = f"results/ci/{run}/energy.csv"
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    work = tmp_path / "work"
    proc = subprocess.Popen([sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile"),
                             "--directory", str(work), target, "--profile", str(PROFILE),
                             *FAST_CHECKS,
                             "--configfile", str(CI_CONFIG), str(cfg)],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
    ckpt = work / "results" / "ci" / run / ".partial" / "checkpoint.npz"
    assert wait_for_checkpoint(proc, ckpt), "the workflow ended before the job could be cancelled"
    running = [j for j, state, comment in squeue("-o", "%i|%T|%k")
               if state == "RUNNING" and "dam_break_none_baseline" in comment]
    assert len(running) == 1, squeue("-o", "%i|%T|%k")
    cancel = subprocess.run(["scancel", running[0]], capture_output=True, text=True)
    assert cancel.returncode == 0, cancel.stderr
    out, _ = proc.communicate(timeout=HANG_TIMEOUT)
    assert proc.returncode == 0, out[-5000:]
    states = {j: state for j, state in squeue("-o", "%i|%T")}
    assert states[running[0]] == "CANCELLED", states
    assert f"SLURM-job '{running[0]}' failed, SLURM status is: 'CANCELLED'" in out
    log = (work / "logs" / "ci" / "simulate" / f"{run}.log").read_text()
    assert "resuming from its checkpoint" in log, log[-2000:]
    meta = json.loads((work / "results" / "ci" / run / "run.json").read_text())
    assert meta["resumed"] == 1 and meta["status"] == "completed"
    assert (work / target).read_bytes() == uninterrupted_resume_curve(tmp_path / "ref")
