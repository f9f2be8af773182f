# Records + a Rerun recording of the episode (episode.rrd in the run directory: open it with
# `rerun <run_dir>/episode.rrd` and scrub by control step or sim time). Drawn after the episode
# from video_streams.npz (odg/render/rerun_log.py); the episode itself is unchanged.
wandb: false
rerun: true
