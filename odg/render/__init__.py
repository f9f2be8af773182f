"""Drawing from arrays and records: one episode's trajectory figure, the guidance and selection
figures (paper Figs. 5 and 7), the per-step video streams and the video drawn from them, and the
Rerun recording. Both the closed loop (:mod:`odg.eval`, which writes an episode's pictures) and
the analysis (:mod:`odg.analysis`, which draws sweeps) use it; it imports neither, nor the
simulator, the policy or the factory."""
