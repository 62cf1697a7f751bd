"""Sensor models (encoders, accelerometers, tachometers) and the sensor chunk they fill.

May import errors, model, config and kernel.
"""
