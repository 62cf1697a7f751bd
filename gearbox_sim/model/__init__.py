"""The gearbox model: the physics of seed paper eqs. [4]-[33].

Gear geometry, mesh stiffness, friction, tooth errors, mesh tables and the equations of motion.

Pure numpy / scipy; imports only :mod:`gearbox_sim.errors`. Functions take SI values or
duck-typed configuration sections, so the model does not depend on how a configuration is loaded.
"""
