# Thin-tank dam break: a water column against the wall of a tank 10 spacings thick, started at
# rest with its first layers one spacing d from the walls (the default `inset` placement).
# It checks the start-up at walls: the column must collapse smoothly, with E_kin + E_pot never
# above its start and no particle leaving the tank (tests/test_validation.py). Column a × 2a,
# a = 0.05715 m (a/d = 20 at the default scale, 7,200 particles; 40 at `fine`, 57,600);
# tank 0.286 m × 0.126 m, open top; water-like viscosity ν = 1e-5 m²/s.
name: thin_tank
description: Thin-tank dam break (start-up at Akinci walls)
particle_radius: 0.00142875
end_time: 0.2
output_interval: 0.005
gravity: [0.0, -9.81, 0.0]
viscosity: 1.0e-5
cfl_factor: 1.0
max_time_step: 0.0005
solver:
  density_tolerance: 0.0005
  density_min_iterations: 2
  density_max_iterations: 100
  divergence_tolerance: 0.001
  divergence_min_iterations: 1
  divergence_max_iterations: 100
fluid_blocks:             # a + d wide, 2a + d tall, 10 d thick: a/d × 2a/d × 9 layers
  - type: box
    min: [0.0, 0.0, 0.0]
    max: [0.0600075, 0.1171575, 0.028575]
boundaries:
  - type: box_walls
    min: [0.0, 0.0, 0.0]
    max: [0.286, 0.126, 0.028575]
    open_top: true
scales:
  ci: {}
  default: {}
  fine:                   # a/d = 40 (r = 0.000714 m), the tank still 10 d thick
    particle_radius: 0.000714375
    fluid_blocks.0.max: [0.05786438, 0.11501438, 0.0142875]
    boundaries.0.max: [0.286, 0.126, 0.0142875]
