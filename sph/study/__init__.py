"""The reproduction study: plan the runs from a workflow config, run one job atomically,
collect tidy tables, draw figures and renders, judge the paper's claims, write the report.

Every public function here is what one thin script in workflows/scripts/ calls; the
Snakemake rules only wire files together.
"""


def script_setup(smk, plan=True):
    """What every workflow script does first: send stdout/stderr to the rule's log, set
    Numba's thread count to the rule's threads (Snakemake sets only OMP_NUM_THREADS), and
    return the plan rebuilt from the (already validated) config (None with plan=False)."""
    import sys
    import time

    if smk.log:
        log = open(smk.log[0], "a", buffering=1)   # a resumed job keeps the log
        sys.stdout = sys.stderr = log
    import numba
    n = max(1, min(int(smk.threads), numba.config.NUMBA_NUM_THREADS))
    numba.set_num_threads(n)
    print(f"[{time.strftime('%H:%M:%S')}] rule {smk.rule}: {n} Numba thread(s); "
          f"output {list(smk.output)}", flush=True)
    if not plan:
        return None
    from .plan import build_plan
    return build_plan(smk.config, check=False)
