# The benchmark dam break (the scene SPH codes publish speed figures on, SPlisHSPlasH's
# among them; benchmarks/dam_break.py, benchmarks/reference.py): a 1 m cube of water released in a closed
# 4 m × 3 m × 1.5 m tank. The `benchmark` scale is the compared scene (r = 0.0106 m, ~97k
# fluid particles); the other scales only change the particle radius.
name: dam_break
description: Benchmark dam break (a 1 m cube collapsing in a closed tank)
particle_radius: 0.02
end_time: 1.0
output_interval: 0.02
density0: 1000.0            # kg/m³
gravity: [0.0, -9.81, 0.0]  # m/s²
viscosity: 0.01             # m²/s, the benchmark's standard explicit viscosity
cfl_factor: 1.0
max_time_step: 0.005        # s
solver:
  density_tolerance: 0.0005     # 0.05 % average compression
  density_min_iterations: 2
  density_max_iterations: 100
  divergence_tolerance: 0.001   # 0.1 % per step
  divergence_min_iterations: 1
  divergence_max_iterations: 100
fluid_blocks:
  - type: box
    min: [-1.95, 0.05, -0.5]
    max: [-0.95, 1.05, 0.5]
boundaries:
  - type: box_walls
    min: [-2.0, 0.0, -0.75]
    max: [2.0, 3.0, 0.75]
scales:
  ci: {particle_radius: 0.03, end_time: 1.0}
  default: {particle_radius: 0.02}
  # the compared runs start as the reference's do: SPlisHSPlasH gives a fluid particle the
  # volume 0.8·d³, so its lattice starts 20 % under-dense, has no pressure at first and settles
  # as it falls; with V = d³ (the other scales) the column starts at ρ0 and its first impacts
  # are harder (97k: 323 steps instead of 251; the reference takes 247)
  benchmark: {particle_radius: 0.0106, end_time: 0.5, fluid_volume_factor: 0.8}
  benchmark_20k: {particle_radius: 0.0181, end_time: 0.5, fluid_volume_factor: 0.8}
  benchmark_300k: {particle_radius: 0.00735, end_time: 0.5, fluid_volume_factor: 0.8}
  paper: {particle_radius: 0.0106}
