"""Gearbox diagnostics: time-synchronous averaging, condition indicators and their node.

Sub-packages by layer: dsp <- condition <- pipeline (pure, no rclpy) <- nodes <- cli. They may
import the simulator's pure layers and :mod:`gearbox_sim.ros`, never its nodes or its app.
"""

__version__ = "0.1.0"
