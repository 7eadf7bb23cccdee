# mission_node parameters, with their defaults (launch/mission.launch loads this file; a test
# keeps it equal to the code's defaults; `snow_nav config mission` prints them).
# rust_nodes/mission/src/behaviour.rs explains the phases: explore -> return -> escort -> done.
#   behaviour.goal                 the UGV's goal in odom: x, y (m), yaw (rad), if not from the topic
#   behaviour.goal_seen_radius_m, goal_seen_fraction  exploring ends when this fraction of the
#                                  cells within this radius of the goal is mapped
#   behaviour.explore_timeout_s    ... or after this long exploring
#   behaviour.escort_ahead_m       escorting: the UAV holds this far ahead of the UGV on the path
#   behaviour.altitude_m           flight altitude in odom (<= 0: the UAV's altitude at the start)
#   behaviour.over_radius_m        the UAV is over the UGV within this horizontal distance
#   behaviour.track_timeout_s      /ugv/odometry older than this: the track is lost
#   behaviour.goal_retry_s         the goal is re-sent this often until the planner answers
#   behaviour.goal_tolerance_m, goal_settle_s  done when the tracked UGV has been this close to
#                                  the goal for this long (s), tracked all along...
#   behaviour.goal_still_m         ...moving less than this (m) meanwhile (not driving through)
#   behaviour.stall_progress_m, stall_timeout_s  escorting, the UGV must come this much closer
#                                  to the goal along the path (m) in this long (s), else the goal
#                                  is sent again (a re-plan from the UGV); <= 0: off
#   goal_from_topic                take the goal from /mission/goal (sim_node publishes the
#                                  scenario's; an operator may too) and wait for it; false: behaviour.goal
#   odom_frame, rate_hz            frame of everything; behaviour steps per second
#   exit_after_done_s              exit this long after done (< 0: keep running); the mission
#                                  launch marks the node required, so this ends the launch
behaviour:
  goal:
  - 0.0
  - 0.0
  - 0.0
  goal_seen_radius_m: 6.0
  goal_seen_fraction: 0.6
  explore_timeout_s: 240.0
  escort_ahead_m: 6.0
  altitude_m: 0.0
  over_radius_m: 4.0
  track_timeout_s: 1.5
  goal_retry_s: 5.0
  goal_tolerance_m: 1.0
  goal_settle_s: 2.0
  goal_still_m: 0.5
  stall_progress_m: 1.0
  stall_timeout_s: 30.0
goal_from_topic: true
odom_frame: odom
rate_hz: 5.0
exit_after_done_s: -1.0
