# teb_node parameters, with their defaults (launch/teb.launch loads them; a test keeps this file
# equal to the code's defaults; `snow_nav config teb` prints them). rust_nodes/planning/README.md.
#   teb.max_vel, max_vel_back, max_yaw_rate, max_acc   limits (m/s, rad/s, m/s^2)
#   teb.min_turning_radius     car-like kinematics (m); teb.min_obstacle_dist: clearance (m)
#   teb.dt_ref, dt_hysteresis  autoResize of the band; teb.dt_min, dt_max: interval bounds (s)
#   teb.weight_*               weights of the squared residuals (time, velocity, acceleration,
#                              non-holonomic kinematics, turning radius, obstacles, interval bounds)
#   teb.iterations             Levenberg-Marquardt iterations per optimisation; teb.max_poses
#   window_m, rate_hz          length of global path covered, re-optimisation rate
#   odom_frame
teb:
  max_vel: 1.5
  max_vel_back: 0.8
  max_yaw_rate: 1.0
  max_acc: 1.0
  min_turning_radius: 2.0
  min_obstacle_dist: 0.7
  dt_ref: 0.3
  dt_hysteresis: 0.1
  dt_min: 0.05
  dt_max: 2.0
  weight_time: 1.0
  weight_vel: 20.0
  weight_acc: 5.0
  weight_kinematics: 1000.0
  weight_turning_radius: 50.0
  weight_obstacle: 1000.0
  weight_dt_bounds: 100.0
  iterations: 8
  max_poses: 200
window_m: 12.0
rate_hz: 5.0
odom_frame: odom
