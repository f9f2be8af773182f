# Records and PNGs in the run directory only.
wandb: false
