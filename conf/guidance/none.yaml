# NoMaD's plain goal-masked exploration sampling: nothing is applied between denoising steps.
_target_: odg.guidance.base.NoGuidance
