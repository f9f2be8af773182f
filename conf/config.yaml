# odg: one episode (python run.py method=odg_full env=randobs) or a multirun of them (-m).
# Every group below is a registry: each option names its class/function with _target_.
defaults:
  - env: noobs
  - guidance: none            # set by the method
  - selector: none            # set by the method
  - replanner: none           # set by the method: none = plan once (the paper), onboard = replan
  - execution: sample0        # set by the method: how samples and d̂_trav become the PD waypoint
  - memory: none              # set by the method: none = per-frame BEV (the paper), rolling = obstacle memory
  - local_planner: none       # set by the method: none = the policy drives, mppi = classical MPPI baseline
  - localizer: none           # none = odometry from the known start (the paper), map = the pose matched against M
  - policy: nomad_sim
  - robot: turtlebot4
  - camera: oakd
  - mapper: overhead
  - planner: grid
  - segmenter: rdp
  - logger: local
  - episode: default
  - numerics: fast          # fast | exact | portable (odg/numerics_env.py)
  - sensors: ideal          # ideal | realistic | onboard | overhead | calibration | actuation (odg/sensors)
  - method: odg_full          # after the stages' groups: a method may set any stage's value (e.g. mapper.bev.margin)
  - override hydra/job_logging: none
  - override hydra/hydra_logging: none
  - _self_

path: 1          # 1-based index into env.paths
seed: 0          # episode seed: diffusion noise (and odometry noise, if enabled)
sweep_name: ${now:%Y-%m-%d_%H-%M-%S}
resume: true     # skip an episode whose complete record (same config hash) already exists
plot: true       # write trajectory.png
video: false     # write episode.mp4 (+ video_streams.npz to redraw it: runners/video.py)

hydra:
  callbacks:
    results_csv:
      _target_: odg.callbacks.WriteResultsCsv
    progress:  # one line for a whole multirun on stderr: done/total, failed, skipped, ETA
      _target_: odg.callbacks.SweepProgress
  run:
    dir: outputs/${now:%Y-%m-%d}/${now:%H-%M-%S}_${method.name}_${env.name}_p${path}_s${seed}
  sweep:
    dir: multirun/${sweep_name}
    subdir: ${odg_dirname:${hydra.job.override_dirname}}
  job:
    chdir: false
    config:
      override_dirname:
        kv_sep: "="
        item_sep: ","
        exclude_keys: [sweep, +sweep, sweep_name, resume, plot, video, hydra.launcher.n_jobs, logger, hydra.searchpath, hydra/launcher]
