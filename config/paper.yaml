# The paper's scale: `snakemake --cores N --configfile config/paper.yaml` (merged over
# config/config.yaml; only what differs is here). Each scene's `paper` preset holds the
# paper's resolution: r = 0.1 m and 94 k particles/s for the hemisphere tunnel, r = 0.08 m
# for the falling blocks (docs/methods.md §5). Hours on a laptop: meant for a workstation
# or a cluster (README: SLURM executor), e.g. with `--set-threads simulate=8`.
scale: paper
threads: 4                  # Numba threads per simulation job (capped by --cores)

renders:
  window_size: [960, 600]
  point_size: 3.0

figures:
  dpi: 150

checks:
  radius:                   # the rigid-rotation loss at finer radii too
    scale: paper
    radii: [0.04, 0.02, 0.01]
    overrides: {end_time: 2.0}
