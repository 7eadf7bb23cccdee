# planner_node parameters, with their defaults (launch/planner.launch loads them; a test keeps this
# file equal to the code's defaults; `snow_nav config planner` prints them). rust_nodes/planning/README.md.
#   planner.turning_radius_m   radius of the Reeds-Shepp paths (the UGV: 1.96 m; the margin is for slip)
#   planner.circles_x_m        footprint circles along the body; radius = the costmap's inscribed 0.8 m
#   planner.max_cost           a circle centre on a cell this costly (99: inscribed) collides
#   planner.allow_unknown, unknown_cost   unknown cells: allowed at this cost, or not
#   planner.cost_weight        cost per metre = 1 + cost_weight * cell cost / 100
#   planner.planning_time_s, replanning_time_s, simplify_time_s   RRT* time for a goal / after a
#                              blocking map change; cost-aware shortcuts after it
#   planner.retry_time_max_s   a retry (no path; the UGV stands) that finds nothing doubles the
#                              next one's time from planning_time_s up to this
#   planner.blocked_keep_m     the map blocks the path and a re-plan finds nothing: the path is
#                              kept up to this far before the block (the UGV drives on while
#                              retries look for a way) if 1 m or more is left ahead; 0: stop at once
#   planner.repair_beyond_m, repair_margin_m   the map blocks the path this far ahead or more: first
#                              only the stretch from this margin before the block to this margin
#                              past it is planned again, the path kept before and after (0: off,
#                              the default: its repairs looped; rust_nodes/planning/README.md)
#   planner.repair_max_ratio, repair_max_extra_m   a repair's way round is dropped (the whole way
#                              re-planned) if longer than ratio x the stretch it replaces + extra (m)
#   planner.repair_max_in_a_row  repairs at most with no whole plan between; then the whole way
#   planner.sample_margin_m    RRT* samples within the box round start and goal grown by this,
#                              doubled for each retry that found nothing; 0: the whole costmap
#   planner.plan_clearance_m   a new path keeps this much more clearance than the footprint's where
#                              it can: cells this close to a collision cell cost 98 (max_cost - 1)
#                              at least for the plan; a path is blocked only by the map as it is (0: off)
#   planner.planner            rrtstar or informed (InformedRRTstar)
#   planner.seed               seed of each plan's random streams (mixed with the map, start, goal, time)
#   planner.iterations_1s      RRT* iterations of a 1 s plan (x sqrt(t) for t s): the same request,
#                              the same path (the time still caps it); 0: as many as the time allows
#   planner.step_m             spacing of the path's poses
#   planner.recheck_margin_m   changes within this of the rest of the path make it be checked
#   planner.road_sample_bias, road_sample_cost   share of RRT* samples drawn on cells this cheap
#   planner.reverse_factor, cusp_penalty_m       reversing costs more; each cusp as metres of road
#   planner.replan_brake_mps2, replan_latency_s  a re-plan while moving starts where the UGV can
#                              stop on its path (braking at this after the latency); 0: from its pose
#   planner.offpath_replan_m     the tracked UGV this far from its path: re-plan from it (0: off)
#   planner.at_goal_m            the tracked UGV this close to the goal: nothing re-plans (mission_node's
#                              goal_tolerance_m; 0: off)
#   planner.goal_tolerance_m     a goal whose footprint is not clear: planned to at the nearest clear
#                              pose (same heading) within this (m; move_base's default_tolerance; 0: off)
#   planner.near_goal_unknown_m  a goal this close to the start: the unknown cells within this (+ a cell)
#                              of the start are passable, as the footprint's (the mapper's
#                              ugv_exclusion_radius_m, the disc it leaves out round the UGV; 0: off)
#   planner.retreat_within_m     a block (or rise) this close ahead of a re-plan's start, the way the
#                              UGV goes: the new path may not begin that way (0: off)
#   planner.rising_replan_cost, rising_horizon_m   re-costing: the cost under the path within the
#                              horizon (m) ahead risen this much since planning: re-plan (0: off)
#   planner.rising_keep_margin  ...and take the path found only if it costs less than (1 - this) x the
#                              current path's rest, both on the map now (negative: always, as before)
#   planner.cusp_reconnect_rad, cusp_reconnect_m   a cusp reached with the heading (rad) or place (m)
#                              off by more: the stretch after it re-connected from the UGV (0 rad: off)
#   planner.cusp_reconnect_min_m, cusp_reconnect_max_m   ... to a pose of the path this far beyond it
#   node.odom_frame            frame of costmap, odometry, goals and path
planner:
  turning_radius_m: 3.0
  circles_x_m:
  - -0.45
  - 0.0
  - 0.45
  max_cost: 99
  allow_unknown: false
  unknown_cost: 60.0
  cost_weight: 10.0
  planning_time_s: 2.0
  replanning_time_s: 0.15
  retry_time_max_s: 8.0
  blocked_keep_m: 3.0
  repair_beyond_m: 0.0
  repair_margin_m: 4.0
  repair_max_ratio: 1.5
  repair_max_extra_m: 4.0
  repair_max_in_a_row: 2
  sample_margin_m: 10.0
  plan_clearance_m: 0.4
  simplify_time_s: 0.05
  planner: rrtstar
  seed: 1
  iterations_1s: 0.0
  step_m: 0.25
  recheck_margin_m: 1.5
  road_sample_bias: 0.7
  road_sample_cost: 10
  reverse_factor: 3.0
  cusp_penalty_m: 10.0
  replan_brake_mps2: 0.8
  replan_latency_s: 0.3
  offpath_replan_m: 2.0
  at_goal_m: 1.0
  goal_tolerance_m: 0.5
  near_goal_unknown_m: 1.6
  retreat_within_m: 4.0
  rising_replan_cost: 25
  rising_horizon_m: 20.0
  rising_keep_margin: 0.05
  cusp_reconnect_rad: 0.05
  cusp_reconnect_m: 0.1
  cusp_reconnect_min_m: 2.0
  cusp_reconnect_max_m: 15.0
node:
  odom_frame: odom
