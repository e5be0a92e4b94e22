# 2D Taylor–Green vortex, extruded in z, periodic on all axes, no gravity.
# u = U sin(kx) cos(ky), v = −U cos(kx) sin(ky), k = 2π/L; exact E(t) = E0·exp(−16π²νt/L²)
# (at ν = 0.01 m²/s, L = 1 m: E(1 s)/E0 = 0.206). The z period holds 8 layers at r = 1/64.
# The vortex cores need suction: with DFSPH's free-surface clamps (pressure ≥ 0) the measured
# energy rose to 65× the exact decay by t = 0.4 s (an instability), so this periodic box lifts
# the clamps (solver.allow_tension); it then stays below the exact decay (benchmarks/taylor_green.py).
name: taylor_green
description: Periodic Taylor–Green vortex (known viscous decay)
particle_radius: 0.015625
end_time: 1.0
output_interval: 0.02
gravity: [0.0, 0.0, 0.0]
viscosity: 0.01
cfl_factor: 0.5
solver:
  allow_tension: true
periodic:
  axes: [true, true, true]
  min: [0.0, 0.0, 0.0]
  max: [1.0, 1.0, 0.25]
fluid_blocks:
  - type: box
    min: [0.0, 0.0, 0.0]
    max: [1.0, 1.0, 0.25]
    placement: centered
initial_velocity:
  type: taylor_green
  amplitude: 1.0
  period: 1.0
scales:
  ci: {particle_radius: 0.015625}
  default: {particle_radius: 0.015625}
  fine: {particle_radius: 0.010416666666666666}
  paper: {particle_radius: 0.010416666666666666}
