# A short mission for the test suite (rust_nodes/cli/tests/mission.rs) and quick looks:
# the default scenario with the UGV's route cut to 40 % -> 56 % of the main road (about 35 m)
# and one drift forming on it while the UGV drives. Fields not given keep
# `snow_nav config sim`'s defaults.
#   snow_nav mission --seed 2 --arg sim_config:=$PWD/config/sim_short_mission.yaml
ugv_route: [0.40, 0.56]
forming_drifts: 1
drift_window_s: [25.0, 35.0]
drift_growth_s: [5.0, 8.0]
duration_s: 240.0
