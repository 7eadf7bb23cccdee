# pure_pursuit_node parameters, with their defaults (launch/pure_pursuit.launch loads them; a test
# keeps this file equal to the code's defaults; `snow_nav config pursuit` prints them).
#   pursuit.desired_speed, max_speed, reverse_speed, max_yaw_rate   m/s, rad/s
#   pursuit.lookahead_time, min_lookahead, max_lookahead   lookahead = speed * time, clamped (m)
#   pursuit.regulated_min_radius   tighter path ahead: speed scaled by radius / this
#   pursuit.cost_slowdown_from     costlier cell under the UGV: speed down to 50 % at lethal
#   pursuit.approach_distance, min_approach_speed, goal_tolerance   slow-down to the goal and cusps
#   pursuit.approach_decel         > 0: within approach_distance the speed braking at this (m/s^2) allows,
#                                  sqrt(2 a d) (0: the speed scaled by d / approach_distance)
#   pursuit.cusp_tolerance         a cusp is reached this close (m), or once passed
#   pursuit.turning_radius         the vehicle's own minimum (curvature command clamp)
#   pursuit.curvature_feedforward  0: plain pure pursuit; 1: plus (the path's curvature - the arc from
#                                  the nearest path point to the same lookahead point): no corner cutting
#   pursuit.curvature_window       the path's curvature over this much of it (m)
#   pursuit.guard_cost, guard_distance  collision guard: stop while the path within guard_distance (m)
#                                  ahead crosses a cell costing guard_cost or more (100: lethal; 0: off)
#   pursuit.caution_distance, caution_speed  at most caution_speed (m/s) while the path within
#                                  caution_distance (m) ahead crosses snow the map sees rising (semantic
#                                  50, mapper cost.rise_caution_m) or a cell the guard stops for (0: off),
#                                  and for caution_hold_s (s) after it last did
#   node.rate_hz, timeout_s        command rate; inputs older than timeout stop the UGV
#   node.need_link                 also require /link/heartbeat
pursuit:
  desired_speed: 1.5
  max_speed: 2.5
  reverse_speed: 0.8
  max_yaw_rate: 1.0
  lookahead_time: 1.5
  min_lookahead: 1.2
  max_lookahead: 4.0
  regulated_min_radius: 6.0
  cost_slowdown_from: 50.0
  approach_distance: 2.0
  min_approach_speed: 0.15
  goal_tolerance: 0.3
  approach_decel: 0.0
  cusp_tolerance: 0.1
  turning_radius: 1.96
  curvature_feedforward: 1.0
  curvature_window: 0.5
  guard_cost: 100
  guard_distance: 2.5
  caution_distance: 6.0
  caution_speed: 0.5
  caution_hold_s: 3.0
node:
  odom_frame: odom
  rate_hz: 10.0
  timeout_s: 0.5
  need_link: false
