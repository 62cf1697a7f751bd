# Defaults of the replay node (gearbox_sim/nodes/replay.py embeds the same values; a test checks
# they agree). Use: replay BAG --ros-args --params-file config/replay.yaml
replay:
  ros__parameters:
    bag: ""                    # bag folder or .mcap file (or the BAG argument)
    rate: 1.0                  # playback rate factor (2.0 = twice as fast)
    loop: false                # start again at the end
    start_offset: 0.0          # s into the bag to start from
    clock: false               # publish /clock (rosgraph_msgs/Clock) with the bag time
    clock_frequency: 100.0     # Hz of /clock (ros2 bag play's default is 40; 100 gives 10 ms steps)
    wait_for_subscribers: 0.0  # s to wait for a subscriber on every topic before starting
    qos_depth: 100             # keep-last depth of the publishers (reliable: 5 s of 20 Hz chunks)
    tick: 0.002                # s between looks at the clock: the timing resolution
    # topics: ["/gearbox/accelerometers"]       # unset = all topics of the bag
    # remap: ["/gearbox/accelerometers:=/acc"]  # bag topic:=published topic
