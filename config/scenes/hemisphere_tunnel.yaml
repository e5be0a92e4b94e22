# The paper's Figure 1 scene: flow past a hemisphere in a tunnel. An inflow window at x = 0
# emits layers at speed U; the water falls onto the floor, partly dams up before a solid
# hemisphere (radius R on the floor at L/3), flows over and around it and leaves two wake
# traces; particles that reach the open end (x = L) or leave the box are removed (counted).
# Proportions (ours): channel L = 40 m, W = 10 m, walls H = 8 m, open top; window 8 m × 5 m
# (multiples of every scale's spacing, so the emitted rate is exact; ≥ 1.1 d from the walls
# at every scale); R = 3 m (0.3 W). U = 18.8 m/s gives U·W_in·H_in/d³ = 94.0 k particles/s
# at the paper's r = 0.1 m.
name: hemisphere_tunnel
description: Flow past a hemisphere in an open channel (inflow, obstacle, outflow)
particle_radius: 0.25
end_time: 4.0
output_interval: 0.02
viscosity: 0.01
cfl_factor: 0.5
max_time_step: 0.005
solver:
  density_tolerance: 0.0005
frames: {fps: 20}
emitter:
  enabled: true
  origin: [1.1, 0.6, -4.0]   # first layer 1.1 d from the back wall and floor at ci scale (≥ d)
  width: 8.0
  height: 5.0
  speed: 18.8
removal_box:
  enabled: true
  min: [-1.0, -1.0, -6.0]
  max: [40.0, 30.0, 6.0]
boundaries:
  - type: box_walls
    min: [0.0, 0.0, -5.0]
    max: [40.0, 8.0, 5.0]
    open_top: true
    open_end: true
  - type: hemisphere
    center: [13.333, 0.0, 0.0]
    radius: 3.0
scales:
  ci: {particle_radius: 0.5, end_time: 1.5}
  default: {particle_radius: 0.25}
  paper: {particle_radius: 0.1}
