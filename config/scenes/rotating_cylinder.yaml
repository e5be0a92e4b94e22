# Fluid in rigid rotation inside a closed cylinder, no gravity (the paper's Figure 2, eq. 5).
# Exact kinetic energy of rigid rotation: E = (π/4)·ρ0·Ω²·R⁴·H. The walls are frictionless,
# and the SPH viscosity vanishes on a rigid rotation, so any loss is numerical.
name: rotating_cylinder
description: Rigidly rotating fluid in a closed cylinder
particle_radius: 0.02
end_time: 2.0
output_interval: 0.05
gravity: [0.0, 0.0, 0.0]
viscosity: 0.01
cfl_factor: 0.5
fluid_blocks:
  - type: cylinder
    center: [0.0, 0.0, 0.0]
    radius: 0.5
    height: 0.3
initial_velocity:
  type: rigid_rotation
  angular_velocity: [0.0, 2.0, 0.0]
  center: [0.0, 0.0, 0.0]
boundaries:
  - type: cylinder_walls
    center: [0.0, 0.0, 0.0]
    radius: 0.5
    height: 0.3
scales:
  ci: {particle_radius: 0.02}
  default: {particle_radius: 0.02}
  coarse: {particle_radius: 0.04}
  paper: {particle_radius: 0.01}
