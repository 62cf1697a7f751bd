"""From a stream of sensor chunks to indicator results per gear.

The analyzer and the chunk reassembly, shared by the node and the offline commands.

Pure; may import dsp, condition and the simulator's pure layers (model, interfaces, bag).
"""
