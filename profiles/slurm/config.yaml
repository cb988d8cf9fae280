# The study on a SLURM cluster through snakemake-executor-plugin-slurm (README, "Running on a
# cluster"), from a login node in a clone on the shared filesystem:
#   .venv/bin/snakemake --profile profiles/slurm all
# Threads, runtime (minutes) and memory (MB) of every job are in the rules (workflow/rules/);
# this file says where the jobs go and how they are watched. profiles/default/ applies too.
executor: slurm
jobs: 100                      # jobs queued or running at once
latency-wait: 60               # s a finished job's outputs may take to show on the login node

default-resources:
  # EDIT: a partition of your cluster (`sinfo --summarize` lists them)
  slurm_partition: compute
  # EDIT: the account the jobs are charged to (`sacctmgr show associations user=$USER`);
  # delete the line where your cluster has no accounts
  slurm_account: dpnc

# The plugin's default status command, sacct, never answers where the cluster keeps no
# accounting database (no slurmdbd). squeue answers everywhere; where the cluster forgets
# finished jobs too soon for it (MinJobAge under 3 x the first status check, 40 s) the plugin
# falls back to sacct by itself.
slurm-status-command: squeue
