# SLURM: jobs submitted through the executor plugin (pip install snakemake-executor-plugin-slurm).
# Resources come from each rule (the CFD adapters declare theirs); set your account and partition.
executor: slurm
jobs: 100
latency-wait: 60
rerun-triggers: [mtime, params, input, code]
default-resources:
  runtime: 30
  mem_mb: 2000
