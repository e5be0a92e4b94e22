"""Snakemake script of rule sweep_table: one sweep variant's tidy table (sph.study.sweeps)."""
from sph.study import script_setup
from sph.study.collect import write_csv
from sph.study.sweeps import extremes_table, tradeoff_table

plan = script_setup(snakemake)  # noqa: F821
w = snakemake.wildcards  # noqa: F821
make = tradeoff_table if w.sweep == "tradeoff" else extremes_table
table = make(plan, "results", w.variant)
print(table.to_string(max_cols=12), flush=True)
write_csv(snakemake.output[0], table)  # noqa: F821
