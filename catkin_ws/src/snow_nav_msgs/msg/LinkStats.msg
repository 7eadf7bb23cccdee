# link_node's counters since it started (published on /link/stats at 1 Hz). Index 0: control
# (paths, the UGV's pose, tracking, heartbeat), 1: map (event-driven /map/updates, full costmap
# only when the UGV side lacks one), 2: telemetry (UAV odometry, mission state).
Header header
bool up                    # the link is up now
float64 budget_bytes_per_s
uint64[3] offered_bytes    # what the stack offered the link
uint64[3] sent_bytes       # what went over the air (framing included)
uint64[3] sent_msgs
uint64[3] lost_msgs        # sent and lost (the configured loss)
uint64[3] dropped_msgs     # never sent: stale, replaced by a newer one, or queue overflow
uint64[3] queued_msgs      # waiting now
uint64 stream_bytes        # streaming everything instead: full semantic + cost grids at every
                           # map update, and every message of the other channels
