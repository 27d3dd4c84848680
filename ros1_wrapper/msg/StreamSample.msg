# One sample of the 1 kHz joint-velocity stream (diagnostics, ~stream): the same values as the
# command topic, with the stream's own sample index, so that a subscriber can take finite
# differences over exactly 1 ms whatever the delivery timing (consecutive indices = 1 ms apart).
std_msgs/Header header          # stamp: wall time at which the sample was emitted
uint64 index                    # sample number since the stream started
float64[] velocity              # [rad/s], joint order of ~joint_names
uint8 state                     # rg_stream_state: 0 tracking, 1 ramping down, 2 stopped
