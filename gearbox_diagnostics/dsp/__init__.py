"""Signal processing: synchronous averaging, derived signals, condition indicators.

Time-synchronous averaging in blocks and streaming, the regular / residual / difference and
demodulated signals, and the indicators (FM4, NA4, ...).

Pure numpy / scipy; may import only :mod:`gearbox_sim.errors`.
"""
