# Local runs: both cores, results kept when a job fails elsewhere, reruns on parameter changes.
cores: 2
# the short steps that are rules with run: (scripts/common/in_process.py) in threads of this
# process, not in a process each
force-use-threads: true
keep-going: false
printshellcmds: true
# no code trigger: every rule's code param is the hash of the code its step runs (imports
# followed, workflow/rules/common.smk CODE), which Snakemake's trigger (the text of the rule's
# script:/run: line) would only duplicate, and a rule moved between script: and run:
# (scripts/common/in_process.py) would rerun the campaign's CFD
rerun-triggers: [mtime, params, input]
# a job that was killed (SIGKILL, out of memory) is redone, never reused (after --unlock)
rerun-incomplete: true
