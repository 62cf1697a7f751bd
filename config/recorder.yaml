# Defaults of the recorder node (gearbox_sim/nodes/recorder.py embeds the same values; a test
# checks they agree). Use: recorder --ros-args --params-file config/recorder.yaml
recorder:
  ros__parameters:
    output: ""                 # bag folder; "" = rosbag2_<date>-<time> in the working directory
    # topics: ["/gearbox/accelerometers"]  # unset = every topic (then regex / exclude filter)
    regex: ""                  # record only topics matching this regex ("" = all)
    exclude: ""                # never record topics matching this regex
    include_hidden: false      # hidden topics (a name part starting with "_"), as ros2 bag
    discovery_period: 0.5      # s between looks for topics that appear later (0 = only at start)
    compression: zstd          # MCAP chunk compression, as ros2 bag record -s mcap (zstd|lz4|none)
    chunk_size: 1048576        # bytes of uncompressed data per chunk: the most a SIGKILL loses
    split_size: 0              # bytes per .mcap file before starting the next (0 = no split)
    split_duration: 0.0        # s per .mcap file before starting the next (0 = no split)
    flush_period: 1.0          # s: the longest a message waits in the open chunk (crash loss bound)
    queue_size: 10000          # messages the writer queue holds before dropping (counted, logged)
    queue_bytes: 268435456     # bytes the writer queue holds (256 MiB: ~50 s of the 50 kHz stream)
    qos_depth: 0               # subscription history: 0 = keep all (a reliable publisher is
                               # slowed, never overrun: a keep-last reader loses samples at
                               # the highest rate); N = keep last N
    status_period: 1.0         # s between recorder statuses on /diagnostics (0 = none)
