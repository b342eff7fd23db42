# Local runs: both cores, results kept when a job fails elsewhere, reruns on parameter changes.
cores: 2
keep-going: false
printshellcmds: true
rerun-triggers: [mtime, params, input, code]
# a job that was killed (SIGKILL, out of memory) is redone, never reused (after --unlock)
rerun-incomplete: true
