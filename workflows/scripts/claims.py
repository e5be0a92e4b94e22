"""Snakemake script of rule claims: judge the paper's claims (sph.study.claims)."""
from sph import outputs
from sph.study import script_setup
from sph.study.plan import study_results
from sph.study.claims import evaluate_files

plan = script_setup(snakemake)  # noqa: F821
results = study_results(snakemake.config)  # noqa: F821  (results/<study>/)
i = snakemake.input  # noqa: F821
claims = evaluate_files(plan, i.energy, i.runs, i.surface, results)
for c in claims:
    print(f"claim {c['id']}: {c['verdict']}: {c['evidence']}")
outputs.atomic_write_json(snakemake.output[0], claims)  # noqa: F821
