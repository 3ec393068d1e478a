"""The frequency-domain commands' defaults, in a module light enough for the command line to read at start-up."""

STATION_MAP_DAMPING_RATIO = 0.1
"""Roll/pitch damping ratio of ``auh hydro station-map``, ``auh hydro drift`` and the report's maps and RAO figures
(their default, kept at the assumed 0.1 of the maps published so far; the simulator's calibrated ratio is
:attr:`hydro.sim.config.DampingConfig.roll_pitch_damping_ratio`)."""
