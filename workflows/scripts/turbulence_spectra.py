"""Snakemake script of rule turbulence_spectra: E(k) at every frame of a trade-off variant's
3-D Taylor–Green runs (sph.study.sweeps.turbulence_spectra)."""
from sph.study import script_setup
from sph.study.collect import write_csv
from sph.study.plan import study_results
from sph.study.sweeps import turbulence_spectra

plan = script_setup(snakemake)  # noqa: F821
results = study_results(snakemake.config)  # noqa: F821  (results/<study>/)
table = turbulence_spectra(plan, results, snakemake.wildcards.variant)  # noqa: F821
print(f"{table['path'].nunique()} run(s), {table.groupby('path')['time'].nunique().sum()} "
      "frame spectra", flush=True)
write_csv(snakemake.output[0], table)  # noqa: F821
