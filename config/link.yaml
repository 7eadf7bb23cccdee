# link_node parameters, with their defaults (launch/mission.launch loads this file; a test keeps
# it equal to the code's defaults; `snow_nav config link` prints them).
# rust_nodes/mission/src/link.rs explains the model: strict priority control > map > telemetry.
#   link.budget_bytes_per_s, burst_bytes  token bucket: the radio's throughput and burst (bytes)
#   link.overhead_bytes            framing counted per message (and per fragment)
#   link.loss                      probability that a sent message (fragment) is lost
#   link.latency_s                 one-way latency
#   link.outages                   scheduled outages [[start_s, duration_s], ...] in ROS time
#   link.mtu_bytes                 larger messages go as fragments of this size
#   link.queue_limit               queued messages per class at most (the oldest are dropped)
#   link.max_age_s                 control, map, telemetry older than this are dropped unsent
#   link.seed                      the loss draws
#   prefix                         UGV-side topics: prefix + UAV-side name (/link/ugv/odometry)
#   tick_hz                        the link's clock (sends and deliveries)
#   heartbeat_hz                   /link/heartbeat rate; the UGV's controller (need_link) stops
#                                  when heartbeats stop arriving
link:
  budget_bytes_per_s: 250000.0
  burst_bytes: 64000.0
  overhead_bytes: 32
  loss: 0.0
  latency_s: 0.02
  outages: []
  mtu_bytes: 8000
  queue_limit: 400
  max_age_s:
  - 0.5
  - 30.0
  - 2.0
  seed: 1
prefix: /link
tick_hz: 50.0
heartbeat_hz: 5.0
