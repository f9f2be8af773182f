# Pass-through: the desired path direction is used unchanged (ablation odg_noca).
_target_: odg.selection.passthrough.PassThroughSelector
