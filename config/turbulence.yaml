# The turbulent known answer on its own: the full trade-off sweep's 3-D Taylor–Green entry
# (32³, 48³ and 64³ particles; CFL factors 0.5 and 1 at 32³; SSPH, VC in both readings with
# both starts of ω, MP below and above its step limit), with its own page:
#   snakemake --cores 2 tradeoff --configfile config/turbulence.yaml
#   -> results/turbulence/report/tradeoff.html
# Merged over config/config.yaml; the entry is the one of its tradeoff.full.scenes (keep the
# two alike). The wall time it took is in the README.
study: turbulence
tradeoff:
  full:
    scenes:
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
