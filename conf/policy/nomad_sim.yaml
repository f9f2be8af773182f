# The project's own NoMaD, trained in simulation (runners/train_policy.py) and shipped in the repo.
name: nomad_sim
checkpoint: ${odg_asset:nomad_sim.pth}
num_samples: 8
num_diffusion_iters: 10
threads: 1       # one torch thread per episode: parallelism comes from the launcher's workers
engine: fast     # fast (U-Net as GEMMs, equal to ~1e-6) | exact (traced, bit-identical to eager) | eager
