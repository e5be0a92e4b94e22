# The paper's scale: `snakemake --cores N --configfile config/paper.yaml` (merged over
# config/config.yaml; only what differs is here). Each scene's `paper` preset holds the
# paper's resolution: r = 0.1 m and 94 k particles/s for the hemisphere tunnel, r = 0.08 m
# for the falling blocks (docs/methods.md §5). 1 h 38 min on 2 cores (README, measured); on a
# workstation or a cluster (README: SLURM executor), e.g. with `--set-threads simulate=8`.
study: paper                # results/paper/, logs/paper/: beside the default study's, never over them
scale: paper
threads: 4                  # Numba threads per simulation job (capped by --cores)

# The paper's own experiments, not the default study's whole grid: Figure 1 runs α and ν_t in
# {0.2, 0.4, 0.6} beside SSPH, Figures 4-5 compare the three methods. One reading of eq. 8
# (restore, the compared one); the increment reading and the no-wall-terms MP control stay in
# the default study: at r = 0.1 m each 4 s tunnel run took 630-781 s of loop on 2 threads
# (AMD EPYC, 2 cores, measured), and they would add 4 of them.
grid:
  - method: velocity_correction
    params:
      relax_factor: [0.2, 0.4, 0.6]
      profile: [free_vortex]
      reading: [restore]
  - method: micropolar
    params:
      transfer_coefficient: [0.2, 0.4, 0.6]

extra_runs:                 # the printed eq. 10 against the free-vortex reading (profiles figure)
  - scene: falling_blocks
    method: velocity_correction
    params: {relax_factor: 0.4, profile: literal, reading: restore}

renders:
  window_size: [960, 600]
  point_size: 3.0

figures:
  dpi: 150

ensemble:                   # one run per setting: five members of each would take the
  members: 0                # paper's scale ~6 times as long (the default study has them)

checks:
  resolution:               # the other resolution: the default scale (r = 0.25 m, 0.1 m)
    scale: default
  radius:                   # the rigid-rotation loss at finer radii too
    scale: paper
    radii: [0.04, 0.02, 0.01]
    overrides: {end_time: 2.0}
