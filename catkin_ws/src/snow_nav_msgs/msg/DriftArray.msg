# All drifts of the scenario and their state now (ground truth, /sim/drifts, latched, 1 Hz).
Header header
snow_nav_msgs/DriftEvent[] drifts
