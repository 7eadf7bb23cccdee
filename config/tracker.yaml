# tracker_node parameters, with their defaults (launch/tracker.launch loads this file into the
# node's private namespace; a test keeps it equal to the code's defaults).
#   model            ONNX detector in YOLOv5's export layout (input images [1,3,S,S], output
#                    [1,N,5+nc]); empty = models/ugv_yolov5n.onnx of this checkout (models/README.md)
#   threads          ONNX Runtime intra-op threads
#   conf, iou        detection confidence and NMS IoU (YOLOv5's detect.py defaults)
#   odom_frame, base_link_frame   frames of /ugv/odometry and of the TF it publishes
#   sync_slop        RGB and depth whose stamps differ by at most this (s) are one frame
#   frequency        rate of /ugv/odometry (the track's prediction) while no camera frames come, Hz
#   debug_image      publish /ugv/tracker/debug (box: green tracked, yellow heading unresolved,
#                    red no pose; blue line: the heading)
#   travel_radius_m, travel_max_age_s  the commanded direction of travel (forward or backing
#                    up) is read off the `trajectory` topic within this distance (m) of the UGV,
#                    from a trajectory stamped at most this long (s) from the frame
#   pose.method      robust (default) or paper (Algorithm 1 exactly; rust_nodes/tracking/README.md)
#   pose.kernel_px   erosion/dilation kernel side (px)
#   pose.target_height_m  height above the ground of the point the box centre sees (UGV mid-body)
#   pose.min_mask_px      fewer vehicle pixels: no heading from this frame
#   pose.colour_threshold pixels whose RGB differs from the snow around the box by more (sum of
#                    |dR|+|dG|+|dB|) count as vehicle too
#   pose.front_is_higher  the UGV's taller end (cabin) is its front: full heading per frame
#   pose.front_min_height_diff_m  the ends' mean heights must differ by this much (m)
#   the heading (PCA of the mask on the ground) leaves out the mask pixels that are not the
#   vehicle, where at least min_mask_px are left (rust_nodes/tracking/README.md):
#   pose.ground_band_m    snow-coloured and lower than this above the ground: a shadow (0: off)
#   pose.snow_chroma      snow-coloured: the RGB channels within this of each other (0..255)
#   pose.snow_luma_frac   snow-coloured and at least this fraction as bright as the lit snow round
#                    the box: snow, at any height (a drift rising beside the UGV; 0: off)
#   pose.foliage_green_margin  green above red and blue by more than this: foliage (negative: off)
#   pose.body_max_height_m     higher than this above the ground: not the UGV (a canopy; 0: off)
#   pose.box_margin_px    farther than this outside the detector's box (negative: off)
#   track.accel_noise, track.yaw_accel_noise  process noise (m/s^2, rad/s^2)
#   track.position_sigma, track.yaw_sigma     measurement noise (m, rad); x3 for boxes at the edge
#   track.gate, track.yaw_gate                Mahalanobis gates (standard deviations)
#   track.init_speed   speed (m/s) above which motion fixes the heading when the front is unknown
#   track.lost_after   seconds without a fix before the track is lost (/ugv/tracking false)
#   track.flip_after   front cues in a row against the heading, backed by motion, to turn it round
#   track.flip_speed   speed (m/s) above which motion backs such a cue (the track's displacement
#                      in each of the last two seconds, the two within 45 deg)
#   track.reacquire_radius_m, track.reacquire_speed  a lost track restarts only within this radius
#                      of where it was lost, growing at this speed while lost (<= 0: anywhere);
#                      a detection beyond is a false one (the mission's controller stops the UGV
#                      while it is not tracked, so launch/mission.launch lowers the speed)
#   track.turning_radius_m, track.yaw_rate_margin  the yaw rate is held within (speed + 2 sigma)
#                      / turning radius + margin (rad/s): a car-like UGV turns no faster (<= 0: off)
#   track.keep_heading_s  a lost track restarted within this many seconds keeps its heading
#                      (before the front cue, which can be wrong for a UGV standing in snow)
#   track.yaw_hold_s   no yaw fused for this long: the yaw rate is taken as 0 (<= 0: off)
#   track.motion_speed, track.motion_gate  while the UGV clearly moves (above this speed, m/s,
#                      judged as for flip_speed), an axis more than motion_gate (rad) off its line
#                      of motion is not fused; above twice the speed a heading that far off is put
#                      back on it (<= 0: off)
#   track.travel_flip_after  while the UGV clearly moves (as for flip_speed) and was commanded one
#                      direction throughout the last 2 s, this many fixes in a row with the heading
#                      more than 90 deg from where that direction and the motion put it turn it
#                      round (0: off)
model: ""
threads: 2
conf: 0.25
iou: 0.45
odom_frame: odom
base_link_frame: ugv/base_link
sync_slop: 0.005
frequency: 10.0
debug_image: true
travel_radius_m: 1.5
travel_max_age_s: 1.0
pose:
  method: robust
  kernel_px: 3
  target_height_m: 0.575
  min_mask_px: 6
  colour_threshold: 60.0
  front_is_higher: true
  front_min_height_diff_m: 0.08
  ground_band_m: 0.3
  snow_chroma: 40.0
  snow_luma_frac: 0.8
  foliage_green_margin: 10.0
  body_max_height_m: 1.3
  box_margin_px: 1.0
track:
  accel_noise: 1.0
  yaw_accel_noise: 0.5
  position_sigma: 0.15
  yaw_sigma: 0.08
  gate: 5.0
  yaw_gate: 3.0
  init_speed: 0.3
  lost_after: 1.0
  flip_after: 5
  flip_speed: 0.35
  reacquire_radius_m: 6.0
  reacquire_speed: 2.0
  turning_radius_m: 1.96
  yaw_rate_margin: 0.2
  keep_heading_s: 10.0
  yaw_hold_s: 0.5
  motion_speed: 0.3
  motion_gate: 0.7
  travel_flip_after: 3
