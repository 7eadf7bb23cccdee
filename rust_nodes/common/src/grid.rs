//! A 2D grid over the ground plane (odom, ENU), in nav_msgs/OccupancyGrid's convention: cell
//! (0, 0) has its corner at `origin`, x along columns, row-major from the bottom row. The one
//! home of grid geometry for the mapper, the planner and the evaluations, and of the values of
//! the mapper's semantic grid and costmap.
use serde::{Deserialize, Serialize};

/// Values of the semantic grid (/map/semantic_grid, nav_msgs/OccupancyGrid data).
pub mod semantic {
    pub const UNEXPLORED: i8 = -1;
    /// Packed road, not covered by a drift.
    pub const ROAD: i8 = 0;
    /// Observed ground off the road (powder).
    pub const GROUND: i8 = 30;
    /// Snow raised above the ground model by drift_height_m or more (a drift; a snow-covered rock).
    pub const DRIFT: i8 = 70;
    /// Road or ground whose snow is rising, not lethal yet (`CostConfig::rise_caution_m`): a
    /// drift may be forming there; the UGV's controller slows down before it.
    pub const RISING: i8 = 50;
    /// Taller than obstacle_height_m above the ground model (trees, the UGV).
    pub const OBSTACLE: i8 = 100;

    /// The classes' colours in pictures and the labelled cloud: road dark grey, ground white,
    /// drift blue, rising orange, obstacle green, unexplored brown-grey.
    pub fn colour(s: i8) -> [u8; 3] {
        match s {
            ROAD => [70, 70, 80],
            GROUND => [235, 240, 250],
            DRIFT => [80, 160, 255],
            RISING => [255, 150, 40],
            OBSTACLE => [20, 120, 40],
            _ => [120, 110, 100],
        }
    }
}

/// Values of the costmap (/map/costmap): -1 unknown, 0..100, as costmap_2d's scaled to int8.
pub mod cost {
    pub const UNKNOWN: i8 = -1;
    pub const LETHAL: i8 = 100;
    /// Within the UGV's inscribed radius of a lethal cell: the centre may not go there.
    pub const INSCRIBED: i8 = 99;
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GridSpec {
    /// Corner of cell (0, 0) in odom (m).
    pub origin: [f64; 2],
    /// Edge of a cell (m).
    pub resolution: f64,
    pub width: usize,
    pub height: usize,
}

impl GridSpec {
    /// A grid covering the square [-half, half]^2 at `resolution`.
    pub fn square(half: f64, resolution: f64) -> GridSpec {
        let n = (2.0 * half / resolution).round() as usize;
        GridSpec { origin: [-half, -half], resolution, width: n, height: n }
    }
    pub fn len(&self) -> usize {
        self.width * self.height
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Cell (ix, iy) holding a point, None outside.
    #[inline]
    pub fn cell(&self, x: f64, y: f64) -> Option<(usize, usize)> {
        let fx = (x - self.origin[0]) / self.resolution;
        let fy = (y - self.origin[1]) / self.resolution;
        if fx >= 0.0 && fy >= 0.0 && (fx as usize) < self.width && (fy as usize) < self.height {
            Some((fx as usize, fy as usize))
        } else {
            None
        }
    }
    #[inline]
    pub fn index(&self, x: f64, y: f64) -> Option<usize> {
        self.cell(x, y).map(|(ix, iy)| self.flat(ix, iy))
    }
    /// Index of cell (ix, iy) in the row-major data (the inverse of `center_of`'s split).
    #[inline]
    pub fn flat(&self, ix: usize, iy: usize) -> usize {
        iy * self.width + ix
    }
    /// Centre of cell (ix, iy).
    #[inline]
    pub fn center(&self, ix: usize, iy: usize) -> (f64, f64) {
        (self.origin[0] + (ix as f64 + 0.5) * self.resolution, self.origin[1] + (iy as f64 + 0.5) * self.resolution)
    }
    #[inline]
    pub fn center_of(&self, i: usize) -> (f64, f64) {
        self.center(i % self.width, i / self.width)
    }
    /// The cells (ix, iy) whose centres lie within `r` (m) of the point (x, y), row by row;
    /// the point may be off the grid. None where `r` is not positive or the point not finite.
    pub fn disc(&self, x: f64, y: f64, r: f64) -> impl Iterator<Item = (usize, usize)> + '_ {
        let ok = r > 0.0 && x.is_finite() && y.is_finite() && self.width > 0 && self.height > 0;
        // the columns (rows) whose centres may be within r: index range clipped to the grid
        let span = |v: f64, o: f64, n: usize| {
            let lo = ((v - r - o) / self.resolution - 0.5).ceil().max(0.0);
            let hi = ((v + r - o) / self.resolution - 0.5).floor().min(n as f64 - 1.0);
            if ok && lo <= hi {
                (lo as usize, hi as usize + 1)
            } else {
                (0, 0)
            }
        };
        let ((x0, x1), (y0, y1)) = (span(x, self.origin[0], self.width), span(y, self.origin[1], self.height));
        (y0..y1).flat_map(move |iy| (x0..x1).map(move |ix| (ix, iy))).filter(move |&(ix, iy)| {
            let (cx, cy) = self.center(ix, iy);
            (cx - x).hypot(cy - y) <= r
        })
    }
    /// The indices of the cells within `n` cells of cell `i` (the (2n + 1)^2 square round it,
    /// clipped to the grid), `i` among them, row by row.
    pub fn window(&self, i: usize, n: usize) -> impl Iterator<Item = usize> {
        let (w, x, y) = (self.width, i % self.width, i / self.width);
        let (x0, x1) = (x.saturating_sub(n), (x + n).min(w - 1));
        (y.saturating_sub(n)..=(y + n).min(self.height - 1)).flat_map(move |yy| (x0..=x1).map(move |xx| yy * w + xx))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn a_disc_holds_the_cells_whose_centres_are_within_its_radius() {
        let g = GridSpec { origin: [0.0, 0.0], resolution: 1.0, width: 6, height: 5 };
        // brute force over the grid, the point on and off it and between centres
        for &(x, y, r) in &[(2.5, 2.5, 1.0), (2.5, 2.5, 1.5), (2.0, 2.0, 0.8), (0.1, 4.9, 2.0), (-1.0, 2.5, 1.6), (7.0, 7.0, 1.0), (3.3, 1.2, 0.3), (3.0, 2.5, 10.0)] {
            let want: Vec<(usize, usize)> = (0..5).flat_map(|iy| (0..6).map(move |ix| (ix, iy))).filter(|&(ix, iy)| (ix as f64 + 0.5 - x).hypot(iy as f64 + 0.5 - y) <= r).collect();
            assert_eq!(g.disc(x, y, r).collect::<Vec<_>>(), want, "({x}, {y}) r {r}");
        }
        assert_eq!(g.disc(2.5, 2.5, 1.0).count(), 5, "a centre and its four neighbours");
        assert_eq!(g.disc(2.5, 2.5, 0.0).count(), 0);
        assert_eq!(g.disc(f64::NAN, 2.5, 1.0).count(), 0);
        assert_eq!(g.disc(2.5, 2.5, f64::NAN).count(), 0);
        assert_eq!(g.disc(2.5, f64::INFINITY, 1.0).count(), 0);
    }
    #[test]
    fn a_window_is_clipped_to_the_grid() {
        let g = GridSpec { origin: [0.0, 0.0], resolution: 1.0, width: 5, height: 4 };
        assert_eq!(g.window(2 * 5 + 2, 1).collect::<Vec<_>>(), vec![6, 7, 8, 11, 12, 13, 16, 17, 18]);
        assert_eq!(g.window(0, 1).collect::<Vec<_>>(), vec![0, 1, 5, 6], "a corner");
        assert_eq!(g.window(19, 2).collect::<Vec<_>>(), vec![7, 8, 9, 12, 13, 14, 17, 18, 19]);
        assert_eq!(g.window(7, 0).collect::<Vec<_>>(), vec![7]);
    }
    #[test]
    fn cells_and_centres() {
        let g = GridSpec::square(10.0, 0.5);
        assert_eq!((g.width, g.height), (40, 40));
        assert_eq!(g.cell(-10.0, -10.0), Some((0, 0)));
        assert_eq!(g.cell(9.99, 0.1), Some((39, 20)));
        assert_eq!(g.cell(10.0, 0.0), None);
        assert_eq!(g.cell(0.0, -10.01), None);
        let (x, y) = g.center(3, 7);
        assert_eq!(g.cell(x, y), Some((3, 7)));
        assert_eq!(g.center_of(7 * 40 + 3), (x, y));
        assert_eq!(g.flat(3, 7), 7 * 40 + 3);
        assert_eq!(g.index(x, y), Some(g.flat(3, 7)));
        assert_eq!(g.center_of(g.flat(39, 39)), g.center(39, 39));
    }
}
