"""The diagnostics' offline commands of ``gearbox`` (analyze, report).

May import the diagnostics' layers below it, the simulator's pure layers and
:mod:`gearbox_sim.ros`; never the simulator's nodes, commands or app.
"""
