"""Differentiable guidance costs on normalised NoMaD actions (paper Eq. 5-6, NaviDiffusor)."""

from odg.guidance.base import CostGuidance, GuidanceTarget, NoGuidance

__all__ = ["CostGuidance", "GuidanceTarget", "NoGuidance"]
