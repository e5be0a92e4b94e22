"""Snakemake script of rule update_references: rewrite reports/reference/ (sph.study.references)."""
from pathlib import Path

from sph.study import script_setup
from sph.study.plan import study_results
from sph.study.references import write_references

plan = script_setup(snakemake)  # noqa: F821
results = study_results(snakemake.config)  # noqa: F821  (results/<study>/)
m = write_references(plan, results, Path(snakemake.output[0]).parent)  # noqa: F821
print(f"{len(m['curves'])} curves written; missing: {m['missing']}")
