# The official NoMaD weights (nomad.pth from visualnav-transformer), full-size architecture:
#   python run.py policy=nomad_official policy.checkpoint=/path/to/nomad.pth
name: nomad_official
checkpoint: ???
num_samples: 8
num_diffusion_iters: 10
threads: 1
engine: fast     # fast (U-Net as GEMMs, equal to ~1e-6) | exact (traced, bit-identical to eager) | eager | onnx (fast in ONNX Runtime) | openvino (fast built in OpenVINO)
