"""The calibration workflow: measured RAOs against the model, the missing effect named, fitted and reported.

``data`` reads measured RAO tables and time series, ``case`` describes an experiment, ``model`` is the
frequency-domain model of that experiment with switchable effects, ``effects`` is the library of effects,
``fit`` detects, ranks, fits and selects them, ``report`` writes the results, ``cli`` is ``auh calibrate``.
"""
