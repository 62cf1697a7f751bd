"""The composition root: the ``gearbox`` command dispatcher and ``bringup``.

The only place where :mod:`gearbox_sim` imports :mod:`gearbox_diagnostics`.
"""
