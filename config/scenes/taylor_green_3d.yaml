# The 3-D Taylor–Green vortex at Re = 1600 (Brachet et al. 1983; case C3.5 of the International
# Workshop on High-Order CFD Methods): the triple-periodic box [0, 2π]³ m with L = 1 m, U = 1 m/s,
# u = U sin(x/L) cos(y/L) cos(z/L), v = −U cos(x/L) sin(y/L) cos(z/L), w = 0, ν = UL/1600. A
# smooth start that becomes turbulent: the kinetic energy's dissipation rate peaks near
# t ≈ 9 L/U (Re = UL/ν with L = 1/k, k = 1/m the field's wavenumber). No initial pressure is
# set: the solver has no pressure state, each step's divergence-free solve finds the pressure
# that keeps v incompressible, so the first step's pressure is the field's own. Tension is
# allowed (a periodic box has no free surface). The particles are kept spread by shifting
# instead of the constant-density solve (divergence-free ISPH with shifting, Lind et al.
# 2012; docs/methods.md §1.11): with that solve, the box's particles pair up and the run
# blows up near t = 5.6 s at 16³.
name: taylor_green_3d
description: 3-D Taylor–Green vortex at Re = 1600 (turbulent transition)
particle_radius: 0.09817477042468103     # π/32: 32 particles per 2π
end_time: 10.0
output_interval: 0.05
gravity: [0.0, 0.0, 0.0]
viscosity: 0.000625                      # UL/1600
cfl_factor: 0.5
max_time_step: 0.05                      # the CFL step decides (0.039 s at 32³)
solver:
  allow_tension: true
  density_solve: false
  shifting: true
periodic:
  axes: [true, true, true]
  min: [0.0, 0.0, 0.0]
  max: [6.283185307179586, 6.283185307179586, 6.283185307179586]
fluid_blocks:
  - type: box
    min: [0.0, 0.0, 0.0]
    max: [6.283185307179586, 6.283185307179586, 6.283185307179586]
    placement: centered
initial_velocity:
  type: taylor_green_3d
  amplitude: 1.0
  period: 6.283185307179586
scales:
  ci: {particle_radius: 0.19634954084936207}       # 16³
  default: {particle_radius: 0.09817477042468103}  # 32³
  fine: {particle_radius: 0.04908738521234052}     # 64³
  paper: {particle_radius: 0.032724923474893676}   # 96³
