# link_bridge parameters, with their defaults (launch/uav.launch and launch/ugv.launch load this
# file; a test keeps it equal to the code's defaults; `snow_nav config link_bridge` prints them).
# rust_nodes/link/src/lib.rs explains the link: Zenoh between the robots' bridges, the paper's
# classes as Zenoh priorities (control > map updates > telemetry).
#   role                        uav: takes the channels from this master and sends them;
#                               ugv: publishes what arrives under prefix
#   zenoh.listen, zenoh.connect Zenoh endpoints (tcp/ADDRESS:PORT) of the radio session; by
#                               default the UGV listens and the UAV connects to it. A udp/ endpoint
#                               beside the tcp/ one (both sides) carries the fast lane (heartbeat,
#                               local trajectory) out of TCP's retransmissions. Never listen on
#                               0.0.0.0 where strangers can reach it: name the radio's address
#   auth.user, auth.password    Zenoh user/password authentication: the connecting side's
#   auth.password_file          or a file holding the password (kept off the parameter server)
#   auth.dictionary_file        the listening side's accepted users (lines user:password)
#   prefix                      received topics: prefix + the channel's name (/link/ugv/odometry)
#   heartbeat_hz                /link/heartbeat rate (the UAV sends it, control class); the UGV's
#                               controller (need_link) stops when heartbeats stop arriving
#   budget.budget_bytes_per_s, burst_bytes
#                               token bucket for map updates and telemetry (control is never held)
#   budget.overhead_bytes       framing counted per message
#   budget.queue_limit          messages held per class at most (the oldest are dropped)
#   budget.max_age_s            control, map, telemetry older than this (s) are dropped, when sent
#                               and when received (the robots' clocks must agree)
#   tick_hz                     the UAV side's clock for what the budget holds back
#   stats_hz                    /link/stats (uav) and /link/received (ugv) rate
#   controller_input            the channel the UGV's controller follows: /ugv/local_trajectory
#                               (TEB), or /ugv/global_path; its latency is /link/received's
#                               control latency
#   sim_wires.listen, connect   simulation only: a second session for the simulator's /clock to
#                               the UGV host and /ugv/cmd_vel back, outside the radio; empty: none
role: ugv
zenoh:
  listen:
  - tcp/127.0.0.1:7447
  connect: []
auth:
  user: ''
  password: ''
  password_file: ''
  dictionary_file: ''
prefix: /link
heartbeat_hz: 10.0
budget:
  budget_bytes_per_s: 250000.0
  burst_bytes: 64000.0
  overhead_bytes: 32
  queue_limit: 400
  max_age_s:
  - 0.5
  - 30.0
  - 2.0
tick_hz: 50.0
stats_hz: 1.0
controller_input: /ugv/local_trajectory
sim_wires:
  listen: []
  connect: []
