"""Controllers, training and evaluation (SB3, PID, LQR) on top of :mod:`auh_gym`."""
