# One snow drift of the simulator's scenario (ground truth, published on /sim/drifts).
# Drifts are elliptical mounds; "forming" drifts grow on the road during a run so that the
# planner has to re-route.
uint8 STATE_PRESENT=0      # in the world from the start
uint8 STATE_SCHEDULED=1    # will form later (height still 0)
uint8 STATE_FORMING=2      # growing now
uint8 STATE_FORMED=3       # reached its full height during the run

uint32 id
geometry_msgs/Point center   # map frame (ENU), metres; z = terrain height at the centre
float32 radius_major         # m, half-length along yaw
float32 radius_minor         # m, half-width
float32 yaw                  # rad, ENU
float32 full_height          # m, height of the crest when fully formed
float32 current_height       # m, height of the crest now
float64 start_time           # s of sim time at which forming starts (0 for present drifts)
float64 growth_duration      # s to reach full height
bool on_road
uint8 state
