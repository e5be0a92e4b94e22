# The tiny CI study (tests/test_workflow.py): the whole pipeline in well under a minute of
# simulation on 2 cores. Merged over config/config.yaml: lists replace, tables merge.
study: ci                     # results/ci/
scale: ci
threads: 1
missing_methods: skip         # methods this build lacks are listed as "not run" in the report
scenes:
  - name: dam_break
    overrides: {end_time: 0.2, output_interval: 0.02}
grid:
  - method: velocity_correction
    params: {relax_factor: [0.4], profile: [free_vortex], reading: [restore, increment]}
  - method: micropolar
    params: {transfer_coefficient: [0.2]}
extra_runs:
  - scene: dam_break
    method: velocity_correction
    params: {relax_factor: 0.4, profile: literal, reading: restore}
figures:
  tunnel_scene: dam_break
  blocks_scene: dam_break
  dpi: 60
renders:
  figure4_times: [0.1, 0.2]
  window_size: [200, 140]
  timeout: 1800                # s; a hang guard only (renders take seconds)
ensemble:
  members: 3                   # three perturbed members of each setting the claims read
checks:
  resolution:                  # the other resolution: r = 0.04 m against the study's 0.03 m
    scale: ci
    overrides: {end_time: 0.2, particle_radius: 0.04}
  identity:
    scene: dam_break
    scale: ci
    overrides: {end_time: 0.1}
  radius:
    scene: rotating_cylinder
    scale: ci
    radii: [0.04, 0.03]
    overrides: {end_time: 0.2, output_interval: 0.05}
tradeoff:                      # a few seconds each: one known answer, one against none's finest
  small:
    scenes:
      - name: taylor_green
        overrides: {end_time: 0.1, frames.fps: 10}
        axes: {particle_radius: [0.0208333333, 0.015625]}   # 24 and 32 per period
      - name: dam_break
        overrides: {end_time: 0.1}
        axes: {particle_radius: [0.05, 0.04]}
      - name: taylor_green_3d              # 16³ over its first 2 s, a frame at 1 and 2 s
        overrides: {end_time: 2.0, frames.fps: 1}
        axes: {particle_radius: [0.1963495408]}
    axes: {cfl_factor: [0.5]}
    methods:
      - {method: none, params: {}}
      - {method: velocity_correction, params: {relax_factor: [0.4], reading: [restore]}}
  full: {enabled: false}
extremes:
  small:
    scenes:
      - name: dam_break
        overrides: {end_time: 0.4}
        axes: {fixed_time_step: [0.0, 0.05]}   # 0 = CFL; 0.05 s jumps through the floor
    axes: {cfl_factor: [0.5]}                  # (tables merge over config.yaml's: set, not {})
    methods:
      - {method: none, params: {}}
      # α = 1 under the increment reading stays bounded (max 8.8-9.2 m/s at CFL 0.5); under
      # restore it reached 68.8 m/s with plain Jacobi and more with Chebyshev ρ = 0.5 or 0.85,
      # far over today's bound (3 v_ref = 23.2 m/s on the ci dam break): it diverges
      - {method: velocity_correction, params: {relax_factor: [1.0], reading: [increment]}}
  full: {enabled: false}
