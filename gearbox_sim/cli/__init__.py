"""The simulator's commands of ``gearbox`` (scenarios, stiffness, simulate, play, rebuild).

Each module has ``add_arguments(parser)`` and ``run(args)``; the dispatcher is
:mod:`gearbox_sim.app.gearbox`. May import every layer of :mod:`gearbox_sim` below it.
"""
