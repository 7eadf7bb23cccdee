# The cells of /map/semantic_grid and /map/costmap that changed since the previous update
# (published on /map/updates by mapper_node at its update rate). Values are absolute: apply
# them on top of the last full grid. The grids' geometry is in their info (origin, resolution).
Header header              # stamp of the newest frame in the map; frame_id = the grids' frame
uint64 revision            # +1 per update; a gap means updates were lost: the next full grid
                           # (re-published every few seconds) brings the receiver back
uint32 width               # grid size, as the full grids'
uint32 height
uint32[] cells             # row-major index: y * width + x
int8[] semantic            # new values, as in /map/semantic_grid (-1 unexplored, 0 road, ...)
int8[] cost                # new values, as in /map/costmap (-1 unknown, 0..100)
