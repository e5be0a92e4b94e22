# A column of water at rest in a closed box: after settling, p = ρ0·g·depth.
# The lattice is centred (first layer d/2 from the walls), so it starts at ρ0.
name: hydrostatic
description: Water column at rest in a closed box
particle_radius: 0.015
end_time: 1.5
output_interval: 0.05
viscosity: 0.01
cfl_factor: 0.5
solver:
  density_tolerance: 0.0001
fluid_blocks:
  - type: box
    min: [0.0, 0.0, 0.0]
    max: [0.6, 0.8, 0.6]
    placement: centered
boundaries:
  - type: box_walls
    min: [0.0, 0.0, 0.0]
    max: [0.6, 1.2, 0.6]
scales:
  ci: {particle_radius: 0.015}
  default: {particle_radius: 0.015}
  paper: {particle_radius: 0.01}
