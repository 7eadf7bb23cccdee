# One frame's measurement of the UGV as tracker_node gave it to its track's filter
# (/ugv/tracker/fix): what the filter was fed, so that it can be run again offline on a recorded
# mission (`snow_nav eval heading --bag B --replay`), and its answer.
std_msgs/Header header    # the camera frame's stamp; frame_id: the tracker's odom frame
geometry_msgs/Point position   # m, odom (z: the ground under the UGV; the filter takes x, y)
float64 position_sigma    # m, as fused (tripled for a box cut by the image's edge)
bool has_axis
float64 axis              # rad, the UGV's axis, yaw modulo pi (when has_axis)
bool has_front
float64 front             # rad, the full yaw, front told from back (when has_front)
float32 score             # the detector's confidence in the box
string outcome            # the filter's answer: started, accepted, gated, too_far, rejected
