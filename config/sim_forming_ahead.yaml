# A stress test of the reaction to a drift forming in front of the UGV: the short course
# (config/sim_short_mission.yaml) with its drift starting when the UGV first comes within
# drift_trigger_ugv_m of its centre (the drawn window is put after the mission's end), so that
# every run meets the case that the short course's drawn times hit only now and then (the UGV
# 2-5 m from the centre at the onset). Fields not given keep
# `snow_nav config sim`'s defaults.
#   snow_nav batch --seeds 1..11 --duration 200 --arg sim_config:=$PWD/config/sim_forming_ahead.yaml
ugv_route: [0.40, 0.56]
forming_drifts: 1
drift_window_s: [400.0, 410.0]
drift_growth_s: [5.0, 8.0]
drift_trigger_ugv_m: 6.0
duration_s: 240.0
