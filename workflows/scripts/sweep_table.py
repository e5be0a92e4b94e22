"""Snakemake script of rule sweep_table: one sweep variant's tidy table (sph.study.sweeps)."""
import json

from sph.study import script_setup
from sph.study.plan import study_results
from sph.study.collect import write_csv
from sph.study.sweeps import extremes_table, tradeoff_table

plan = script_setup(snakemake)  # noqa: F821
results = study_results(snakemake.config)  # noqa: F821  (results/<study>/)
w = snakemake.wildcards  # noqa: F821
if w.sweep == "tradeoff":
    table = tradeoff_table(plan, results, w.variant)
else:
    mp = json.loads(open(snakemake.input.mp_step_limit).read())  # noqa: F821
    table = extremes_table(plan, results, w.variant, mp["curl_max_r"])
print(table.to_string(max_cols=12), flush=True)
write_csv(snakemake.output[0], table)  # noqa: F821
