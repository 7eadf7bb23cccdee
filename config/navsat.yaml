# navsat_transform_node on the UAV: robot_localization's navsat_transform parameters (docs/ekf.md)
# and this project's additions. The world frame (odom) is the local ENU tangent plane at the
# simulator's datum, as ekf_node's gps0 input takes it: latitude, longitude, heading (0 = east)
# and, this project's fourth value, the origin's altitude.
frequency: 30.0
use_local_cartesian: true
wait_for_datum: true
datum: [46.55, 8.05, 0.0, 2400.0]
magnetic_declination_radians: 0.0
yaw_offset: 0.0
zero_altitude: false
publish_filtered_gps: true
broadcast_cartesian_transform: false
