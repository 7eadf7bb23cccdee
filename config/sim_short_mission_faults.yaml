# The short mission (config/sim_short_mission.yaml) with a GPS outage of 8 s at 15 s of
# scenario time, for the robustness test (rust_nodes/cli/tests/mission.rs), which also takes the
# link down and kills the tracker while the UGV drives.
ugv_route: [0.40, 0.56]
forming_drifts: 1
drift_window_s: [25.0, 35.0]
drift_growth_s: [5.0, 8.0]
duration_s: 240.0
gps:
  outages: [[15.0, 8.0]]
