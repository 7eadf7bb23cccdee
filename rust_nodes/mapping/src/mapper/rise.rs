//! The rise rule (`CostConfig::rise_lethal_m`, `rise_zone_m`, `rise_caution_m`): a cell whose
//! height above the ground model rises over its own reference (snow building up: a drift
//! forming) is held lethal, or marked rising, for a while, before it is high enough to be
//! lethal by its height; round a risen crest on the road, the rise zone. Only under the camera
//! (`rise_range_m` of the point under it) and not next to the tracked UGV. Design and the
//! measurements behind the defaults: docs/mapping.md ("Drifts forming on the road").
use super::{semantic, GridSpec, Mapper, MapperConfig, Rect};

/// Grid updates averaged into a cell's reference height (then it follows with rise_follow_s),
/// and the least filled fraction of the ground fit's window for a reference to be taken.
pub(super) const RISE_SAMPLES: u8 = 4;
const RISE_SUPPORT: f32 = 0.6;
/// How far (m) beyond a disc kept out of the returns (the tracked UGV, whose body the disc
/// misses by the track's error and lag) no cell is judged: there the UGV itself "rises", and
/// the cells round a UGV setting off would turn lethal across its own path.
const RISE_UGV_MARGIN_M: f64 = 1.0;
/// The rise zone (`CostConfig::rise_zone_m`) ends this far (m) from the tracked UGV's centre:
/// its footprint circles (0.45 m from the centre) with the inscribed radius (0.8 m) clear.
pub const RISE_ZONE_UGV_M: f64 = 1.6;

/// A cell's rise-rule state. NaN times: never.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RiseCell {
    /// The cell's usual height above the ground model (m): what a forming drift rises from;
    /// the mean of its first `samples` grid updates (RISE_SAMPLES: settled), then following.
    pub reference: f32,
    pub samples: u8,
    /// Until when (s) the rule holds the cell lethal.
    pub lethal_until: f32,
    /// Until when (s) the cell is in a rise zone.
    pub zone_until: f32,
    /// Until when (s) the cell is marked rising (`CostConfig::rise_caution_m`).
    pub caution_until: f32,
}

impl RiseCell {
    /// Never seen rising, no reference.
    pub const NONE: RiseCell = RiseCell { reference: f32::NAN, samples: 0, lethal_until: f32::NAN, zone_until: f32::NAN, caution_until: f32::NAN };
}

/// The coarse cells of a grid update's data rectangle (`data`, dw x dh) with their filled
/// fractions (`fill`), the ground fit's window half-width `r` (coarse cells) and the fine cells
/// per coarse cell `fpc`: where the rule may take a reference.
pub(super) struct RiseWindow<'a> {
    pub fill: &'a [f32],
    pub data: Rect,
    pub dw: usize,
    pub dh: usize,
    pub r: usize,
    pub fpc: usize,
}

impl RiseWindow<'_> {
    /// The filled fraction of the fit's window round each coarse cell (gx, gy), by a
    /// summed-area table over the data rectangle.
    fn support(&self) -> impl Fn(usize, usize) -> f32 + '_ {
        let (dw, dh, r, data) = (self.dw, self.dh, self.r, self.data);
        let mut sat = vec![0u32; (dw + 1) * (dh + 1)];
        for y in 0..dh {
            for x in 0..dw {
                sat[(y + 1) * (dw + 1) + x + 1] = (self.fill[y * dw + x] > 0.0) as u32 + sat[y * (dw + 1) + x + 1] + sat[(y + 1) * (dw + 1) + x] - sat[y * (dw + 1) + x];
            }
        }
        move |gx: usize, gy: usize| {
            let (x, y) = (gx - data.x0, gy - data.y0);
            let (x0, y0, x1, y1) = (x.saturating_sub(r), y.saturating_sub(r), (x + r + 1).min(dw), (y + r + 1).min(dh));
            let n = sat[y1 * (dw + 1) + x1] + sat[y0 * (dw + 1) + x0] - sat[y0 * (dw + 1) + x1] - sat[y1 * (dw + 1) + x0];
            n as f32 / ((2 * r + 1) * (2 * r + 1)) as f32
        }
    }
}

impl Mapper {
    /// One grid update of the rule over the fine cells `fine` (the zone marked within `outer`):
    /// risen and rising cells against the references as they were, the zone, then the
    /// references. Called after the ground model of `fine` is brought up to date; `c` is the
    /// update's copy of the configuration.
    pub(super) fn update_rise(&mut self, c: &MapperConfig, fine: Rect, outer: Rect, win: RiseWindow) {
        let by = c.cost.rise_lethal_m as f32;
        let fpc = win.fpc;
        let sup = win.support();
        let now = self.now;
        let (range, nadir, excluded) = (c.cost.rise_range_m, self.nadir, self.excluded.clone());
        let caution = if c.cost.rise_caution_m < c.cost.rise_lethal_m { c.cost.rise_caution_m } else { 0.0 };
        let watched = |g: &GridSpec, ix: usize, iy: usize| {
            let (x, y) = g.center(ix, iy);
            (range <= 0.0 || (x - nadir[0]).hypot(y - nadir[1]) <= range)
                && !excluded.iter().any(|&(ex, ey, r)| (x - ex).hypot(y - ey) < r + RISE_UGV_MARGIN_M)
        };
        // risen cells (against the references as they were), held lethal for rise_hold_s
        for iy in (fine.y0..fine.y1).filter(|_| now.is_finite()) {
            for ix in fine.x0..fine.x1 {
                let k = self.grid.flat(ix, iy);
                if !watched(&self.grid, ix, iy) {
                    continue;
                }
                let until = (now + c.cost.rise_hold_s) as f32;
                if self.rising(k, by as f64) {
                    self.rise[k].lethal_until = until;
                } else if caution > 0.0 && self.rising(k, caution) {
                    self.rise[k].caution_until = until;
                }
            }
        }
        if c.cost.rise_zone_m > 0.0 && now.is_finite() {
            self.mark_rise_zone(fine, outer);
        }
        // then the references: the mean of the first RISE_SAMPLES heights once the ground
        // under the cell is fitted on a well-filled window (at the edge of what has been
        // seen the fit is extrapolated), then following with rise_follow_s
        let dt = if self.rise_updated.is_finite() && now.is_finite() { (now - self.rise_updated).clamp(0.0, 10.0) } else { 0.0 };
        let follow = if c.cost.rise_follow_s > 0.0 { 1.0 - (-dt / c.cost.rise_follow_s).exp() } else { 1.0 } as f32;
        self.rise_updated = now;
        for iy in fine.y0..fine.y1 {
            for ix in fine.x0..fine.x1 {
                let k = self.grid.flat(ix, iy);
                let Some(h) = self.height_above_ground(k) else { continue };
                if sup(ix / fpc, iy / fpc) < RISE_SUPPORT || !watched(&self.grid, ix, iy) {
                    continue;
                }
                let h = h as f32;
                let n = self.rise[k].samples;
                if n < RISE_SAMPLES {
                    let r0 = if n == 0 { 0.0 } else { self.rise[k].reference };
                    self.rise[k].reference = (r0 * n as f32 + h) / (n as f32 + 1.0);
                    self.rise[k].samples = n + 1;
                } else {
                    self.rise[k].reference += follow * (h - self.rise[k].reference);
                }
            }
        }
    }

    /// The rise zone (`CostConfig::rise_zone_m`): round each cell of `fine` held risen with at
    /// least `rise_zone_cells` such cells within 1 m, the cells of `outer` within rise_zone_m
    /// (and RISE_ZONE_UGV_M short of the tracked UGV) are in the zone as long as it is held.
    fn mark_rise_zone(&mut self, fine: Rect, outer: Rect) {
        let c = &self.cfg.cost;
        let (now, res) = (self.now, self.cfg.grid_resolution);
        let held = |k: usize| self.rise[k].lethal_until as f64 > now;
        let near = (1.0 / res).round() as usize;
        let mut seeds = Vec::new();
        for iy in fine.y0..fine.y1 {
            for ix in fine.x0..fine.x1 {
                let k = self.grid.flat(ix, iy);
                if !held(k) {
                    continue;
                }
                // snow that was flat rising on the road, not the edge of an obstacle or of snow
                // beside the road (a tree's edge cells, or a drift's flank first seen from
                // elsewhere, change height as the camera moves: with such clusters
                // seeding it, a zone lay on the road in 156 of the 346 grid updates before any
                // drift formed, `snow_nav eval forming --escort-speed 1.2`, six worlds)
                if !(self.rise[k].reference < c.raise_start_m as f32) || !(self.road_log_odds[k] > 0.0) {
                    continue;
                }
                let n = self.grid.window(k, near).filter(|&j| held(j)).count();
                let obstacle = self.grid.window(k, near).any(|j| self.semantic[j] == semantic::OBSTACLE);
                if n >= c.rise_zone_cells as usize && !obstacle {
                    seeds.push((ix, iy, self.rise[k].lethal_until));
                }
            }
        }
        for (ix, iy, until) in seeds {
            let (sx, sy) = self.grid.center(ix, iy);
            // not within RISE_ZONE_UGV_M of the tracked UGV
            let r = self.excluded.iter().fold(c.rise_zone_m, |r, &(ex, ey, _)| r.min((sx - ex).hypot(sy - ey) - RISE_ZONE_UGV_M));
            for (xx, yy) in self.grid.disc(sx, sy, r).filter(|&(xx, yy)| xx >= outer.x0 && xx < outer.x1 && yy >= outer.y0 && yy < outer.y1) {
                let k = self.grid.flat(xx, yy);
                if !(self.rise[k].zone_until >= until) {
                    self.rise[k].zone_until = until;
                }
            }
        }
    }

    /// The cell's height above the ground has risen by at least `by` over its reference, and
    /// so has (by half of it) at least half of its eight neighbours.
    fn rising(&self, k: usize, by: f64) -> bool {
        let rise = |i: usize| match self.height_above_ground(i) {
            Some(h) if self.rise[i].samples >= RISE_SAMPLES => h - self.rise[i].reference as f64,
            _ => f64::NAN,
        };
        if !(rise(k) >= by) {
            return false;
        }
        self.grid.window(k, 1).filter(|&j| j != k && rise(j) >= 0.5 * by).count() >= 4
    }
}
