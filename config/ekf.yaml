# ekf_node on the UAV: robot_localization's ekf_localization_node parameters (names and
# meanings as its documentation gives them; a parameter left out takes its default) and this
# project's additions, turned on here. launch/ekf.launch loads this file into the node's
# private namespace (<rosparam command="load">); `snow_nav eval ekf` flies with it too.
# docs/ekf.md lists every parameter with its default; `snow_nav config ekf` prints this file
# as parsed.
# State order: x y z, roll pitch yaw, vx vy vz (body), vroll vpitch vyaw (body), ax ay az (body).
frequency: 30.0
sensor_timeout: 0.1
two_d_mode: false
publish_tf: true
map_frame: map
odom_frame: odom
base_link_frame: uav/base_link
world_frame: odom

# The UAV's IMU (orientation, rates, specific force). Gravity is removed with the filter's
# attitude (imu0_gravity_from_estimate, this project's: the message's own orientation
# leaks its noise into the acceleration).
imu0: /uav/imu/data
imu0_config: [false, false, false,
              true,  true,  true,
              false, false, false,
              true,  true,  true,
              true,  true,  true]
imu0_queue_size: 200
imu0_remove_gravitational_acceleration: true
imu0_gravity_from_estimate: true

# GPS, the standard way: navsat_transform_node (config/navsat.yaml) turns each fix into
# odometry/gps in odom (local ENU at the simulator's datum); fused here as odometry of x, y, z.
# The gate rejects the simulator's multipath outliers (standard deviations).
odom0: /uav/odometry/gps
odom0_config: [true,  true,  true,
               false, false, false,
               false, false, false,
               false, false, false,
               false, false, false]
odom0_queue_size: 20
odom0_pose_rejection_threshold: 4.0

# Process noise per second (the diagonal; 225 values for the full matrix). Velocity noise is
# low because the accelerometer biases are estimated (estimate_accel_bias).
process_noise_covariance: [0.0, 0.0, 0.0, 1e-4, 1e-4, 1e-4, 1e-5, 1e-5, 1e-5, 0.02, 0.02, 0.02, 4.0, 4.0, 4.0]
initial_estimate_covariance: [1.0, 1.0, 1.0, 0.1, 0.1, 0.3, 1.0, 1.0, 1.0, 0.1, 0.1, 0.1, 1.0, 1.0, 1.0]

# This project's additions (all off in robot_localization's behaviour):
coriolis: true                  # the w x v term of a body-frame velocity
estimate_accel_bias: true       # 3 accelerometer-bias states after the 15 (not published)
accel_bias_initial_covariance: 0.0025
accel_bias_process_noise: 1e-6
initialize_each_variable: true  # the first GPS position sets the position, whatever came first
# published only once the position is measured (not the zero pose before the first fix)
publish_once_measured: [true,  true,  true,
                        false, false, false,
                        false, false, false,
                        false, false, false,
                        false, false, false]
reorder_window: 0.02            # measurements wait 20 ms and are fused in stamp order
min_variance: 1e-6              # zero or unset variances raised to this
reset_on_time_jump_back: 1.0    # a stamp 1 s behind the filter resets it (a bag restarted)
