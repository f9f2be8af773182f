# The project's own NoMaD, trained in simulation (runners/train_policy.py) and shipped in the repo.
# Since the v10 swap it is v10's weights (odg/assets/nomad_sim_v10.pth: v8 + 2,500 steps with the goal
# encoder trained under the goal-pose loss), the first candidate that holds every gate of
# runners/eval_policy.py at 1 and 2 threads (docs/results/policy_eval_v10/). The earlier default is
# policy=nomad_sim_v1; tables made before the swap replay with it (docs/policy.md).
name: nomad_sim
checkpoint: ${odg_asset:nomad_sim_v10.pth}
num_samples: 8
num_diffusion_iters: 10
threads: 1       # one torch thread per episode: parallelism comes from the launcher's workers
engine: fast     # fast (U-Net as GEMMs, equal to ~1e-6) | exact (traced, bit-identical to eager) | eager | onnx (fast in ONNX Runtime) | openvino (fast built in OpenVINO)
