"""The simulation: model, compiled integrator and sensors advanced in chunks.

Also the offline loop into a bag, the scenario's ground truth, live configuration changes and
the pacing and flow control of a streamed run.

The top pure layer of the simulator: may import every layer below it (errors, model,
config, kernel, sensors, interfaces, bag); never rclpy, the nodes or the CLIs.
"""
