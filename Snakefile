# Reproduction pipeline of "Recovering Turbulence Details using Velocity Correction for SPH
# Fluids" (Wang et al., SIGGRAPH Asia 2019 Technical Briefs).
#
#   snakemake --cores 2                                   default study -> results/report/index.html
#   snakemake --cores 2 --configfile config/paper.yaml    the paper's scale
#   snakemake --cores 2 tradeoff                          the full accuracy-cost sweep
#   snakemake --cores 2 extremes                          the full stability sweep
#   snakemake --cores 2 update_references                 remake reports/reference/ (ci curves)
#
# Scaffolding only: the stages live in workflows/rules/, their logic in the sph.study package.
from snakemake.utils import min_version

min_version("9.0")


# the default study, found beside this file (also when run with --directory elsewhere);
# --configfile merges over it
configfile: f"{workflow.basedir}/config/config.yaml"


include: "workflows/rules/common.smk"
include: "workflows/rules/simulate.smk"
include: "workflows/rules/figures.smk"
include: "workflows/rules/sweeps.smk"
include: "workflows/rules/report.smk"


rule all:
    default_target: True
    input:
        get_final_output(),
