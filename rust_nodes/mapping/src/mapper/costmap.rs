//! The costmap's rules: a cell's semantic class and base cost from its height above the
//! ground model, its road evidence and the rise rule (`Mapper::classify`), and costmap_2d's
//! inflation (`inflate`). The values: snow_common::grid::{cost, semantic}.
use super::{cost, semantic, Mapper};
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CostConfig {
    /// Packed road.
    pub road: i8,
    /// Off-road powder.
    pub off_road: i8,
    /// Raised snow starts to cost more from this height above the ground model (m)...
    pub raise_start_m: f64,
    /// ...rising to lethal at this height (m): the UGV gets stuck at 0.5 m of snow.
    pub lethal_height_m: f64,
    /// A cell lethal by its height stays so until its height above the ground falls this far
    /// (m) below lethal_height_m. The flanks of drifts, seen from a moving camera with the
    /// EKF's pose error, hover round the height: their edges moved a cell out and back every
    /// second or two, and the inscribed band 0.8 m out with them, blocking a gap's paths at each
    /// update (docs/mapping.md, "The lethal height's hysteresis"). 0: off.
    pub lethal_hysteresis_m: f64,
    /// Snow whose height above the ground model has risen this much (m) over the cell's
    /// reference is lethal at once, whatever its height: a drift forming is on its way to
    /// blocking the UGV (the simulated one is stuck at 0.5 m, and by the height rule alone the
    /// costmap says lethal about 0.6 s after the snow can already trap it: `snow_nav eval
    /// forming`, docs/mapping.md). The rise counts only where at least half of the eight
    /// neighbours rose by half of it too (one stray return lifts one cell). The reference is
    /// the mean of the cell's first four heights above the ground (grid updates) taken once
    /// the ground fit's window around it is 60 % filled, then follows the height with
    /// `rise_follow_s`; a risen cell is held lethal for `rise_hold_s`; only cells within
    /// `rise_range_m` of the point under the camera are watched. Measured against the ground
    /// model, not the elevation, because odom z is the EKF's and wanders by tenths of a metre
    /// over a mission (cells and ground move together). 0: off. Earlier references (the
    /// lowest height seen; the mean of four, followed only while not rising, over the whole
    /// view) left cells at the edges of the view lethal for good, and the UGV found no path
    /// (docs/mapping.md).
    pub rise_lethal_m: f64,
    /// The rise rule's reference follows the cell's height above the ground with this time
    /// constant (s), rising or not, so that a rise is one of the last seconds: a drift forming
    /// rises steadily and stays ahead of it, while a height that a re-observation from another
    /// place shifted once is followed and the cell freed again.
    pub rise_follow_s: f64,
    /// A cell that rose stays lethal this long (s) after it last did (then its height alone
    /// decides: a formed drift is lethal by it).
    pub rise_hold_s: f64,
    /// The rule watches the cells within this distance (m) of the point under the camera (the
    /// latest frame's): their references are taken and they are judged there only. Cells at
    /// the edges of the view, seen obliquely and far, on a ground fit extrapolated there,
    /// change height as the camera comes over them (`snow_nav eval forming --escort-speed`:
    /// hundreds of road cells risen by 0.15 m per run, 15-21 m from the point under the
    /// camera). Escorting, the UAV holds over the path a few metres ahead of the UGV, where a
    /// drift forming in its way is. 0: the whole view.
    pub rise_range_m: f64,
    /// A drift forming is lethal this far (m) round the cells that rose (while they are held),
    /// where at least `rise_zone_cells` of them lie within 1 m of each other: the rule sees the
    /// crest first, and the crest is not what traps the UGV: a path planned round the first
    /// risen cells passes too close to a drift whose snow will stand 0.5 m deep out to 2-4 m
    /// from them (docs/mapping.md, "The rise zone"). The zone stops `RISE_ZONE_UGV_M` short of the tracked
    /// UGV, so that it is never boxed in by it (the planner finds no way out of a lethal
    /// disc), and it leaves the semantic grid as it is. 0: off.
    pub rise_zone_m: f64,
    pub rise_zone_cells: u32,
    /// Snow risen this much (m; below `rise_lethal_m`), by the rise rule's reference and
    /// neighbours, marks the cell `semantic::RISING` for `rise_hold_s`, its cost unchanged: a
    /// caution that comes before the rise is lethal, on which the UGV's controller slows down
    /// (pure_pursuit's `caution_distance`) and the planner does not re-plan. The drift that
    /// trapped a UGV driving at it at 1.4 m/s began forming 5.4-5.7 m ahead of it, and the
    /// costmap said lethal 2 s later, too late to stop. 0: off.
    pub rise_caution_m: f64,
    /// UGV footprint: the inscribed radius (cells closer than it to a lethal one cost 99, a
    /// collision for the planner's footprint circles: the simulated UGV collides within 0.8 m
    /// of its centre) and the reach of the inflation.
    pub inscribed_radius_m: f64,
    /// Cost decays over this distance from lethal cells (m), as costmap_2d's inflation layer.
    pub inflation_radius_m: f64,
    pub cost_scaling_factor: f64,
}

impl Default for CostConfig {
    fn default() -> Self {
        CostConfig {
            road: 1,
            off_road: 40,
            raise_start_m: 0.15,
            lethal_height_m: 0.45,
            lethal_hysteresis_m: 0.1,
            rise_lethal_m: 0.15,
            rise_follow_s: 4.0,
            rise_hold_s: 2.0,
            rise_range_m: 10.0,
            rise_zone_m: 2.0,
            rise_zone_cells: 6,
            rise_caution_m: 0.07,
            inscribed_radius_m: 0.8,
            inflation_radius_m: 1.8,
            cost_scaling_factor: 3.0,
        }
    }
}

impl Mapper {
    /// Whether cell k is lethal by its height over the ground `gnd` now: at lethal_height_m or
    /// above, or held so (`lethal_held`) and not lethal_hysteresis_m below it.
    pub(super) fn lethal_by_height(&self, k: usize, gnd: Option<f64>) -> bool {
        let cc = &self.cfg.cost;
        if self.hits[k] < self.cfg.min_hits {
            return false;
        }
        let Some(g) = gnd else { return false };
        let hag = self.elevation[k] as f64 - g;
        hag >= cc.lethal_height_m || (self.lethal_held[k] && hag > cc.lethal_height_m - cc.lethal_hysteresis_m.max(0.0))
    }

    /// The cell's semantic class and base cost; lethal by its height as `lethal_held` says
    /// (`lethal_by_height`, brought up to date with each grid update).
    pub(super) fn classify(&self, k: usize, gnd: Option<f64>) -> (i8, i8) {
        let c = &self.cfg;
        if self.hits[k] < c.min_hits {
            return (semantic::UNEXPLORED, cost::UNKNOWN);
        }
        let hag = gnd.map(|g| self.elevation[k] as f64 - g).unwrap_or(0.0);
        let road = self.road_log_odds[k] > 0.0;
        let s = if hag > c.obstacle_height_m {
            semantic::OBSTACLE
        } else if hag > c.drift_height_m {
            semantic::DRIFT
        } else if road {
            semantic::ROAD
        } else {
            semantic::GROUND
        };
        let cc = &c.cost;
        let floor = if road { cc.road } else { cc.off_road } as f64;
        if cc.rise_lethal_m > 0.0 && self.rise[k].lethal_until as f64 > self.now {
            return (if s == semantic::OBSTACLE { s } else { semantic::DRIFT }, cost::LETHAL);
        }
        if cc.rise_lethal_m > 0.0 && cc.rise_zone_m > 0.0 && self.rise[k].zone_until as f64 > self.now {
            return (s, cost::LETHAL);
        }
        let s = if cc.rise_caution_m > 0.0 && self.rise[k].caution_until as f64 > self.now && (s == semantic::ROAD || s == semantic::GROUND) { semantic::RISING } else { s };
        let b = if self.lethal_held[k] {
            cost::LETHAL
        } else if hag > cc.raise_start_m {
            let t = (hag - cc.raise_start_m) / (cc.lethal_height_m - cc.raise_start_m);
            (floor + t * (90.0 - floor)).round() as i8
        } else {
            floor as i8
        };
        (s, b)
    }

    /// The base (uninflated) cost of a cell as it stands (for cells outside an update's band).
    pub(super) fn base_cost_of(&self, k: usize) -> i8 {
        let g = self.ground[k];
        self.classify(k, g.is_finite().then_some(g as f64)).1
    }
}

/// costmap_2d's inflation: lethal cells stay 100, cells within the inscribed radius of one get
/// 99, then cost decays as 98 exp(-k (d - inscribed)) out to the inflation radius; a cell keeps
/// its own cost where that is higher. Unknown cells stay unknown.
pub fn inflate(base: &[i8], w: usize, h: usize, c: &CostConfig, res: f64) -> Vec<i8> {
    let mut out = base.to_vec();
    let rad = (c.inflation_radius_m / res).ceil() as isize;
    let mut kernel = Vec::new();
    for dy in -rad..=rad {
        for dx in -rad..=rad {
            let d = ((dx * dx + dy * dy) as f64).sqrt() * res;
            if d > c.inflation_radius_m || (dx == 0 && dy == 0) {
                continue;
            }
            let v = if d <= c.inscribed_radius_m {
                cost::INSCRIBED
            } else {
                (98.0 * (-c.cost_scaling_factor * (d - c.inscribed_radius_m)).exp()).round() as i8
            };
            kernel.push((dx, dy, v));
        }
    }
    for y in 0..h {
        for x in 0..w {
            if base[y * w + x] != cost::LETHAL {
                continue;
            }
            for &(dx, dy, v) in &kernel {
                let (xx, yy) = (x as isize + dx, y as isize + dy);
                if xx < 0 || yy < 0 || xx >= w as isize || yy >= h as isize {
                    continue;
                }
                let o = &mut out[yy as usize * w + xx as usize];
                if *o != cost::UNKNOWN && *o < v {
                    *o = v;
                }
            }
        }
    }
    out
}
