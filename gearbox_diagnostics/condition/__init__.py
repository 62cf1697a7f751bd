"""Condition assessment: indicator values to OK / WARN / ERROR, and a gear's combined state.

The rules and learned baselines (``thresholds``), the state of a gear from its channels
(``gear_state``: level, voted suspected tooth, severity) and when it is STALE (``staleness``).

Pure; may import :mod:`gearbox_diagnostics.dsp` and :mod:`gearbox_sim.errors`.
"""
