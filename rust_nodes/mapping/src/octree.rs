//! Safe wrapper over Debian's liboctomap `octomap::OcTree` (through cpp/octomap_shim.cpp).
use std::ffi::{c_char, c_int, CString};
use std::path::Path;

#[repr(C)]
struct RawTree {
    _p: [u8; 0],
}

extern "C" {
    fn snow_oct_new(res: f64) -> *mut RawTree;
    fn snow_oct_free(t: *mut RawTree);
    fn snow_oct_set_params(t: *mut RawTree, hit: f64, miss: f64, cmin: f64, cmax: f64);
    fn snow_oct_resolution(t: *const RawTree) -> f64;
    fn snow_oct_size(t: *const RawTree) -> usize;
    fn snow_oct_memory(t: *const RawTree) -> usize;
    fn snow_oct_leaf_count(t: *const RawTree) -> usize;
    fn snow_oct_update_inner(t: *mut RawTree);
    fn snow_oct_prune(t: *mut RawTree);
    fn snow_oct_insert_scan(
        t: *mut RawTree, pts: *const f64, n: usize, ox: f64, oy: f64, oz: f64, max_range: f64, free_tail: f64, lazy: c_int,
        hits: *mut usize,
    ) -> usize;
    fn snow_oct_insert_point_cloud(
        t: *mut RawTree, pts: *const f64, n: usize, ox: f64, oy: f64, oz: f64, max_range: f64, lazy: c_int, discretize: c_int,
    );
    fn snow_oct_search(t: *const RawTree, x: f64, y: f64, z: f64, log_odds: *mut f32) -> c_int;
    fn snow_oct_key(t: *const RawTree, x: f64, y: f64, z: f64) -> u64;
    fn snow_oct_leaves(t: *const RawTree, out: *mut f64, cap: usize, occupied_only: c_int) -> usize;
    fn snow_oct_write_binary(t: *mut RawTree, path: *const c_char) -> c_int;
    fn snow_oct_read_binary(path: *const c_char) -> *mut RawTree;
}

/// OctoMap's sensor model (its defaults: hit 0.7, miss 0.4, clamping 0.12 / 0.97).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorModel {
    pub prob_hit: f64,
    pub prob_miss: f64,
    pub clamping_min: f64,
    pub clamping_max: f64,
}

impl Default for SensorModel {
    fn default() -> Self {
        SensorModel { prob_hit: 0.7, prob_miss: 0.4, clamping_min: 0.1192, clamping_max: 0.971 }
    }
}

/// One leaf of the tree: centre, edge length, log-odds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Leaf {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub size: f64,
    pub log_odds: f32,
}

/// What one scan did to the tree.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ScanStats {
    pub hits: usize,
    pub updated_voxels: usize,
}

pub struct OcTree {
    raw: *mut RawTree,
}

// The tree is owned by this handle alone; liboctomap's OcTree has no thread affinity.
unsafe impl Send for OcTree {}

impl OcTree {
    pub fn new(resolution: f64, model: &SensorModel) -> Result<OcTree, String> {
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(format!("octree resolution must be > 0, got {resolution}"));
        }
        let raw = unsafe { snow_oct_new(resolution) };
        if raw.is_null() {
            return Err("liboctomap could not create the tree".into());
        }
        let t = OcTree { raw };
        t.set_model(model);
        Ok(t)
    }

    pub fn set_model(&self, m: &SensorModel) {
        unsafe { snow_oct_set_params(self.raw, m.prob_hit, m.prob_miss, m.clamping_min, m.clamping_max) }
    }

    pub fn resolution(&self) -> f64 {
        unsafe { snow_oct_resolution(self.raw) }
    }
    /// Nodes in the tree (inner and leaves).
    pub fn size(&self) -> usize {
        unsafe { snow_oct_size(self.raw) }
    }
    pub fn leaf_count(&self) -> usize {
        unsafe { snow_oct_leaf_count(self.raw) }
    }
    /// liboctomap's own estimate of its memory use (bytes).
    pub fn memory_bytes(&self) -> usize {
        unsafe { snow_oct_memory(self.raw) }
    }
    pub fn update_inner_occupancy(&mut self) {
        unsafe { snow_oct_update_inner(self.raw) }
    }
    pub fn prune(&mut self) {
        unsafe { snow_oct_prune(self.raw) }
    }

    /// Integrate one scan: end points (odom) seen from `origin`, OctoMap's ray keys and
    /// log-odds updates; free space over the last `free_tail` m of each ray (<= 0: the whole ray),
    /// rays longer than `max_range` (<= 0: no limit) cut there and free only.
    pub fn insert_scan(&mut self, points: &[[f64; 3]], origin: [f64; 3], max_range: f64, free_tail: f64, lazy: bool) -> ScanStats {
        let mut hits = 0usize;
        let updated = unsafe {
            snow_oct_insert_scan(
                self.raw,
                points.as_ptr() as *const f64,
                points.len(),
                origin[0],
                origin[1],
                origin[2],
                max_range,
                free_tail,
                lazy as c_int,
                &mut hits,
            )
        };
        ScanStats { hits, updated_voxels: updated }
    }

    /// liboctomap's `insertPointCloud` on the same points (the reference of the benchmark).
    pub fn insert_point_cloud(&mut self, points: &[[f64; 3]], origin: [f64; 3], max_range: f64, lazy: bool, discretize: bool) {
        unsafe {
            snow_oct_insert_point_cloud(
                self.raw,
                points.as_ptr() as *const f64,
                points.len(),
                origin[0],
                origin[1],
                origin[2],
                max_range,
                lazy as c_int,
                discretize as c_int,
            )
        }
    }

    /// Log-odds of the voxel at a point, None where unknown.
    pub fn log_odds(&self, p: [f64; 3]) -> Option<f32> {
        let mut l = 0f32;
        (unsafe { snow_oct_search(self.raw, p[0], p[1], p[2], &mut l) } == 1).then_some(l)
    }

    /// Occupied (log-odds > 0), free, or None where unknown.
    pub fn occupied(&self, p: [f64; 3]) -> Option<bool> {
        self.log_odds(p).map(|l| l > 0.0)
    }

    /// OctoMap's key of the voxel holding `p`, packed x | y << 16 | z << 32; None outside.
    pub fn key(&self, p: [f64; 3]) -> Option<u64> {
        let k = unsafe { snow_oct_key(self.raw, p[0], p[1], p[2]) };
        (k != u64::MAX).then_some(k)
    }

    pub fn leaves(&self, occupied_only: bool) -> Vec<Leaf> {
        let n = unsafe { snow_oct_leaves(self.raw, std::ptr::null_mut(), 0, occupied_only as c_int) };
        let mut buf = vec![0f64; 5 * n];
        let m = unsafe { snow_oct_leaves(self.raw, buf.as_mut_ptr(), n, occupied_only as c_int) }.min(n);
        buf[..5 * m].chunks_exact(5).map(|r| Leaf { x: r[0], y: r[1], z: r[2], size: r[3], log_odds: r[4] as f32 }).collect()
    }

    /// Write OctoMap's compact `.bt` file (maximum-likelihood occupancy, as octomap-tools read it).
    pub fn write_bt(&mut self, path: &Path) -> Result<(), String> {
        let c = CString::new(path.to_string_lossy().as_bytes()).map_err(|_| "path has a NUL byte".to_string())?;
        if unsafe { snow_oct_write_binary(self.raw, c.as_ptr()) } == 1 {
            Ok(())
        } else {
            Err(format!("liboctomap could not write {}", path.display()))
        }
    }

    /// Read a `.bt` file (any OctoMap OcTree binary file).
    pub fn read_bt(path: &Path) -> Result<OcTree, String> {
        let c = CString::new(path.to_string_lossy().as_bytes()).map_err(|_| "path has a NUL byte".to_string())?;
        let raw = unsafe { snow_oct_read_binary(c.as_ptr()) };
        if raw.is_null() {
            return Err(format!("{} is not a readable OctoMap .bt file", path.display()));
        }
        Ok(OcTree { raw })
    }
}

impl Drop for OcTree {
    fn drop(&mut self) {
        unsafe { snow_oct_free(self.raw) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn a_ray_marks_its_end_occupied_and_the_way_free() {
        let mut t = OcTree::new(0.25, &SensorModel::default()).unwrap();
        let s = t.insert_scan(&[[5.0, 0.1, 0.1]], [0.1, 0.1, 0.1], -1.0, -1.0, false);
        assert_eq!(s.hits, 1);
        assert_eq!(t.occupied([5.0, 0.1, 0.1]), Some(true));
        assert_eq!(t.occupied([2.5, 0.1, 0.1]), Some(false));
        assert_eq!(t.occupied([0.1, 3.0, 0.1]), None);
        // OctoMap's log-odds of one hit and one miss
        assert!((t.log_odds([5.0, 0.1, 0.1]).unwrap() - (0.7f32 / 0.3).ln()).abs() < 1e-4);
        assert!((t.log_odds([2.5, 0.1, 0.1]).unwrap() - (0.4f32 / 0.6).ln()).abs() < 1e-4);
    }
    #[test]
    fn free_tail_limits_the_free_space_and_max_range_cuts_the_ray() {
        let mut t = OcTree::new(0.25, &SensorModel::default()).unwrap();
        t.insert_scan(&[[10.0, 0.1, 0.1]], [0.1, 0.1, 0.1], -1.0, 2.0, false);
        assert_eq!(t.occupied([9.0, 0.1, 0.1]), Some(false));
        assert_eq!(t.occupied([5.0, 0.1, 0.1]), None, "free space only over the last 2 m");
        let mut t = OcTree::new(0.25, &SensorModel::default()).unwrap();
        let s = t.insert_scan(&[[10.0, 0.1, 0.1]], [0.1, 0.1, 0.1], 6.0, -1.0, false);
        assert_eq!(s.hits, 0);
        assert_eq!(t.occupied([10.0, 0.1, 0.1]), None);
        assert_eq!(t.occupied([5.0, 0.1, 0.1]), Some(false));
    }
    #[test]
    fn same_result_as_insert_point_cloud_on_full_rays() {
        let pts: Vec<[f64; 3]> = (0..200).map(|i| [(i % 20) as f64 * 0.3 - 3.0, (i / 20) as f64 * 0.3 - 1.5, -8.0]).collect();
        let mut a = OcTree::new(0.2, &SensorModel::default()).unwrap();
        let mut b = OcTree::new(0.2, &SensorModel::default()).unwrap();
        for _ in 0..3 {
            a.insert_scan(&pts, [0.0, 0.0, 0.0], -1.0, -1.0, false);
            b.insert_point_cloud(&pts, [0.0, 0.0, 0.0], -1.0, false, false);
        }
        let (la, lb) = (a.leaves(false), b.leaves(false));
        assert_eq!(la.len(), lb.len());
        for (x, y) in la.iter().zip(&lb) {
            assert_eq!((x.x, x.y, x.z, x.size), (y.x, y.y, y.z, y.size));
            assert!((x.log_odds - y.log_odds).abs() < 1e-5);
        }
    }
    #[test]
    fn bt_round_trip_and_bad_file() {
        let dir = std::env::temp_dir().join(format!("snow_map_bt_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut t = OcTree::new(0.25, &SensorModel::default()).unwrap();
        t.insert_scan(&[[3.1, 1.05, -5.05], [2.0, -1.0, -5.0]], [0.0, 0.0, 0.0], -1.0, -1.0, false);
        let p = dir.join("m.bt");
        t.write_bt(&p).unwrap();
        let r = OcTree::read_bt(&p).unwrap();
        assert_eq!(r.resolution(), 0.25);
        assert_eq!(r.occupied([3.1, 1.05, -5.05]), Some(true));
        assert_eq!(r.occupied([1.55, 0.525, -2.525]), Some(false));
        assert_eq!(r.leaf_count(), t.leaf_count());
        std::fs::write(dir.join("bad.bt"), b"# not an octomap\n").unwrap();
        assert!(OcTree::read_bt(&dir.join("bad.bt")).is_err());
        assert!(OcTree::read_bt(&dir.join("missing.bt")).is_err());
        assert!(OcTree::new(0.0, &SensorModel::default()).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
