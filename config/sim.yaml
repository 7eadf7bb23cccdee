# snow_sim scenario configuration: every field with its default (`snow_nav sim config` prints
# this). Pass a copy with your changes as sim.launch's config:=FILE (fields left out keep
# their defaults). Units: metres, seconds, radians unless a name says _deg or _hz.
# Named scenarios (scenario:=static | gps_outage | track | survey) change forming_drifts /
# gps.outages / track_course / road_survey and the drift timing.
name: default
weather: clear
duration_s: 120.0
time_offset_s: 1.0
world:
  size_m: 200.0
  resolution: 0.1
  relief_m: 6.0
  branches:
  - 1
  - 3
  tree_density:
  - 0.45
  - 0.025
  rock_density: 0.1
  initial_drifts:
  - 2
  - 4
camera:
  width: 320
  height: 240
  hfov_deg: 70.0
  rate_hz: 10.0
  distortion:
  - 0.0
  - 0.0
  - 0.0
  - 0.0
  - 0.0
  - 0.0
  - 0.0
  - 0.0
depth:
  sigma_a: 0.01
  sigma_b: 0.00015
  dropout: 0.01
  max_range: 60.0
  flake_returns: 0.3
imu:
  rate_hz: 100.0
  accel_noise: 0.03
  gyro_noise: 0.002
  accel_bias_walk: 0.0005
  gyro_bias_walk: 0.00002
  accel_bias_init: 0.03
  gyro_bias_init: 0.001
  orientation_noise_rp: 0.005
  orientation_noise_yaw: 0.01
  yaw_offset: 0.0
gps:
  rate_hz: 5.0
  sigma_h: 0.3
  sigma_v: 0.5
  bias_sigma_h: 0.05
  bias_sigma_v: 0.1
  bias_tau: 300.0
  outlier_prob: 0.01
  outlier_m:
  - 3.0
  - 10.0
  outages: []
  datum:
    lat_deg: 46.55
    lon_deg: 8.05
    alt_m: 2400.0
uav:
  altitude_m: 25.0
  max_speed: 5.0
  max_accel: 2.5
  kp: 0.8
  kd: 1.6
  tilt_tau: 0.15
  max_yaw_rate: 0.6
  wind_sigma: 0.25
  wind_tau: 2.0
  lane_spacing_m: 25.0
  accept_radius_m: 2.0
ugv:
  wheelbase: 1.2
  max_steer: 0.55
  max_speed: 2.5
  max_accel: 1.0
  cmd_timeout: 0.5
  slip_road: 0.04
  slip_powder: 0.18
  slip_per_drift_m: 0.6
  lateral_road: 0.03
  lateral_powder: 0.12
  stuck_depth: 0.5
  slip_noise: 0.3
  radius: 0.8
forming_drifts: 2
drift_window_s:
- 20.0
- 90.0
drift_growth_s:
- 8.0
- 20.0
detour_clearance_m: 4.0
truth_rate_hz: 50.0
ugv_route:
- 0.15
- 0.75
track_course: false
road_survey: false
