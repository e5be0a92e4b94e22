# The paper's Figure 4/5 scene: four cubic blocks fall into a tank of water at rest. The blocks
# are so dense that they keep accelerating at g (the paper): kinematic boundaries with
# y(t) = y0 − ½gt², v = −gt, until their bottom reaches the tank floor; no two-way coupling.
# Proportions (ours): tank 8 m × 4 m × 8 m, water 2 m deep, 1 m cubes 1.5 m above the surface
# in a 2 × 2 arrangement 2.4 m apart (they enter the water at t = 0.55 s, reach the floor at
# 0.85 s). The paper uses r = 0.08 m and shows about 4 s. Each scale sets the tank side to
# (n − 1 + 2.2)·d ≈ 8 m, so the wall-fitted water starts at rest density against every wall.
name: falling_blocks
description: Four kinematic blocks falling into a tank of water
particle_radius: 0.1
end_time: 4.0
output_interval: 0.02
viscosity: 0.01
cfl_factor: 0.5
max_time_step: 0.005
solver:
  density_tolerance: 0.0005
frames: {fps: 20}
fluid_blocks:
  - type: box
    min: [-4.0, 0.0, -4.0]
    max: [4.0, 2.0, 4.0]
    placement: wall_fitted
boundaries:
  - type: box_walls
    min: [-4.0, 0.0, -4.0]
    max: [4.0, 4.0, 4.0]
    open_top: true
  - {type: box, min: [-1.7, 3.5, -1.7], max: [-0.7, 4.5, -0.7], motion: fall, floor: 0.0}
  - {type: box, min: [0.7, 3.5, -1.7], max: [1.7, 4.5, -0.7], motion: fall, floor: 0.0}
  - {type: box, min: [-1.7, 3.5, 0.7], max: [-0.7, 4.5, 1.7], motion: fall, floor: 0.0}
  - {type: box, min: [0.7, 3.5, 0.7], max: [1.7, 4.5, 1.7], motion: fall, floor: 0.0}
scales:
  ci:        # d = 0.3 m, 26 layers across, 5 deep
    particle_radius: 0.15
    end_time: 2.0
    fluid_blocks.0.min: [-4.08, 0.0, -4.08]
    fluid_blocks.0.max: [4.08, 2.0, 4.08]
    boundaries.0.min: [-4.08, 0.0, -4.08]
    boundaries.0.max: [4.08, 4.0, 4.08]
  default:   # d = 0.2 m, 39 layers across
    particle_radius: 0.1
    fluid_blocks.0.min: [-4.04, 0.0, -4.04]
    fluid_blocks.0.max: [4.04, 2.0, 4.04]
    boundaries.0.min: [-4.04, 0.0, -4.04]
    boundaries.0.max: [4.04, 4.0, 4.04]
  paper:     # d = 0.16 m, 49 layers across
    particle_radius: 0.08
    fluid_blocks.0.min: [-4.016, 0.0, -4.016]
    fluid_blocks.0.max: [4.016, 2.0, 4.016]
    boundaries.0.min: [-4.016, 0.0, -4.016]
    boundaries.0.max: [4.016, 4.0, 4.016]
