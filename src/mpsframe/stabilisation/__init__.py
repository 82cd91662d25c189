"""Stabilisers and pressure-gradient forms: numerical corrections chosen in the config.

- :mod:`~mpsframe.stabilisation.artificial_viscosity`: Monaghan's artificial viscosity (forces stage);
- :mod:`~mpsframe.stabilisation.collision`: the pairwise collision of Koshizuka et al. (stabilise stage);
- :mod:`~mpsframe.stabilisation.shifting`: Fickian particle shifting (stabilise stage);
- :mod:`~mpsframe.stabilisation.gradient`: the pressure-gradient forms difference,
  corrected and symmetric (gradient stage, exactly one per run).
"""
