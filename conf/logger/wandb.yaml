# Adds wandb: config, metrics, the trajectory image. Offline unless WANDB_MODE=online is set;
# files go under the run directory, never the repo root.
wandb: true
project: odg
mode: ${oc.env:WANDB_MODE,offline}
