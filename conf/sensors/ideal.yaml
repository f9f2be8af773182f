# Ideal sensors (the default, as the paper's simulation): exact depth on both cameras, the overhead
# camera's pose known exactly, the drive doing what it is told at once. Adds nothing to the
# records or the config hash (odg/config.py _NEUTRAL_DEFAULTS).
_target_: odg.sensors.Sensors
