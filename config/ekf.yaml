# ekf_node parameters (robot_localization-like names); every field with its default
# (`snow_nav config ekf` prints them). State order: x y z, roll pitch yaw, vx vy vz (body),
# vroll vpitch vyaw (body), ax ay az (body).
#   frequency               output rate of /uav/odometry/filtered and TF (Hz)
#   sensor_timeout          a sensor silent longer than this is reported (s); the filter predicts on
#   imu0_config, gps0_config  which state variables each sensor measures
#   *_rejection_threshold   Mahalanobis gate in standard deviations (.inf = none); GPS gating
#                           rejects multipath outliers
#   datum                   [lat, lon, alt] of the odom origin ([] = the first fix); the simulator's
#   yaw_offset              added to the IMU heading to make it ENU (rad)
#   imu0_gravity_from_estimate  remove gravity with the filter's attitude (robot_localization:
#                           the message's own; false gives its behaviour)
#   coriolis                include w x v in the body-velocity model (robot_localization: false)
#   reorder_window          measurements wait this long (s) and are fused in stamp order; older
#                           ones are rejected as late
#   reset_on_time_jump_back a stamp this far (s) behind the filter resets it (bag restarted)
#   min_variance            zero or unset variances are raised to this
#   estimate_accel_bias     3 accelerometer-bias states after the 15 (internal, not published);
#                           accel_bias_initial_covariance, accel_bias_process_noise (per second)
frequency: 30.0
sensor_timeout: 0.1
odom_frame: odom
base_link_frame: uav/base_link
imu0: /uav/imu/data
imu0_config:
- false
- false
- false
- true
- true
- true
- false
- false
- false
- true
- true
- true
- true
- true
- true
imu0_remove_gravitational_acceleration: true
imu0_gravity_from_estimate: true
imu0_pose_rejection_threshold: .inf
imu0_twist_rejection_threshold: .inf
imu0_linear_acceleration_rejection_threshold: .inf
gps0: /uav/gps/fix
gps0_config:
- true
- true
- true
- false
- false
- false
- false
- false
- false
- false
- false
- false
- false
- false
- false
gps0_pose_rejection_threshold: 4.0
datum:
- 46.55
- 8.05
- 2400.0
yaw_offset: 0.0
process_noise_covariance:
- 0.0
- 0.0
- 0.0
- 0.0001
- 0.0001
- 0.0001
- 0.00001
- 0.00001
- 0.00001
- 0.02
- 0.02
- 0.02
- 4.0
- 4.0
- 4.0
initial_estimate_covariance:
- 1.0
- 1.0
- 1.0
- 0.1
- 0.1
- 0.3
- 1.0
- 1.0
- 1.0
- 0.1
- 0.1
- 0.1
- 1.0
- 1.0
- 1.0
reorder_window: 0.02
min_variance: 1e-6
reset_on_time_jump_back: 1.0
gravity: 9.80665
estimate_accel_bias: true
accel_bias_initial_covariance: 0.0025
accel_bias_process_noise: 1e-6
coriolis: true
