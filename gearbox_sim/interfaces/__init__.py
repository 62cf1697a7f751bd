"""The ROS interfaces of ``gearbox/msg``, without a middleware: types, definitions, conversion.

Message classes by name, their definitions and type hashes, and the conversion between sensor
chunks and messages.

May import the layers below (errors ... sensors) and the generated ``gearbox.msg``; never rclpy.
"""
