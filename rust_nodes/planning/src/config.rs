//! The planner's parameters (planner_node's ~ namespace, config/planner.yaml).
use crate::INSCRIBED;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlannerConfig {
    /// Turning radius of the paths (m): the UGV can do 1.96 (wheelbase / tan(max steer)); the
    /// margin is for slip in snow (the controller clamps to the vehicle's own).
    pub turning_radius_m: f64,
    /// Footprint: circle centres along the body (m, body x); each circle's radius is the
    /// costmap's inscribed inflation radius (0.8 m): the simulated UGV collides within 0.8 m of
    /// its centre (the circle at 0), the ones at +-0.45 m cover the 1.8 m long body.
    pub circles_x_m: Vec<f64>,
    /// A circle centre on a cell this costly or more is a collision (99: within the inscribed
    /// radius of a lethal cell).
    pub max_cost: i8,
    pub allow_unknown: bool,
    /// Cost taken for unknown cells when they are allowed.
    pub unknown_cost: f64,
    /// Cost per metre = 1 + cost_weight * cell cost / 100 (road 1 -> 1.1, off-road 40 -> 5).
    pub cost_weight: f64,
    /// Planning time for a new goal, and for a re-plan after a map change (s).
    pub planning_time_s: f64,
    pub replanning_time_s: f64,
    /// Each retry that finds no path doubles the next one's time, from planning_time_s up to
    /// this (s); the UGV stands meanwhile. Why 8 s: docs/planning.md, "Defaults".
    pub retry_time_max_s: f64,
    /// A re-plan after the map blocked the path that finds nothing keeps the path's clear part
    /// up to this far (m) before the first blocked pose, when that leaves at least 1 m ahead of
    /// the UGV: it drives on while the retries look for a way. 0: off (the path is dropped and
    /// the UGV stops at once). Why: docs/planning.md, "Defaults".
    pub blocked_keep_m: f64,
    /// Repair: the map blocks the path this far ahead of the UGV or more (m, along the path):
    /// first only the stretch round the block is planned again, from the path's pose
    /// repair_margin_m before the first blocked pose to one repair_margin_m past the blocked
    /// stretch (the first pose after which the path is clear for repair_margin_m), in the
    /// re-planning time; the path is kept before and after it. Where that finds no way, or the
    /// path so mended is still blocked further on, the whole way is re-planned. 0: off, the
    /// default (why: docs/planning.md, "Defaults").
    pub repair_beyond_m: f64,
    pub repair_margin_m: f64,
    /// A repair's new stretch may be at most repair_max_ratio x the length of the stretch it
    /// replaces + repair_max_extra_m (m); a longer one is dropped and the whole way re-planned
    /// (why 1.5 x + 4 m: docs/planning.md, "Defaults").
    pub repair_max_ratio: f64,
    pub repair_max_extra_m: f64,
    /// Repairs in a row (no whole plan between) at most; the next block re-plans the whole way
    /// (each repair may lengthen the path: repairs of repairs made a 34 m path 78 m).
    pub repair_max_in_a_row: u32,
    /// RRT* samples (and the path stays) within the box round the start and the goal grown by
    /// this (m), doubled for each retry in a row that found nothing; 0: the whole costmap. Why
    /// 10 m: docs/planning.md, "Defaults".
    pub sample_margin_m: f64,
    /// A new path keeps this much clearance (m) beyond the footprint's where it can: it is
    /// planned on the map with every cell within this of a collision cell (cost max_cost or
    /// more; centre to centre) costing max_cost - 1 (98) at least, and judged blocked on the map
    /// as it is. Such cells are dear (10.8 per metre, powder 5), not collisions: a gap too narrow
    /// for the clearance is still driven through. 0.4: the eight cells round each (at 0.25 m).
    /// 0: off. Why: docs/planning.md, "Defaults".
    pub plan_clearance_m: f64,
    pub simplify_time_s: f64,
    /// informed (InformedRRTstar) or rrtstar.
    pub planner: String,
    /// Seed of each plan's random streams, with the map, start, goal and time mixed in (the
    /// same request draws the same samples).
    pub seed: u32,
    /// RRT* iterations of a plan of 1 s (0: as many as the planning time allows); a plan of t
    /// seconds runs this x sqrt(t), as RRT* does in the time (each iteration costs about as
    /// much more as the tree has grown: docs/planning.md, "Repeatable plans"). With a count a
    /// plan is the same on every run for the same request (`ompl::PlanRequest::
    /// max_iterations`); the time then caps it at `COUNTED_TIME_CAP` x the planning time, so a
    /// machine too slow for the count keeps a latency bound and loses the repeatability.
    pub iterations_1s: f64,
    /// Spacing of the path's poses (m).
    pub step_m: f64,
    /// Cells changed within this distance of the path make it be checked again (m).
    pub recheck_margin_m: f64,
    /// RRT* draws this fraction of its samples on cells costing at most road_sample_cost (the
    /// road), the rest uniformly (it stays asymptotically optimal).
    pub road_sample_bias: f64,
    pub road_sample_cost: i8,
    /// Reversing costs this many times more than driving forward; a change of direction costs
    /// cusp_penalty_m (as that many metres of road).
    pub reverse_factor: f64,
    pub cusp_penalty_m: f64,
    /// A re-plan while the UGV moves starts where it can stop on the current path: that far
    /// ahead of it along the path (braking at replan_brake_mps2 after replan_latency_s), and the
    /// new path is the current one up to there, then the new one (a re-plan from the UGV's pose
    /// that began by backing up had the UGV braking a metre past the new path's start). Not past
    /// the first blocked pose, a cusp or a change of direction; 0 brake: from the UGV's pose.
    pub replan_brake_mps2: f64,
    pub replan_latency_s: f64,
    /// The tracked UGV this far (m) from its path where its progress is: re-plan from it (the
    /// path no longer tells where it is going: it was driven off it, or the path changed under
    /// it). 0: off.
    pub offpath_replan_m: f64,
    /// The tracked UGV within this (m) of the goal: neither a map change, nor its place off the
    /// path, nor a retry re-plans (the rest of the path is driven as it is; mission_node's
    /// goal_tolerance_m, within which the mission is done once the UGV stands). 0: off. Why:
    /// docs/planning.md, "Defaults".
    pub at_goal_m: f64,
    /// A goal whose footprint is not clear (an obstacle the map found within the inscribed
    /// radius of it) is planned to instead at the nearest clear pose with its heading within
    /// this (m), as move_base's `default_tolerance`: kept under mission_node's goal_tolerance_m
    /// less the controller's, so that the UGV stopping there is at the goal. 0: off (the goal
    /// is retried until the map clears it).
    pub goal_tolerance_m: f64,
    /// A goal within this (m) of the start: the unknown cells within this + a cell of the start
    /// are passable for that plan, as the footprint's are (`clear_footprint`). It is the disc
    /// the mapper leaves out round the tracked UGV (mapper's `ugv_exclusion_radius_m`), which a
    /// standing UGV never lets it see again, so its goal would never be clear. Only near the
    /// goal: first plans and re-plans on the way are not changed. 0: off.
    pub near_goal_unknown_m: f64,
    /// A block (or snow rising, the re-costing rule) on the path within this (m) ahead of where
    /// the re-plan starts (the stop pose of a moving UGV, or its pose), the way it drives: the
    /// new path may not begin that way. The cells ahead of the start, beyond its footprint and
    /// within this + 2 m of it, are lethal for that plan (if it finds nothing, it is planned
    /// as before). Such a block is a drift forming round the UGV's way, into which Reeds-Shepp
    /// turns from a standing start would otherwise begin. 0: off. Why: docs/planning.md,
    /// "Defaults".
    pub retreat_within_m: f64,
    /// Re-costing: a map change that raises the cost under the path, within rising_horizon_m
    /// ahead of the UGV, by rising_replan_cost or more since the path was planned (snow
    /// building up on it, not yet blocking it) re-plans at once, so a drift forming ahead is
    /// driven round while there is room, not when it has become lethal right in front. The
    /// new path is judged on the map it was planned on, so a path that keeps crossing the snow
    /// (no better one) re-plans again only if the snow rises by as much again. 0: off.
    pub rising_replan_cost: i16,
    pub rising_horizon_m: f64,
    /// Such a re-costing re-plan's path is taken only where it costs less than (1 -
    /// rising_keep_margin) times the rest of the current path, both costed on the map now
    /// (`path_cost`); else the current path is kept (it is still clear): a 0.15 s RRT* finds
    /// some way, not the best one, and taking each would flip the route. Negative: always taken.
    pub rising_keep_margin: f64,
    /// Re-connection at a cusp: where the UGV has reached a cusp (or turned back at it) with its
    /// heading off the path's by more than cusp_reconnect_rad, or beside it by more than
    /// cusp_reconnect_m, the stretch after the cusp is replaced by the shortest one-way curve
    /// (OMPL's Dubins curve, driven the way the path goes there) from its pose to a pose of the
    /// path between cusp_reconnect_min_m and cusp_reconnect_max_m beyond the cusp: the nearest
    /// one whose curve is clear and at most 0.5 m + 10 % longer than the stretch it replaces. A
    /// piece that ends with the heading off (a reverse piece of a three-point turn, tracked
    /// loosely) leaves the next arc unreachable with the steering at its limit: the UGV ran up
    /// to 0.7 m wide of it. 0 rad: off.
    pub cusp_reconnect_rad: f64,
    pub cusp_reconnect_m: f64,
    pub cusp_reconnect_min_m: f64,
    pub cusp_reconnect_max_m: f64,
}

impl Default for PlannerConfig {
    fn default() -> Self {
        PlannerConfig {
            turning_radius_m: 3.0,
            circles_x_m: vec![-0.45, 0.0, 0.45],
            max_cost: INSCRIBED,
            allow_unknown: false,
            unknown_cost: 60.0,
            cost_weight: 10.0,
            planning_time_s: 2.0,
            replanning_time_s: 0.15,
            retry_time_max_s: 8.0,
            blocked_keep_m: 3.0,
            repair_beyond_m: 0.0,
            repair_margin_m: 4.0,
            repair_max_ratio: 1.5,
            repair_max_extra_m: 4.0,
            repair_max_in_a_row: 2,
            sample_margin_m: 10.0,
            plan_clearance_m: 0.4,
            simplify_time_s: 0.05,
            planner: "rrtstar".into(),
            seed: 1,
            iterations_1s: 0.0,
            step_m: 0.25,
            recheck_margin_m: 1.5,
            road_sample_bias: 0.7,
            road_sample_cost: 10,
            reverse_factor: 3.0,
            cusp_penalty_m: 10.0,
            replan_brake_mps2: 0.8,
            replan_latency_s: 0.3,
            offpath_replan_m: 2.0,
            at_goal_m: 1.0,
            goal_tolerance_m: 0.5,
            near_goal_unknown_m: 1.6,
            retreat_within_m: 4.0,
            rising_replan_cost: 25,
            rising_horizon_m: 20.0,
            rising_keep_margin: 0.05,
            cusp_reconnect_rad: 0.05,
            cusp_reconnect_m: 0.1,
            cusp_reconnect_min_m: 2.0,
            cusp_reconnect_max_m: 15.0,
        }
    }
}
