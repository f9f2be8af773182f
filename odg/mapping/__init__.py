"""Depth back-projection, height classification, occupancy and BEV grids (paper §3.1, §3.3.2)."""
