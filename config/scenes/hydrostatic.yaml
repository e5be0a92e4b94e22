# A column of water at rest in a closed box: after settling, p = ρ0·g·depth.
# The lattice is wall-fitted: its outer layers sit one spacing d from the walls, where the
# walls (with their density factor γ) leave them at rest density.
# The box side 0.6 m = (14 + 1)·d at r = 0.02 m holds 14 layers exactly (5488 particles).
# The viscosity (0.05 m²/s) damps the settling of the free surface.
name: hydrostatic
description: Water column at rest in a closed box
particle_radius: 0.02
end_time: 3.0
output_interval: 0.05
viscosity: 0.05
cfl_factor: 0.5
solver:
  density_tolerance: 0.001
  density_max_iterations: 200
fluid_blocks:
  - type: box
    min: [0.0, 0.0, 0.0]
    max: [0.6, 1.2, 0.6]
    placement: wall_fitted
boundaries:
  - type: box_walls
    min: [0.0, 0.0, 0.0]
    max: [0.6, 1.6, 0.6]
scales:
  ci: {particle_radius: 0.02}
  default: {particle_radius: 0.02}
