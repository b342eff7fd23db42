# SLURM: jobs submitted through the executor plugin (pip install -e '.[slurm]').
# Resources come from each rule (the CFD adapters declare theirs); set your account and
# partition: `--slurm-account` / `default-resources: {slurm_account: .., slurm_partition: ..}`.
executor: slurm
jobs: 100
latency-wait: 60
# no code trigger: every rule's code param is the hash of the code its step runs (imports
# followed, workflow/rules/common.smk CODE), which Snakemake's trigger (the text of the rule's
# script:/run: line) would only duplicate, and a rule moved between script: and run:
# (scripts/common/in_process.py) would rerun the campaign's CFD
rerun-triggers: [mtime, params, input]
# a job that was killed (scancel -s KILL, a lost node) is redone, never reused
rerun-incomplete: true
default-resources:
  runtime: 30
  mem_mb: 2000
# The cores one SLURM job may take (always per job, never summed over the cluster): a group's
# steps that could run side by side are stacked in series to fit. Raise it to your nodes'.
cores: 2
# Short steps do not wait in the queue. The shortest (the surface mesh, the mode selection, the
# mode mapping, the projections, the GAF, the linearity check, the summary) are local rules: the
# Snakemake that submits the jobs runs them (in its own threads, scripts/common/in_process.py;
# the mapping as a process). The others travel with the step they follow: one SLURM job per
# forced run (a mirror pair's run; with cfd.batch: point, all the point's runs), one for the
# whole analysis (poles, sensitivities); the structure and the steady solve are a job each.
groups:
  cfd_unsteady: forced_run
  # cfd.batch: point (the surrogate): a point's forced runs
  cfd_forced_runs_of_point: forced_run
  cfd_forced_runs_of_point_second_amplitude: forced_run
  cfd_unsteady_second_amplitude: forced_run
  # motion.excitation: mirror_pairs: the pair's run
  cfd_mirror_pair: forced_run
  cfd_mirror_pair_second_amplitude: forced_run
  stability: analysis
  stability_reference: analysis
  rfa: analysis
  flutter_margin: analysis
  pole_sensitivity: analysis
  sweep: analysis
