"""Physics of the AUH beside its host ship: bodies, BEM database, RAOs, seas.

This package never imports gymnasium, stable-baselines3 or torch; Capytaine is
imported only by :mod:`hydro.bem.solve`.
"""

__version__ = "0.1.0"
