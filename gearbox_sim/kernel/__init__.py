"""The compiled integrator: the C kernel's loader and the chunked fixed-step RK4 integration.

May import errors, model and config.
"""
