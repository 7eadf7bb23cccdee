//! Grids on the wire: nav_msgs/OccupancyGrid to and from `GridSpec` + values, and the mirror a
//! consumer keeps of the mapper's two grids from the full grids and /map/updates.
use crate::msg::geometry_msgs::{Point, Pose, Quaternion};
use crate::msg::nav_msgs::{MapMetaData, OccupancyGrid};
use crate::msg::snow_nav_msgs::MapUpdate;
use crate::msg::std_msgs::Header;
use snow_common::GridSpec;

pub fn occupancy_grid(spec: &GridSpec, data: &[i8], header: Header) -> OccupancyGrid {
    OccupancyGrid {
        info: MapMetaData {
            map_load_time: header.stamp,
            resolution: spec.resolution as f32,
            width: spec.width as u32,
            height: spec.height as u32,
            origin: Pose { position: Point { x: spec.origin[0], y: spec.origin[1], z: 0.0 }, orientation: Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 1.0 } },
        },
        header,
        data: data.to_vec(),
    }
}

/// The grid geometry of a message; Err when it is not an axis-aligned grid we can use.
pub fn spec_of(g: &OccupancyGrid) -> Result<GridSpec, String> {
    crate::valid::occupancy_grid(g)?;
    let i = &g.info;
    let q = &i.origin.orientation;
    if !(i.resolution > 0.0 && i.resolution.is_finite()) || i.width == 0 || i.height == 0 {
        return Err(format!("grid of {}x{} cells at {} m", i.width, i.height, i.resolution));
    }
    if g.data.len() != (i.width * i.height) as usize {
        return Err(format!("grid {}x{} with {} values", i.width, i.height, g.data.len()));
    }
    if (q.z.abs() > 1e-6 || q.x.abs() > 1e-6 || q.y.abs() > 1e-6) || !i.origin.position.x.is_finite() || !i.origin.position.y.is_finite() {
        return Err("grid origin is rotated or not finite".into());
    }
    Ok(GridSpec { origin: [i.origin.position.x, i.origin.position.y], resolution: i.resolution as f64, width: i.width as usize, height: i.height as usize })
}

pub fn map_update(spec: &GridSpec, cells: &[u32], semantic: &[i8], cost: &[i8], revision: u64, header: Header) -> MapUpdate {
    MapUpdate {
        header,
        revision,
        width: spec.width as u32,
        height: spec.height as u32,
        cells: cells.to_vec(),
        semantic: cells.iter().map(|&k| semantic[k as usize]).collect(),
        cost: cells.iter().map(|&k| cost[k as usize]).collect(),
    }
}

/// A consumer's copy of /map/semantic_grid and /map/costmap, kept current by /map/updates.
#[derive(Clone, Debug, Default)]
pub struct GridMirror {
    pub spec: Option<GridSpec>,
    pub semantic: Vec<i8>,
    pub cost: Vec<i8>,
    pub revision: Option<u64>,
    /// Updates that arrived after a gap in revisions (counted; the next full grid repairs it).
    pub gaps: u64,
}

impl GridMirror {
    /// A full grid: `semantic = true` for /map/semantic_grid, false for /map/costmap.
    pub fn full(&mut self, g: &OccupancyGrid, semantic: bool) -> Result<(), String> {
        let spec = spec_of(g)?;
        if self.spec != Some(spec) {
            self.spec = Some(spec);
            self.semantic = vec![-1; spec.len()];
            self.cost = vec![-1; spec.len()];
        }
        if semantic {
            self.semantic.copy_from_slice(&g.data);
        } else {
            self.cost.copy_from_slice(&g.data);
        }
        Ok(())
    }

    /// Apply /map/updates; returns the cells changed. Err (nothing applied) when the update does
    /// not fit the grid held.
    pub fn update(&mut self, u: &MapUpdate) -> Result<usize, String> {
        let Some(spec) = self.spec else { return Err("update before any full grid".into()) };
        check_update(u, Some((spec.width as u32, spec.height as u32)))?;
        if let Some(r) = self.revision {
            if u.revision != r + 1 && u.revision > r {
                self.gaps += 1;
            }
        }
        self.revision = Some(u.revision);
        for (i, &k) in u.cells.iter().enumerate() {
            self.semantic[k as usize] = u.semantic[i];
            self.cost[k as usize] = u.cost[i];
        }
        Ok(u.cells.len())
    }
}

/// A map update that can be applied: for a grid of `grid` (width, height) when one is held, as
/// many semantic and cost values as cells, every cell inside its grid, every value in -1..=100.
pub fn check_update(u: &MapUpdate, grid: Option<(u32, u32)>) -> Result<(), String> {
    if let Some((w, h)) = grid {
        if (u.width, u.height) != (w, h) {
            return Err(format!("update for a {}x{} grid, holding {w}x{h}", u.width, u.height));
        }
    }
    if u.semantic.len() != u.cells.len() || u.cost.len() != u.cells.len() {
        return Err(format!("update with {} cells, {} semantic and {} cost values", u.cells.len(), u.semantic.len(), u.cost.len()));
    }
    let n = u.width as u64 * u.height as u64;
    if let Some(k) = u.cells.iter().find(|&&k| k as u64 >= n) {
        return Err(format!("update cell {k} outside the {}x{} grid", u.width, u.height));
    }
    if let Some(v) = u.cost.iter().chain(&u.semantic).find(|&&v| !(-1..=100).contains(&v)) {
        return Err(format!("update value {v} outside -1..=100"));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn mirror_follows_full_grids_and_updates() {
        let spec = GridSpec::square(2.0, 0.5);
        let mut sem = vec![-1i8; spec.len()];
        let mut cost = vec![-1i8; spec.len()];
        let mut m = GridMirror::default();
        let u0 = map_update(&spec, &[3], &sem, &cost, 1, Header::default());
        assert!(m.update(&u0).is_err(), "no grid yet");
        m.full(&occupancy_grid(&spec, &sem, Header::default()), true).unwrap();
        m.full(&occupancy_grid(&spec, &cost, Header::default()), false).unwrap();
        sem[5] = 0;
        cost[5] = 1;
        sem[7] = 100;
        cost[7] = 100;
        assert_eq!(m.update(&map_update(&spec, &[5, 7], &sem, &cost, 1, Header::default())).unwrap(), 2);
        assert_eq!((m.semantic[5], m.cost[7]), (0, 100));
        m.update(&map_update(&spec, &[5], &sem, &cost, 3, Header::default())).unwrap();
        assert_eq!(m.gaps, 1);
        let mut bad = map_update(&spec, &[5], &sem, &cost, 4, Header::default());
        bad.cells[0] = 10_000;
        assert!(m.update(&bad).is_err());
        bad.width = 3;
        assert!(m.update(&bad).is_err());
        let mut g = occupancy_grid(&spec, &sem, Header::default());
        g.data.pop();
        assert!(m.full(&g, true).is_err());
        assert_eq!(spec_of(&occupancy_grid(&spec, &sem, Header::default())).unwrap(), spec);
    }
}

/// SE(2) poses (x, y, yaw) as nav_msgs/Path in `header`'s frame (z = 0).
pub fn path_msg(poses: &[[f64; 3]], header: Header) -> crate::msg::nav_msgs::Path {
    use crate::msg::geometry_msgs::PoseStamped;
    crate::msg::nav_msgs::Path {
        poses: poses
            .iter()
            .map(|p| {
                let (s, c) = (p[2] / 2.0).sin_cos();
                PoseStamped { header: header.clone(), pose: Pose { position: Point { x: p[0], y: p[1], z: 0.0 }, orientation: Quaternion { x: 0.0, y: 0.0, z: s, w: c } } }
            })
            .collect(),
        header,
    }
}

/// Yaw of a quaternion (rad), None when it is not finite or not normalisable.
pub fn yaw_of(q: &Quaternion) -> Option<f64> {
    let n = (q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w).sqrt();
    if !(n.is_finite() && n > 1e-9) {
        return None;
    }
    Some((2.0 * (q.w * q.z + q.x * q.y)).atan2(q.w * q.w + q.x * q.x - q.y * q.y - q.z * q.z))
}

/// nav_msgs/Path back to SE(2) poses; Err on a non-finite pose.
pub fn path_poses(p: &crate::msg::nav_msgs::Path) -> Result<Vec<[f64; 3]>, String> {
    p.poses
        .iter()
        .map(|s| {
            let (x, y) = (s.pose.position.x, s.pose.position.y);
            match yaw_of(&s.pose.orientation) {
                Some(yaw) if x.is_finite() && y.is_finite() => Ok([x, y, yaw]),
                _ => Err("path pose is not finite".to_string()),
            }
        })
        .collect()
}

#[cfg(test)]
mod path_tests {
    use super::*;
    #[test]
    fn paths_round_trip() {
        let poses = vec![[1.0, 2.0, 0.5], [3.0, -1.0, -2.9]];
        let back = path_poses(&path_msg(&poses, Header::default())).unwrap();
        for (a, b) in poses.iter().zip(&back) {
            assert!((a[0] - b[0]).abs() < 1e-12 && (a[2] - b[2]).abs() < 1e-9);
        }
        let mut m = path_msg(&poses, Header::default());
        m.poses[0].pose.orientation = Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 0.0 };
        assert!(path_poses(&m).is_err());
    }
}
