# Direction cost (paper Eq. 6) applied with Eq. 5 during the final denoising steps.
# weight: the paper's w = 0.05.
# step_size (eta): not given by the paper; 1.0 makes eta*w = 0.05 per guided step, which turns a
#   unit-length step by roughly 10-15 degrees per guided step (the cosine's gradient is ~w/|delta|
#   times the Eq. 3 scale), enough to skew the fan over 3 steps without collapsing it (Fig. 5).
#   Its sensitivity is measured by conf/sweep/guidance.yaml.
# guide_steps: the final 3 of NoMaD's 10 DDPM steps ("once the sample is metric enough").
_target_: odg.guidance.direction.DirectionGuidance
weight: 0.05
step_size: 1.0
guide_steps: 3
eps: 1.0e-3
autograd: false   # true: autograd instead of the closed-form gradient (bit-exact replays of older runs with policy.engine=exact)
