//! The direction the UGV is commanded to travel where it is: forward or backing up, from the
//! trajectory it is sent (odom poses, in order). The pieces between cusps are the controller's
//! own (`snow_control::split_at_cusps`: pure pursuit drives a piece forward or backing up as
//! that split says), so this is the sign of the speed it commands there. With the track's
//! motion it gives the heading without the camera (`filter::Track::set_travel`).
use nalgebra::Vector2;

/// Forward (true) or backing up (false) where the trajectory passes within `radius_m` (m) of
/// `at` (odom, m): None where it does not, or where pieces of both directions do (at a cusp, or
/// where a three-point turn doubles back on itself), or `at` or a pose is not finite.
pub fn commanded_travel(trajectory: &[[f64; 3]], at: Vector2<f64>, radius_m: f64) -> Option<bool> {
    if !(at.iter().all(|v| v.is_finite()) && radius_m > 0.0) || trajectory.iter().flatten().any(|v| !v.is_finite()) {
        return None;
    }
    let near = |p: &[f64; 3]| (p[0] - at.x).hypot(p[1] - at.y) <= radius_m;
    let mut found = None;
    for (poses, forward) in snow_control::split_at_cusps(trajectory) {
        // a piece is near where a pose or a stretch between two poses is
        let close = poses.iter().any(near) || poses.windows(2).any(|w| segment_distance(w[0], w[1], at) <= radius_m);
        if !close || poses.len() < 2 {
            continue;
        }
        match found {
            None => found = Some(forward),
            Some(f) if f == forward => {}
            Some(_) => return None,
        }
    }
    found
}

/// Distance (m) from `p` to the segment a-b (their x, y).
fn segment_distance(a: [f64; 3], b: [f64; 3], p: Vector2<f64>) -> f64 {
    let (a, b) = (Vector2::new(a[0], a[1]), Vector2::new(b[0], b[1]));
    let ab = b - a;
    let l2 = ab.norm_squared();
    let s = if l2 > 0.0 { ((p - a).dot(&ab) / l2).clamp(0.0, 1.0) } else { 0.0 };
    (a + ab * s - p).norm()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Poses every 0.2 m along x from x0 to x1, heading `yaw`, in that order.
    fn line(x0: f64, x1: f64, yaw: f64) -> Vec<[f64; 3]> {
        let n = ((x1 - x0).abs() / 0.2).round() as usize;
        (0..=n).map(|i| [x0 + (x1 - x0) * i as f64 / n as f64, 0.0, yaw]).collect()
    }

    #[test]
    fn forward_and_backing_up_where_the_ugv_is_and_none_at_a_cusp_or_off_the_trajectory() {
        // forward along +x from 0 to 10, then backing up (heading still +x) from 10 to 4
        let mut t = line(0.0, 10.0, 0.0);
        t.extend(line(10.0, 4.0, 0.0).into_iter().skip(1));
        // the two pieces overlap from 4 to 10: there both are near
        assert_eq!(commanded_travel(&t, Vector2::new(2.0, 0.3), 1.0), Some(true));
        assert_eq!(commanded_travel(&t, Vector2::new(7.0, 0.0), 1.0), None, "both pieces near");
        assert_eq!(commanded_travel(&t, Vector2::new(2.0, 3.0), 1.0), None, "off the trajectory");
        let back = line(10.0, 4.0, 0.0);
        assert_eq!(commanded_travel(&back, Vector2::new(7.0, 0.5), 1.0), Some(false), "backing up");
        // driven forward facing -x (the poses' heading -x, in the order of motion)
        assert_eq!(commanded_travel(&line(10.0, 0.0, std::f64::consts::PI), Vector2::new(5.0, 0.0), 1.0), Some(true));
        // sparse poses: the stretch between them counts
        assert_eq!(commanded_travel(&[[0.0, 0.0, 0.0], [8.0, 0.0, 0.0]], Vector2::new(4.0, 0.5), 1.0), Some(true));
    }

    #[test]
    fn nothing_from_an_empty_single_or_unsound_trajectory() {
        let at = Vector2::new(0.0, 0.0);
        assert_eq!(commanded_travel(&[], at, 1.0), None);
        assert_eq!(commanded_travel(&[[0.0, 0.0, 0.0]], at, 1.0), None, "one pose: no direction");
        assert_eq!(commanded_travel(&[[0.0, 0.0, 0.0], [f64::NAN, 0.0, 0.0]], at, 1.0), None);
        assert_eq!(commanded_travel(&line(0.0, 4.0, 0.0), Vector2::new(f64::INFINITY, 0.0), 1.0), None);
        assert_eq!(commanded_travel(&line(0.0, 4.0, 0.0), at, 0.0), None);
    }
}
