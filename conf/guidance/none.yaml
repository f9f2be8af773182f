# NoMaD's plain goal-masked exploration sampling: nothing is applied between denoising steps.
_target_: odg.guidance.base.NoGuidance
autograd: false   # true: autograd instead of the closed-form gradient (bit-exact replays of older runs with policy.engine=exact)
