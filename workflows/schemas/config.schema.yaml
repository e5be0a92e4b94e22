# Schema of the study config (config/config.yaml, config/paper.yaml, tests/config/ci.yaml).
# Checked by snakemake's validate() before any job starts: unknown keys and bad values stop
# the run with a message naming the key. Defaults here fill keys a config leaves out.
# Units: SI (s, m, m/s). Scene keys themselves are checked by the sph scene schema
# (`python -m sph --help`) when the runs are planned, also before any job starts.
$schema: "https://json-schema.org/draft/2020-12/schema"
description: "SPH turbulence reproduction study"
type: object
additionalProperties: false
$defs:
  overrides:
    description: "dotted scene keys -> values (as `--set key=value`), e.g. {end_time: 2.0}"
    type: object
    default: {}
    propertyNames: {type: string, pattern: "^[A-Za-z_][A-Za-z0-9_]*(\\.[A-Za-z0-9_]+)*$"}
  params:
    description: "turbulence keys of one method -> one value each"
    type: object
    default: {}
    propertyNames: {$ref: "#/$defs/param_name"}
    additionalProperties: {$ref: "#/$defs/param_value"}
  param_name:
    description: "a turbulence key (`python -m sph --help`); a key must be a string: YAML reads `0:` as a number"
    type: string
    pattern: "^[a-z_][a-z0-9_]*$"
  scene_name: {type: string, pattern: "^[A-Za-z0-9_-]+$", description: scene in config/scenes/}
  scene_entry:
    type: object
    additionalProperties: false
    required: [name]
    properties:
      name: {$ref: "#/$defs/scene_name"}
      overrides: {$ref: "#/$defs/overrides"}
  method:
    type: string
    pattern: "^[a-z_]+$"
    description: "a registered turbulence method's name or alias (`python -m sph run --help` lists them: none|ssph, micropolar|mp, velocity_correction|vc)"
  param_value:
    oneOf:
      - {type: number}
      - {type: string, pattern: "^[A-Za-z0-9_.+-]+$"}
      - {type: boolean}
properties:
  scale:
    type: string
    default: default
    description: "scene preset for every study run (each scene file's `scales`, e.g. ci, default, paper)"
  threads:
    type: integer
    minimum: 1
    maximum: 1024
    default: 1
    description: "Numba threads per simulation job (capped by --cores)"
  checkpoint_minutes:
    type: number
    minimum: 0
    maximum: 1440
    default: 5
    description: "wall-clock minutes between checkpoints of a simulation job (0 = every step); a killed job resumes from its checkpoint"
  missing_methods:
    enum: [error, skip]
    default: error
    description: "a method the engine does not register stops the run (error) or is listed as not run (skip)"
  scenes:
    type: array
    minItems: 1
    items: {$ref: "#/$defs/scene_entry"}
    description: "the study's scenes; each gets the none run and the whole grid"
  grid:
    type: array
    default: []
    description: "per method, the turbulence parameters' values; runs = their product"
    items:
      type: object
      additionalProperties: false
      required: [method, params]
      properties:
        method: {$ref: "#/$defs/method"}
        params:
          type: object
          minProperties: 1
          propertyNames: {$ref: "#/$defs/param_name"}
          additionalProperties:
            type: array
            minItems: 1
            items: {$ref: "#/$defs/param_value"}
  extra_runs:
    type: array
    default: []
    description: "single runs beyond the grid (e.g. the literal VC profile)"
    items:
      type: object
      additionalProperties: false
      required: [scene, method]
      properties:
        scene: {$ref: "#/$defs/scene_name"}
        method: {$ref: "#/$defs/method"}
        params: {$ref: "#/$defs/params", default: {}}
  figures:
    type: object
    additionalProperties: false
    default: {}
    properties:
      tunnel_scene: {$ref: "#/$defs/scene_name", default: hemisphere_tunnel, description: "scene of Figure 1 and claims 2-3"}
      blocks_scene: {$ref: "#/$defs/scene_name", default: falling_blocks, description: "scene of Figures 4-5 and claims 4-5"}
      compare:
        type: object
        description: "per method (its full name), the params that select the run Figures 4-5 and claim 3 compare with none (a method not listed: its first run)"
        propertyNames: {type: string, pattern: "^[a-z_]+$"}
        additionalProperties: {$ref: "#/$defs/params"}
        default: {velocity_correction: {relax_factor: 0.4, profile: free_vortex, reading: restore}, micropolar: {transfer_coefficient: 0.2, boundary_terms: true}}
      profiles_relax_factor:
        type: number
        minimum: 0
        maximum: 1
        default: 0.4
        description: "α of the VC profile comparison (free_vortex vs literal, blocks scene)"
      dpi: {type: integer, minimum: 50, maximum: 600, default: 110}
  renders:
    type: object
    additionalProperties: false
    default: {}
    properties:
      enabled: {type: boolean, default: true, description: "false: the render rules write placeholders"}
      figure1_time: {type: [number, "null"], minimum: 0, default: null, description: "s; null = the last frame"}
      figure4_times:
        type: array
        items: {type: number, minimum: 0}
        minItems: 1
        default: [0.8, 1.6, 3.2]
        description: "s; the nearest frame is drawn"
      window_size:
        type: array
        items: {type: integer, minimum: 64, maximum: 4096}
        minItems: 2
        maxItems: 2
        default: [480, 320]
        description: "pixels per panel"
      point_size: {type: number, exclusiveMinimum: 0, default: 4.0, description: sphere size in pixels}
      speed_max: {type: [number, "null"], exclusiveMinimum: 0, default: null, description: "m/s top of the colour map; null = 99th percentile over the panels"}
      view: {type: array, items: {type: number}, minItems: 3, maxItems: 3, default: [1.0, 0.9, 1.6], description: camera direction (towards the camera)}
      zoom: {type: number, exclusiveMinimum: 0, default: 1.3, description: "camera zoom after fitting the walls (or the fluid) into the panel"}
      timeout: {type: number, exclusiveMinimum: 0, default: 600, description: s allowed to the render subprocess}
  checks:
    type: object
    additionalProperties: false
    default: {}
    properties:
      identity:
        type: object
        additionalProperties: false
        default: {}
        description: "claim 1: α = 0 and ν_t = 0 runs compared with none, on a small scene"
        properties:
          enabled: {type: boolean, default: true}
          scene: {$ref: "#/$defs/scene_name", default: dam_break}
          scale: {type: string, default: ci}
          overrides: {$ref: "#/$defs/overrides"}
      radius:
        type: object
        additionalProperties: false
        default: {}
        description: "claim 7: SSPH's loss of rigid-rotation energy against the particle radius"
        properties:
          enabled: {type: boolean, default: true}
          scene: {$ref: "#/$defs/scene_name", default: rotating_cylinder}
          scale: {type: string, default: default}
          radii:
            type: array
            items: {type: number, exclusiveMinimum: 0}
            minItems: 2
            default: [0.04, 0.03, 0.02]
            description: "m"
          overrides: {$ref: "#/$defs/overrides"}
  claims:
    type: object
    additionalProperties: false
    default: {}
    description: "the thresholds that turn the measurements into hold / does not hold"
    properties:
      window_start: {type: number, minimum: 0, maximum: 1, default: 0.5, description: "claims 2-3: averages over the run after this fraction of its duration"}
      similar_ratio: {type: number, minimum: 1, default: 1.5, description: "claim 3: 'about as violent' = enstrophy ratio within [1/x, x]"}
      peak_time: {type: array, items: {type: number}, minItems: 2, maxItems: 2, default: [1.3, 1.9], description: "claim 4: s, window of VC's kinetic-energy maximum"}
      late_fraction: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.25, description: "claim 5: last fraction of the run that counts as late time"}
      min_late_start: {type: number, minimum: 0, default: 2.5, description: "claim 5: s; the late window must start after this, else not measurable"}
      rest_ratio: {type: number, minimum: 1, default: 3.0, description: "claim 5: VC 'decays like SSPH' if its late mean E_kin <= this x SSPH's"}
      equilibrium_ratio: {type: number, minimum: 1, default: 3.0, description: "claim 5: MP 'does not decay' needs late mean E_kin >= this x SSPH's ..."}
      equilibrium_slope: {type: number, default: -0.1, description: "claim 5: ... and a late relative slope d(ln E)/dt >= this (1/s)"}
      negligible_cost: {type: number, exclusiveMinimum: 0, default: 0.1, description: "claim 6: VC's extra time per fluid-particle step, as a fraction of SSPH's"}
  references:
    type: object
    additionalProperties: false
    default: {}
    description: "the ci-scale reference curves (`snakemake --cores 2 update_references`)"
    properties:
      scale: {type: string, default: ci}
      dir: {type: string, default: reports/reference, description: where update_references writes (relative to the repository)}
      scenes:
        type: array
        default: []
        items: {$ref: "#/$defs/scene_entry"}
      methods:
        type: array
        default: []
        items:
          type: object
          additionalProperties: false
          required: [method]
          properties:
            method: {$ref: "#/$defs/method"}
            params: {$ref: "#/$defs/params", default: {}}
required: [scenes]
