# link_bridge's receiving side's counters since it started (published on /link/received at
# stats_hz). Index 0: control, 1: map, 2: telemetry, as in LinkStats.
Header header
bool up                          # the peer's bridge is connected now
uint64[3] msgs                   # delivered
uint64[3] bytes                  # payload bytes delivered
uint64[3] lost_msgs              # gaps in the sequence numbers (lost on the way, or never sent)
uint64[3] late_msgs              # older than the class's max_age_s on arrival: dropped
uint64[3] repeated_msgs          # a sequence number seen before: dropped
uint64 malformed_msgs            # no envelope, an unknown key, bytes that do not decode or fail
                                 # the channel's checks: dropped
float64 control_latency_p50_ms   # what the UGV's controller follows (controller_input: the
                                 # local trajectory with TEB): the sender's wall clock to ours;
                                 # NaN before any
float64 control_latency_p99_ms
float64 trajectory_latency_p50_ms # the local trajectory's
float64 trajectory_latency_p99_ms
float64 path_latency_p50_ms       # the global path's
float64 path_latency_p99_ms
