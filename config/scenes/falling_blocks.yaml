# The paper's Figure 4/5 scene: four cubic blocks fall into a tank of water at rest. The blocks
# are so dense that they keep accelerating at g (the paper): kinematic boundaries with
# y(t) = y0 − ½gt², v = −gt, until their bottom is 2 d above the tank floor (room for one layer
# of water at rest density), then at rest; no two-way coupling.
# Proportions (ours): tank 8 m × 8 m floor, water 2 m deep, 1 m cubes 1.5 m above the surface
# in a 2 × 2 arrangement 2.4 m apart (they enter the water at t = 0.55 s, reach the floor at
# 0.85 s). The paper uses r = 0.08 m and shows about 4 s. Each scale sets the tank side to
# (n + 1)·d ≈ 8 m, so the wall-fitted water starts one spacing from every wall, at rest density.
# The tank is closed by a lid 12 m up: the blocks slam into the floor at 7.7 m/s and squeeze
# out jets that rose to 11.7 m at t = 2.77 s (default scale, none; with 4 m open walls the
# splash left the tank and the guard stopped every run at t = 2.2-2.5 s).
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
    max: [4.0, 12.0, 4.0]
    open_top: false
  - {type: box, min: [-1.7, 3.5, -1.7], max: [-0.7, 4.5, -0.7], motion: fall, floor: 0.0}
  - {type: box, min: [0.7, 3.5, -1.7], max: [1.7, 4.5, -0.7], motion: fall, floor: 0.0}
  - {type: box, min: [-1.7, 3.5, 0.7], max: [-0.7, 4.5, 1.7], motion: fall, floor: 0.0}
  - {type: box, min: [0.7, 3.5, 0.7], max: [1.7, 4.5, 1.7], motion: fall, floor: 0.0}
scales:
  ci:        # d = 0.3 m, 26 layers across, 6 deep
    particle_radius: 0.15
    end_time: 2.0
    fluid_blocks.0.min: [-4.05, 0.0, -4.05]
    fluid_blocks.0.max: [4.05, 2.0, 4.05]
    boundaries.0.min: [-4.05, 0.0, -4.05]
    boundaries.0.max: [4.05, 12.0, 4.05]
  default:   # d = 0.2 m, 39 layers across
    particle_radius: 0.1
    fluid_blocks.0.min: [-4.0, 0.0, -4.0]
    fluid_blocks.0.max: [4.0, 2.0, 4.0]
    boundaries.0.min: [-4.0, 0.0, -4.0]
    boundaries.0.max: [4.0, 12.0, 4.0]
  paper:     # d = 0.16 m, 49 layers across
    particle_radius: 0.08
    fluid_blocks.0.min: [-4.0, 0.0, -4.0]
    fluid_blocks.0.max: [4.0, 2.0, 4.0]
    boundaries.0.min: [-4.0, 0.0, -4.0]
    boundaries.0.max: [4.0, 12.0, 4.0]
