"""The composition root: the ``gearbox`` command dispatcher, ``bringup`` and the study.

The only place where :mod:`gearbox_sim` imports :mod:`gearbox_diagnostics`.
"""
