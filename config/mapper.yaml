# mapper_node and explorer_node parameters, with their defaults (launch/mapper.launch loads this
# file into both nodes' private namespaces; a test keeps it equal to the code's defaults;
# `snow_nav config mapper` prints them). rust_nodes/mapping/README.md explains the model.
# mapper:
#   resolution           OctoMap voxel edge (m)
#   sensor_model         OctoMap's log-odds model (its defaults: hit 0.7, miss 0.4, clamping 0.12/0.97)
#   max_range_m, min_range_m  returns outside are dropped (min: snowflakes near the lens; keep it
#                        below flight height minus the tallest tree)
#   free_tail_m          free space is ray-cast over the last metres before each return (<= 0: the
#                        whole ray, as insertPointCloud); what clears a vehicle or a shrinking drift
#   lazy_eval            OctoMap lazy updates (inner nodes refreshed before the tree is published/saved)
#   decimation           every n-th pixel in both directions (2: 160x120 rays from 320x240)
#   grid_half_m, grid_resolution  the 2D grids: a square of this half-width about the odom origin
#   elevation_alpha_min  the surface height is a running mean of hits, a new hit never weighing less
#   road_log_odds_hit/_miss/_clamp  road evidence per hit from the mask (road +hit, not road -miss)
#   min_hits             hits before a cell counts as observed
#   drift_height_m       above the ground model by this: drift (semantic 70)
#   obstacle_height_m    above by this: obstacle (semantic 100)
#   ground               the ground model (local quadratic, asymmetric re-weighting) on coarse_m
#                        cells over a +-window_m window; above_m / above_weight: cells higher than the
#                        fit lose weight; road_weight: road cells count this much more as ground
#   cost                 costmap: road / off_road base cost, raised snow ramps from raise_start_m to
#                        lethal at lethal_height_m, and stays lethal until lethal_hysteresis_m below
#                        it (0: off; drift flanks hovering round the height flickered); snow risen
#                        rise_lethal_m above its reference height over the ground (and half its
#                        neighbours by half that) is lethal at once, for rise_hold_s (a drift
#                        forming; 0: off); the reference follows the height with rise_follow_s; only
#                        cells within rise_range_m of the point under the camera are watched (see
#                        CostConfig::rise_lethal_m); round risen cells (where rise_zone_cells of
#                        them lie within 1 m) the rise_zone_m about them is lethal too while they
#                        are held (the drift to come; not within 1.6 m of the tracked UGV; 0: off;
#                        see CostConfig::rise_zone_m); snow risen rise_caution_m (less than
#                        rise_lethal_m; 0: off) is semantic 50 "rising" for rise_hold_s, its cost
#                        unchanged (the controller slows down for it; needs the rise rule on);
#                        costmap_2d inflation (inscribed radius 99, then 98 exp(-cost_scaling_factor
#                        (d - inscribed)) out to inflation_radius_m)
# explore (explorer_node; explore_lite's scheme):
#   area                 [xmin, ymin, xmax, ymax] to explore (odom, m); frontiers outside do not count
#   min_frontier_size    smaller clusters (cells) are ignored
#   potential_scale, gain_scale  cost = potential_scale * distance - gain_scale * size (m)
#   switch_margin_m      a new goal must be this much cheaper to replace the current one
#   progress_timeout_s, blacklist_radius_m  no progress for this long: the goal is blacklisted
#   target_scale, road_gain  only with a target on /explore/target (the mission's first phase):
#                        + target_scale * (distance to the target), - road_gain for a frontier cell
#                        touching the mapped road (m); a cluster's goal is then its cheapest cell
# node:
#   odom_frame, use_mask (false: depth alone), update_rate_hz (grids and /map/updates),
#   full_grid_period_s (whole grids re-published), cloud_period_s (/map/octomap_cloud when
#   subscribed; 0 never), ugv_exclusion_radius_m / ugv_track_timeout_s (returns near the tracked
#   UGV are left out), ugv_forget_on_track (when the track (re)starts, the raised cells of that
#   disc are forgotten: likely the UGV's body, mapped untracked), ugv_forget_body_m (while it is
#   tracked, each frame forgets the raised cells within this of it, up to obstacle_height_m high:
#   its body, mapped by a frame whose track was off; 0 off), sync_slop_s (depth-mask pairing), save_path (.bt on shutdown; "" never),
#   explore_rate_hz (explorer's goal rate)
mapper:
  resolution: 0.25
  sensor_model:
    prob_hit: 0.7
    prob_miss: 0.4
    clamping_min: 0.1192
    clamping_max: 0.971
  max_range_m: 60.0
  min_range_m: 8.0
  free_tail_m: 1.2
  lazy_eval: true
  decimation: 2
  grid_half_m: 110.0
  grid_resolution: 0.25
  elevation_alpha_min: 0.15
  road_log_odds_hit: 0.4
  road_log_odds_miss: 0.4
  road_log_odds_clamp: 3.0
  min_hits: 2
  drift_height_m: 0.3
  obstacle_height_m: 1.5
  ground:
    coarse_m: 1.0
    window_m: 9.0
    iterations: 6
    above_m: 0.12
    above_weight: 0.02
    road_weight: 10.0
  cost:
    road: 1
    off_road: 40
    raise_start_m: 0.15
    lethal_height_m: 0.45
    lethal_hysteresis_m: 0.1
    rise_lethal_m: 0.15
    rise_follow_s: 4.0
    rise_hold_s: 2.0
    rise_range_m: 10.0
    rise_zone_m: 2.0
    rise_zone_cells: 6
    rise_caution_m: 0.07
    inscribed_radius_m: 0.8
    inflation_radius_m: 1.8
    cost_scaling_factor: 3.0
explore:
  area:
  - -100.0
  - -100.0
  - 100.0
  - 100.0
  min_frontier_size: 40
  potential_scale: 3.0
  gain_scale: 1.0
  switch_margin_m: 10.0
  progress_timeout_s: 30.0
  blacklist_radius_m: 3.0
  target_scale: 3.0
  road_gain: 40.0
node:
  odom_frame: odom
  use_mask: true
  update_rate_hz: 2.0
  full_grid_period_s: 5.0
  cloud_period_s: 10.0
  ugv_exclusion_radius_m: 1.6
  ugv_track_timeout_s: 1.0
  ugv_forget_on_track: true
  ugv_forget_body_m: 1.3
  sync_slop_s: 0.005
  save_path: ''
  explore_rate_hz: 1.0
