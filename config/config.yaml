# The default study: the paper's two scenes at `default` scale, SSPH (`none`),
# velocity correction (VC) and micropolar (MP) on the paper's parameter grid.
#   snakemake --cores 2                      -> results/default/report/index.html
#   snakemake --cores 2 --configfile config/paper.yaml   (the paper's scale)
# Every key is checked against sph/study/config_schema.py before any job starts (unknown
# keys and bad values stop the run, naming the key; `python -m sph config` lists them); scene
# keys are checked by the same schema system's scene schema (`python -m sph --help`). --configfile merges over this file: tables merge
# key by key, lists (scenes, grid, extra_runs, ...) are replaced whole. SI units.

study: default            # the study's name: its outputs go to results/default/, its logs to
                          # logs/default/ (config/paper.yaml: paper), so studies never collide
scale: default            # scene preset of every study run (each scene file's `scales`)
threads: 1                # Numba threads per simulation job: on 2 cores, 2 jobs × 1 thread
                          # finish sooner than 1 job × 2 threads (bitwise-identical results)
checkpoint_minutes: 5     # wall-clock minutes between checkpoints of a simulation job; a
                          # killed job (or Ctrl-C) resumes from its last one on the next run
missing_methods: error    # error | skip: a method the engine does not register stops the run
                          # (error) or is listed as "not run" in the report (skip)

scenes:                   # each scene gets the `none` run and the whole grid
  - name: hemisphere_tunnel           # Figure 1; claims 2-3
    overrides: {}                     # dotted scene keys for every run of it (e.g. end_time: 4.0)
  - name: falling_blocks              # Figures 4-5; claims 4-5
    overrides: {}

grid:                     # per method, each turbulence key's values; the runs are the product.
                          # α = 0 and ν_t = 0 are the `none` run, not extra runs.
  - method: velocity_correction
    params:
      relax_factor: [0.2, 0.4, 0.6]          # α, eq. 7
      profile: [free_vortex]                # eq. 10 profile (docs/methods.md §3, ambiguity A)
      reading: [restore, increment]         # eq. 8's sign (ambiguity B): claims judged per reading
  - method: micropolar
    params:
      transfer_coefficient: [0.2, 0.4, 0.6]  # ν_t (ζ and Θ⁻¹ at the scene's defaults)

extra_runs:               # single runs beyond the grid
  - scene: falling_blocks               # the printed eq. 10 against the free-vortex reading
    method: velocity_correction
    params: {relax_factor: 0.4, profile: literal, reading: restore}
  - scene: hemisphere_tunnel            # control: MP without its wall terms (the reference
    method: micropolar                  # code since 2023)
    params: {transfer_coefficient: 0.2, boundary_terms: false}

figures:
  tunnel_scene: hemisphere_tunnel       # Figure 1, claims 2-3
  blocks_scene: falling_blocks          # Figures 4-5, claims 4-5, the VC profile comparison
  compare:                              # the runs Figures 4-5 compare with none: the pair the
    velocity_correction: {relax_factor: 0.4, profile: free_vortex, reading: restore}  # paper calls equally
    micropolar: {transfer_coefficient: 0.2, boundary_terms: true}     # violent (claim 3)
  profiles_relax_factor: 0.4            # α of the free_vortex / literal comparison
  dpi: 110

renders:                  # pyvista off screen (Mesa EGL); placeholders with the reason if not
  enabled: true
  figure1_time: null      # s; null = the last frame
  figure4_times: [0.8, 1.6, 3.2]        # s; the nearest stored frame is drawn
  window_size: [480, 320] # pixels per panel
  surface_tunnel_time: null   # s; the surface-and-vorticity figures (null = the last frame)
  surface_blocks_time: 1.6    # s; near VC's kinetic-energy peak (claim 4)
  surface_window_size: [560, 360]   # pixels per panel of those figures
  surface_zoom: 1.5       # their camera zoom (after the same fit as above)
  point_size: 4.0         # sphere size, pixels
  speed_max: null         # m/s, top of the colour map; null = 99th percentile over the panels
  view: [1.0, 0.9, 1.6]   # camera direction (from the scene's centre towards the camera)
  zoom: 1.3               # after fitting the walls (or, without walls, the fluid) in the panel
  timeout: 600            # s for the render subprocess

ensemble:                 # the claims' uncertainty: each setting the claims read runs this many
  members: 5              # more times (seeds 1-5), every initial and emitted fluid position
  perturbation: 1.0e-4    # moved by up to this × d per axis (seeded, bitwise reproducible),
  readings: [restore]     # beside the run as built (seed 0); the VC readings that get members

checks:
  resolution:             # claims 2-6 judged again at the ci scale (r = 0.5 m tunnel, 0.15 m
    enabled: true         # blocks), one run per setting; a verdict that differs is flagged
    scale: ci
    overrides: {end_time: 4.0}           # as long as the study's runs (ci presets are shorter)
  identity:               # claim 1: VC α = 0 and MP ν_t = 0 against none, byte for byte
    enabled: true
    scene: dam_break
    scale: ci
    overrides: {end_time: 0.3}
  radius:                 # claim 7 (eq. 5): SSPH's loss of rigid-rotation energy vs radius r
    enabled: true
    scene: rotating_cylinder
    scale: default
    radii: [0.04, 0.03, 0.02]            # m
    overrides: {end_time: 1.0}

claims:                   # thresholds that turn the numbers into hold / does not hold
  window_start: 0.5       # claims 2-3: means over the run after this fraction of its duration
  similar_ratio: 1.5      # claim 3: "about as violent" = enstrophy ratio within [1/1.5, 1.5]
  peak_time: [1.3, 1.9]   # claim 4: s, window for VC's kinetic-energy maximum ("near 1.6 s")
  late_fraction: 0.25     # claim 5: the last quarter of the run is "late time"
  min_late_start: 2.5     # claim 5: s; a late window starting earlier is not measurable
  rest_ratio: 3.0         # claim 5: VC decays like SSPH if its late mean E_kin <= 3 × SSPH's
  equilibrium_ratio: 3.0  # claim 5: MP stays in motion if its late mean E_kin >= 3 × SSPH's
  equilibrium_slope: -0.1 #          and d(ln E_kin)/dt over the late window >= -0.1 1/s
  negligible_cost: 0.1    # claim 6: VC's extra time per fluid-particle step <= 10 % of SSPH's
                          #          (and its whole-run CPU time <= 1.1 × SSPH's)
  spin_energy_factor: 2.0 # claim 7: eq. 5 explains the loss if it is within ×[1/2, 2] of the
                          #          spin energy Σ½J_iΩ² the particles cannot hold

# A user's two questions: what accuracy does each setting buy for its cost (tradeoff),
# and where does each method stop being stable (extremes)? Each sweep runs every scene
# entry × method × axis setting; `small` is part of the default study (its report's "Speed and accuracy" and
# "Stability" sections), `full` is its own target with its own page (results/<study>/report/):
#   snakemake --cores 2 tradeoff      snakemake --cores 2 extremes
# Axes are dotted scene keys -> values; one_at_a_time varies one axis at a time around the
# first values (the base), product runs every combination. An entry may name its own axes
# and methods (default: the sweep's) and an id (two entries of one scene need distinct ids).
# The entries with a CFL axis lift max_time_step (the scenes' 5 ms cap): under it, CFL
# factors 0.5 and 1 gave the same runs on Taylor–Green and the cylinder (measured).
tradeoff:                 # accuracy against a known answer, and its cost (docs/methods.md §7)
  small:
    scale: ci
    design: one_at_a_time
    scenes:
      - name: taylor_green                 # exact decay; r = 1/64, 1/48 m: 32, 24 per period
        overrides: {end_time: 1.0, frames.fps: 2, max_time_step: 0.02}
        axes: {particle_radius: [0.015625, 0.0208333333]}
      - name: rotating_cylinder            # exact rigid rotation keeps its energy
        overrides: {end_time: 1.0, max_time_step: 0.02}
        axes: {particle_radius: [0.02, 0.03]}
      - name: hydrostatic                  # rest: the methods must not spoil it
        overrides: {end_time: 2.0, frames.fps: 1}   # the last frame's mean pressure, 1-2 s
        methods:                           # at rest ½∇×v = 0: both starts of ω are one run
          - {method: none, params: {}}
          - {method: velocity_correction, params: {relax_factor: [0.2, 0.4], reading: [restore]}}
          - {method: micropolar, params: {transfer_coefficient: [0.2]}}
      - name: taylor_green_3d              # the turbulent answer: the spectral DNS's −dE/dt
        overrides: {frames.fps: 1}         # 10 s; the spectrum at the 9 s frame
        axes: {particle_radius: [0.0981747704, 0.1963495408]}   # 32³ and 16³ particles
        methods:
          - {method: none, params: {}}
          - method: velocity_correction
            params: {relax_factor: [0.4], reading: [restore], initial_omega: [zero, vorticity]}
          - {method: micropolar, params: {transfer_coefficient: [0.2]}}
    axes: {cfl_factor: [0.5, 1.0]}
    methods:
      - {method: none, params: {}}
      - method: velocity_correction        # both starts of ω: zero drains a flow that rotates
        params: {relax_factor: [0.2, 0.4], reading: [restore], initial_omega: [zero, vorticity]}
      - method: micropolar
        params: {transfer_coefficient: [0.2]}
  full:
    scale: ci
    design: one_at_a_time
    scenes:
      - name: taylor_green                 # 32, 24, 48 particles per period
        overrides: {end_time: 1.0, frames.fps: 2, max_time_step: 0.02}
        axes: {particle_radius: [0.015625, 0.0208333333, 0.0104166667]}
      - name: rotating_cylinder
        overrides: {end_time: 1.0, max_time_step: 0.02}
        axes: {particle_radius: [0.02, 0.03, 0.015]}
      - name: hydrostatic                  # 0.6 m = 15 d or 10 d: wall-fitted lattices
        overrides: {end_time: 2.0, frames.fps: 1}   # the last frame's mean pressure, 1-2 s
        axes: {particle_radius: [0.02, 0.03]}
        methods:                           # at rest both starts of ω are one run
          - {method: none, params: {}}
          - method: velocity_correction
            params: {relax_factor: [0.1, 0.2, 0.4, 0.6, 0.8], reading: [restore, increment]}
          - {method: micropolar, params: {transfer_coefficient: [0.05, 0.1, 0.2, 0.4]}}
      - name: falling_blocks               # against the finest none run of the entry
        overrides: {end_time: 2.0, max_time_step: 0.02}
        axes: {particle_radius: [0.15, 0.1]}  # ci box: 26 layers at 0.15
        methods:
          - {method: none, params: {}}
          - {method: velocity_correction, params: {relax_factor: [0.2, 0.4], reading: [restore]}}
          - {method: micropolar, params: {transfer_coefficient: [0.2]}}
      - name: hemisphere_tunnel            # against the finest none run of the entry
        overrides: {end_time: 2.0, max_time_step: 0.02}
        axes: {particle_radius: [0.5, 0.25]}  # d = 1, 0.5 m: the window is a whole number of layers
        methods:
          - {method: none, params: {}}
          - {method: velocity_correction, params: {relax_factor: [0.2, 0.4], reading: [restore]}}
          - {method: micropolar, params: {transfer_coefficient: [0.2]}}
      - name: taylor_green_3d              # 32³, 48³, 64³; no density solve to loosen
        overrides: {frames.fps: 1}
        axes: {particle_radius: [0.0981747704, 0.0654498469, 0.0490873852],
               cfl_factor: [0.5, 1.0], solver.density_tolerance: [0.0001]}
        methods:
          - {method: none, params: {}}
          - method: velocity_correction      # both readings, both starts of ω
            params: {relax_factor: [0.2, 0.4], reading: [restore, increment],
                     initial_omega: [zero, vorticity]}
          - {method: micropolar, params: {transfer_coefficient: [0.05, 0.2, 2.0]}}
    axes:
      cfl_factor: [0.5, 0.25, 1.0]
      solver.density_tolerance: [0.0001, 0.0005, 0.005]   # 0.01 %, 0.05 %, 0.5 %
    methods:
      - {method: none, params: {}}
      - method: velocity_correction        # both starts of ω on the two rotating scenes
        params: {relax_factor: [0.1, 0.2, 0.4, 0.6, 0.8], reading: [restore, increment],
                 initial_omega: [zero, vorticity]}
      - method: micropolar
        params: {transfer_coefficient: [0.05, 0.1, 0.2, 0.4]}

extremes:                 # where each method stops being stable; diverged runs are results
  small:
    scale: ci
    design: product
    scenes:
      - name: dam_break
        overrides: {end_time: 1.0, max_time_step: 0.05}
    axes: {cfl_factor: [0.5, 2.0]}         # the map's y axis
    methods:
      - {method: none, params: {}}
      - method: velocity_correction            # literal eq. 10: linearly stable for α < 0.2
        params: {relax_factor: [0.6, 1.0], profile: [free_vortex, literal],
                 reading: [restore, increment]}
      - method: micropolar
        params: {transfer_coefficient: [1.0, 5.0]}
  full:
    scale: ci
    design: product
    scenes:
      - name: dam_break
        overrides: {end_time: 1.0, max_time_step: 0.05}
        axes: {cfl_factor: [0.25, 0.5, 1.0, 2.0]}
      - name: dam_break                    # fixed large steps (s), and a loose density solve
        id: dam_break_fixed_dt
        overrides: {end_time: 1.0, solver.density_tolerance: 0.05}
        axes: {fixed_time_step: [0.002, 0.004, 0.008]}
      - name: dam_break                    # a long run
        id: dam_break_long
        overrides: {end_time: 10.0}
        methods:
          - {method: none, params: {}}
          - {method: velocity_correction, params: {relax_factor: [0.4, 1.0], reading: [restore]}}
          - {method: micropolar, params: {transfer_coefficient: [0.2, 5.0]}}
      - name: falling_blocks               # a long run
        id: falling_blocks_long
        overrides: {end_time: 20.0}
        methods:
          - {method: none, params: {}}
          - {method: velocity_correction, params: {relax_factor: [0.4], reading: [restore]}}
          - {method: micropolar, params: {transfer_coefficient: [0.2]}}
    methods:
      - {method: none, params: {}}
      - method: velocity_correction
        params: {relax_factor: [0.2, 0.4, 0.6, 0.8, 1.0], profile: [free_vortex, literal],
                 reading: [restore, increment]}
      - method: micropolar
        params: {transfer_coefficient: [0.2, 0.5, 1.0, 2.0, 5.0]}

references:               # `snakemake --cores 2 update_references` rewrites reports/reference/
  scale: ci               # from these runs; tests/test_regression_energy.py reruns and compares
  dir: reports/reference
  scenes:
    - {name: dam_break, overrides: {end_time: 0.2}}        # ~45 steps, 4096 particles
    - {name: hydrostatic, overrides: {end_time: 0.097, output_interval: 0.01}}  # 25 steps of 4 ms, 5488 particles
    - {name: taylor_green, overrides: {end_time: 0.04}}    # ~8 steps, 8192 particles (periodic)
    - {name: rotating_cylinder, overrides: {end_time: 0.1}}
    - {name: falling_blocks, overrides: {end_time: 0.7}}   # moving solids: impact at 0.55 s
    - {name: hemisphere_tunnel, overrides: {end_time: 0.3}}  # emitter and outflow
  methods:
    - {method: none}
    - {method: velocity_correction, params: {relax_factor: 0.4}}
    - {method: micropolar, params: {transfer_coefficient: 0.2}}
