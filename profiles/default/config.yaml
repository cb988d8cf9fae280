# How every run of this workflow behaves, local or on a cluster (README, "Running on a cluster").
# Snakemake reads profiles/default/ by itself, for `snakemake -j2 all` as for
# `snakemake --profile profiles/slurm all`, and a key set here wins over the same key in a
# --profile: so only what suits every executor is set here. The core count stays on the command
# line (-j2, --cores N): a `cores` here would also be handed to every cluster job as --cores.

# one failed DEM run does not stop the others; a rerun then does only what failed
keep-going: true
# after a crash or a kill, rerunning the same command redoes the jobs that were cut off
rerun-incomplete: true
# a failed job's log is printed with its error
show-failed-logs: true
