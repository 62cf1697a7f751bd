"""The diagnostics' offline commands of ``gearbox`` (analyze, report, study).

May import the diagnostics' pure layers and the simulator's pure layers and CLIs.
"""
