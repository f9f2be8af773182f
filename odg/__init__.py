"""odg — overhead-camera direction-guided NoMaD (ODG-NoMaD) research framework."""

__version__ = "0.1.0"
