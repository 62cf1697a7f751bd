"""From a stream of sensor messages to condition records per gear.

The message reader and chunk reassembly (``reader``, ``assembler``), the analyzer (``analysis``)
and the node's rules around it (``monitor``, ``inputs``), shared by the node and the offline
commands.

Pure; may import dsp, condition and the simulator's pure layers (model, config, sensors,
interfaces, bag).
"""
