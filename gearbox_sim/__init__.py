"""Gearbox simulator: the 26-DOF two-stage spur gearbox model, its sensors, recording and nodes.

Sub-packages by layer, each importing only the ones before it (``docs/architecture.md``):
errors <- model <- config <- kernel <- sensors <- interfaces <- bag <- simulation (pure, no
rclpy) <- ros <- nodes <- cli <- app (the composition root, the only place that imports
:mod:`gearbox_diagnostics`). ``test/test_architecture.py`` enforces the direction.
"""

__version__ = "0.1.0"
