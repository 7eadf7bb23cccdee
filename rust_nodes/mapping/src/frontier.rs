//! Frontier exploration for the UAV, as explore_lite: frontier cells are unexplored cells next to
//! observed ones; 8-connected frontier cells form clusters; each cluster is scored by
//! `potential_scale * distance - gain_scale * size` (m, explore_lite's cost without orientation)
//! and the cheapest becomes the goal; a goal the UAV makes no progress towards for
//! `progress_timeout_s` is blacklisted (with everything within `blacklist_radius_m`).
//! Only frontiers inside the exploration area count, so exploration ends.
//!
//! Directed exploration (the mission's first phase: map the road to the UGV's goal): with a
//! target set, a cluster also costs `target_scale * (its distance to the target)`, and its cells
//! that touch a road cell earn `road_gain` (m), so the UAV follows the road it has seen
//! towards the target (without a target both are unused: plain explore_lite). A cluster's goal is
//! then its cheapest cell, not the one nearest its centroid (one cluster can ring the map).
use crate::mapper::semantic;
use serde::{Deserialize, Serialize};
use snow_common::GridSpec;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ExploreConfig {
    /// The area to explore: [xmin, ymin, xmax, ymax] in odom (m).
    pub area: [f64; 4],
    /// Clusters smaller than this (cells) are ignored (holes behind trees).
    pub min_frontier_size: usize,
    pub potential_scale: f64,
    pub gain_scale: f64,
    /// A new goal must beat the current one by this (m of cost) to replace it.
    pub switch_margin_m: f64,
    pub progress_timeout_s: f64,
    pub blacklist_radius_m: f64,
    /// With a target: cost per metre from the cluster's goal to the target.
    pub target_scale: f64,
    /// With a target: cost taken off a frontier cell that touches a road cell (m).
    pub road_gain: f64,
}

impl Default for ExploreConfig {
    fn default() -> Self {
        ExploreConfig {
            area: [-100.0, -100.0, 100.0, 100.0],
            min_frontier_size: 40,
            potential_scale: 3.0,
            gain_scale: 1.0,
            switch_margin_m: 10.0,
            progress_timeout_s: 30.0,
            blacklist_radius_m: 3.0,
            target_scale: 3.0,
            road_gain: 40.0,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Frontier {
    /// Cells in the cluster.
    pub size: usize,
    pub centroid: (f64, f64),
    /// The cluster's cell nearest its centroid (the goal, always on the frontier).
    pub goal: (f64, f64),
    pub cost: f64,
}

/// Frontier clusters of a semantic grid inside `area`, with their cost from `from` (and towards
/// `target`, when given), cheapest first.
pub fn frontiers(sem: &[i8], grid: &GridSpec, area: [f64; 4], from: (f64, f64), target: Option<(f64, f64)>, cfg: &ExploreConfig) -> Vec<Frontier> {
    let (w, h) = (grid.width, grid.height);
    let inside = |k: usize| {
        let (x, y) = grid.center_of(k);
        x >= area[0] && y >= area[1] && x <= area[2] && y <= area[3]
    };
    let is_frontier = |k: usize| -> bool {
        if sem[k] != semantic::UNEXPLORED || !inside(k) {
            return false;
        }
        let (x, y) = ((k % w) as isize, (k / w) as isize);
        [(-1, 0), (1, 0), (0, -1), (0, 1)].iter().any(|&(dx, dy)| {
            let (a, b) = (x + dx, y + dy);
            a >= 0 && b >= 0 && (a as usize) < w && (b as usize) < h && sem[b as usize * w + a as usize] != semantic::UNEXPLORED
        })
    };
    let mut seen = vec![false; w * h];
    let mut out = Vec::new();
    let mut stack = Vec::new();
    for k0 in 0..w * h {
        if seen[k0] || !is_frontier(k0) {
            continue;
        }
        seen[k0] = true;
        stack.push(k0);
        let mut cells = Vec::new();
        while let Some(k) = stack.pop() {
            cells.push(k);
            let (x, y) = ((k % w) as isize, (k / w) as isize);
            for dy in -1..=1 {
                for dx in -1..=1 {
                    let (a, b) = (x + dx, y + dy);
                    if a < 0 || b < 0 || a as usize >= w || b as usize >= h {
                        continue;
                    }
                    let j = b as usize * w + a as usize;
                    if !seen[j] && is_frontier(j) {
                        seen[j] = true;
                        stack.push(j);
                    }
                }
            }
        }
        if cells.len() < cfg.min_frontier_size {
            continue;
        }
        let (mut sx, mut sy) = (0.0, 0.0);
        for &k in &cells {
            let (x, y) = grid.center_of(k);
            sx += x;
            sy += y;
        }
        let c = (sx / cells.len() as f64, sy / cells.len() as f64);
        let touches_road = |k: usize| {
            let (x, y) = ((k % w) as isize, (k / w) as isize);
            [(-1, 0), (1, 0), (0, -1), (0, 1)].iter().any(|&(dx, dy)| {
                let (a, b) = (x + dx, y + dy);
                a >= 0 && b >= 0 && (a as usize) < w && (b as usize) < h && sem[b as usize * w + a as usize] == semantic::ROAD
            })
        };
        let gain = cfg.gain_scale * cells.len() as f64 * grid.resolution;
        let (goal, cost) = match target {
            // explore_lite: the cell nearest the centroid, scored by its distance
            None => {
                let goal = cells
                    .iter()
                    .map(|&k| grid.center_of(k))
                    .min_by(|a, b| {
                        let da = (a.0 - c.0).powi(2) + (a.1 - c.1).powi(2);
                        let db = (b.0 - c.0).powi(2) + (b.1 - c.1).powi(2);
                        da.total_cmp(&db)
                    })
                    .unwrap();
                (goal, cfg.potential_scale * (goal.0 - from.0).hypot(goal.1 - from.1) - gain)
            }
            // directed: the cluster's best cell (one cluster can ring the whole map)
            Some(t) => cells
                .iter()
                .map(|&k| {
                    let p = grid.center_of(k);
                    let road = if touches_road(k) { cfg.road_gain } else { 0.0 };
                    (p, cfg.potential_scale * (p.0 - from.0).hypot(p.1 - from.1) + cfg.target_scale * (p.0 - t.0).hypot(p.1 - t.1) - road - gain)
                })
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .unwrap(),
        };
        out.push(Frontier { size: cells.len(), centroid: c, goal, cost });
    }
    out.sort_by(|a, b| a.cost.total_cmp(&b.cost));
    out
}

/// The exploration state machine: current goal, progress watch, blacklist.
#[derive(Clone, Debug, Default)]
pub struct Explorer {
    pub cfg: ExploreConfig,
    pub goal: Option<(f64, f64)>,
    /// Directed exploration's target (None: plain frontier exploration).
    pub target: Option<(f64, f64)>,
    pub blacklist: Vec<(f64, f64)>,
    best_dist: f64,
    progress_t: f64,
    pub done: bool,
}

impl Explorer {
    pub fn new(cfg: ExploreConfig) -> Explorer {
        Explorer { cfg, ..Default::default() }
    }

    /// Choose the goal for the UAV at `from` at time `t` on this grid; None when nothing is left
    /// to explore (then `done`).
    pub fn update(&mut self, sem: &[i8], grid: &GridSpec, from: (f64, f64), t: f64) -> Option<(f64, f64)> {
        let fr: Vec<Frontier> = frontiers(sem, grid, self.cfg.area, from, self.target, &self.cfg)
            .into_iter()
            .filter(|f| !self.blacklisted(f.goal))
            .collect();
        if fr.is_empty() {
            self.goal = None;
            // nothing mapped yet is not "explored": wait for the first frames
            self.done = sem.iter().any(|&v| v != semantic::UNEXPLORED);
            return None;
        }
        self.done = false;
        // keep the current goal while its cluster exists and it is not much worse than the best
        let current = self.goal.and_then(|g| {
            fr.iter().find(|f| (f.goal.0 - g.0).hypot(f.goal.1 - g.1) < 4.0 * self.cfg.blacklist_radius_m)
        });
        let pick = match current {
            Some(c) if c.cost <= fr[0].cost + self.cfg.switch_margin_m => c.clone(),
            _ => fr[0].clone(),
        };
        let d = (pick.goal.0 - from.0).hypot(pick.goal.1 - from.1);
        let same = self.goal.is_some_and(|g| (g.0 - pick.goal.0).hypot(g.1 - pick.goal.1) < 4.0 * self.cfg.blacklist_radius_m);
        if !same {
            self.best_dist = d;
            self.progress_t = t;
        } else if d < self.best_dist - 1.0 {
            self.best_dist = d;
            self.progress_t = t;
        } else if t - self.progress_t > self.cfg.progress_timeout_s {
            self.blacklist.push(pick.goal);
            self.goal = None;
            return self.update(sem, grid, from, t);
        }
        self.goal = Some(pick.goal);
        self.goal
    }

    fn blacklisted(&self, p: (f64, f64)) -> bool {
        self.blacklist.iter().any(|b| (b.0 - p.0).hypot(b.1 - p.1) < self.cfg.blacklist_radius_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    fn grid() -> GridSpec {
        GridSpec::square(20.0, 0.5)
    }
    /// Observed where `f` says so.
    fn sem(g: &GridSpec, f: impl Fn(f64, f64) -> bool) -> Vec<i8> {
        (0..g.len()).map(|k| { let (x, y) = g.center_of(k); if f(x, y) { semantic::GROUND } else { semantic::UNEXPLORED } }).collect()
    }
    #[test]
    fn frontier_clusters_are_found_scored_and_bounded() {
        let g = grid();
        // observed: the left half; frontier: the line x = 0 (inside the area |y| < 10 only)
        let s = sem(&g, |x, _| x < 0.0);
        let cfg = ExploreConfig { area: [-20.0, -10.0, 20.0, 10.0], min_frontier_size: 5, ..Default::default() };
        let f = frontiers(&s, &g, cfg.area, (-10.0, 0.0), None, &cfg);
        assert_eq!(f.len(), 1);
        assert_eq!(f[0].size, 40, "20 m of frontier at 0.5 m, inside the area");
        assert!((f[0].goal.0 - 0.25).abs() < 1e-9 && f[0].goal.1.abs() < 0.5);
        // two clusters: the nearer wins when equal in size
        let s = sem(&g, |x, y| x.abs() > 5.0 || y.abs() > 15.0);
        let f = frontiers(&s, &g, [-20.0, -20.0, 20.0, 20.0], (-12.0, 0.0), None, &ExploreConfig { min_frontier_size: 5, ..Default::default() });
        assert_eq!(f.len(), 1, "the unexplored strip is one cluster");
        assert!(f[0].goal.0 < 0.0, "goal on the side nearer the UAV");
        // everything observed: nothing to do
        let s = sem(&g, |_, _| true);
        assert!(frontiers(&s, &g, [-20.0, -20.0, 20.0, 20.0], (0.0, 0.0), None, &ExploreConfig::default()).is_empty());
    }
    #[test]
    fn directed_exploration_follows_the_road_towards_the_target() {
        let g = GridSpec::square(40.0, 0.5);
        // observed: a 16 m square; a road along y = 0 crosses it
        let s: Vec<i8> = (0..g.len())
            .map(|k| {
                let (x, y) = g.center_of(k);
                match (x.abs() < 8.0 && y.abs() < 8.0, y.abs() < 1.5) {
                    (true, true) => semantic::ROAD,
                    (true, false) => semantic::GROUND,
                    _ => semantic::UNEXPLORED,
                }
            })
            .collect();
        let cfg = ExploreConfig { area: [-40.0, -40.0, 40.0, 40.0], min_frontier_size: 5, ..Default::default() };
        // plain: the ring's cell nearest its centroid, whatever the road
        let plain = frontiers(&s, &g, cfg.area, (0.0, 0.0), None, &cfg);
        assert_eq!(plain.len(), 1, "the frontier rings the square: one cluster");
        // directed to a target up and right: the road's end on the right, not the nearer corner
        let f = frontiers(&s, &g, cfg.area, (0.0, 0.0), Some((40.0, 20.0)), &cfg);
        assert!(f[0].goal.0 > 8.0 && f[0].goal.1.abs() < 1.5, "goal {:?}", f[0].goal);
        // a target straight up: the road still leads; without the road bonus, the top edge
        let f = frontiers(&s, &g, cfg.area, (0.0, 0.0), Some((0.0, 40.0)), &cfg);
        assert!(f[0].goal.0.abs() > 8.0 && f[0].goal.1.abs() < 1.5, "goal {:?}", f[0].goal);
        let f = frontiers(&s, &g, cfg.area, (0.0, 0.0), Some((0.0, 40.0)), &ExploreConfig { road_gain: 0.0, ..cfg.clone() });
        assert!(f[0].goal.0.abs() < 1.0 && f[0].goal.1 > 8.0, "goal {:?}", f[0].goal);
    }
    #[test]
    fn explorer_blacklists_goals_it_cannot_reach_and_ends() {
        let g = grid();
        let s = sem(&g, |x, _| x < 0.0);
        let cfg = ExploreConfig { area: [-20.0, -10.0, 20.0, 10.0], min_frontier_size: 5, progress_timeout_s: 10.0, ..Default::default() };
        let mut e = Explorer::new(cfg);
        let g1 = e.update(&s, &g, (-10.0, 0.0), 0.0).unwrap();
        // the UAV does not move: after the timeout the goal is blacklisted
        assert_eq!(e.update(&s, &g, (-10.0, 0.0), 5.0), Some(g1));
        let g2 = e.update(&s, &g, (-10.0, 0.0), 11.0);
        assert_eq!(e.blacklist.len(), 1);
        assert_ne!(g2, Some(g1));
        // progress resets the watch
        let mut e2 = Explorer::new(e.cfg.clone());
        let a = e2.update(&s, &g, (-10.0, 0.0), 0.0).unwrap();
        e2.update(&s, &g, (-5.0, 0.0), 8.0);
        assert_eq!(e2.update(&s, &g, (-4.0, 0.0), 15.0), Some(a));
        assert!(e2.blacklist.is_empty());
        // nothing mapped yet: no goal, not done
        let mut e3 = Explorer::new(e.cfg.clone());
        assert_eq!(e3.update(&sem(&g, |_, _| false), &g, (0.0, 0.0), 0.0), None);
        assert!(!e3.done);
        // all explored: done
        let full = sem(&g, |_, _| true);
        assert_eq!(e2.update(&full, &g, (0.0, 0.0), 20.0), None);
        assert!(e2.done);
    }
}
