# The short course (config/sim_short_mission.yaml) with the drift forming earlier in the run:
# from 15 to 22 s of scenario time, when exploration is over and the UGV is setting off, 20 m
# short of it, so that it forms ahead of the UGV rather than under it (sim_short_mission.yaml
# times it for the UGV's arrival). Fields not given keep `snow_nav config sim`'s defaults.
#   snow_nav batch --seeds 1..11 --arg sim_config:=$PWD/config/sim_short_mission_ahead.yaml
ugv_route: [0.40, 0.56]
forming_drifts: 1
drift_window_s: [15.0, 22.0]
drift_growth_s: [5.0, 8.0]
duration_s: 240.0
