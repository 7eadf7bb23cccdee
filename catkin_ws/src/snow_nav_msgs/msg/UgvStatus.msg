# Ground truth about the UGV's contact with the snow (simulator, /sim/ugv/status).
Header header
bool stuck            # in a drift deeper than the stuck depth: wheels spin, no motion
bool collided         # touched a tree or rock (the UGV stops)
bool on_road          # centre of the footprint on packed road
float32 drift_depth   # m of drift snow under the UGV
float32 wheel_speed   # m/s commanded after limits
float32 ground_speed  # m/s actually made good
