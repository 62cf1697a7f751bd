"""Condition assessment: indicator values to OK / WARN / ERROR, learned baselines.

Pure; may import :mod:`gearbox_diagnostics.dsp` and :mod:`gearbox_sim.errors`.
"""
