//! A TF buffer (rosrust has no tf2): fed with /tf and /tf_static messages, it answers
//! `lookup(target, source, t)`, the transform that maps points in `source` into `target` at
//! time `t`, walking the tree through the common ancestor. Dynamic links are interpolated
//! (linear for translation, slerp for rotation) between the two stamps around `t`; asking
//! outside a link's history by more than `max_extrapolation` is an error, as tf2's
//! ExtrapolationException. Static links hold at all times.
use crate::msg::geometry_msgs::TransformStamped;
use crate::msg::tf2_msgs::TFMessage;
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use std::collections::{BTreeMap, HashMap};

#[derive(Clone, Debug)]
struct Link {
    parent: String,
    /// stamp (ns) -> parent_from_child
    history: BTreeMap<u64, Isometry3<f64>>,
    is_static: bool,
}

#[derive(Clone, Debug)]
pub struct TfBuffer {
    links: HashMap<String, Link>,
    /// History kept per dynamic link (ns).
    pub cache_ns: u64,
    /// How far past the newest (or before the oldest) stamp a dynamic link may be used (ns).
    pub max_extrapolation_ns: u64,
}

#[derive(Clone, Debug, PartialEq)]
pub enum TfError {
    /// The frames are not connected (yet).
    NotConnected(String, String),
    /// `t` is outside a link's history.
    Extrapolation { child: String, t_ns: u64, oldest_ns: u64, newest_ns: u64 },
    /// A transform for this child frame was dropped: non-finite, not a unit quaternion, or an
    /// implausible translation (`crate::valid`'s words).
    Invalid(String, String),
}

impl std::fmt::Display for TfError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TfError::NotConnected(a, b) => write!(f, "no TF path between '{a}' and '{b}'"),
            TfError::Extrapolation { child, t_ns, oldest_ns, newest_ns } => write!(
                f,
                "TF of '{child}' at {:.3} s is outside its history [{:.3}, {:.3}] s",
                *t_ns as f64 * 1e-9,
                *oldest_ns as f64 * 1e-9,
                *newest_ns as f64 * 1e-9
            ),
            TfError::Invalid(c, why) => write!(f, "dropping the transform of '{c}': {why}"),
        }
    }
}

fn strip(f: &str) -> &str {
    f.trim_start_matches('/')
}

pub fn iso_from_msg(t: &TransformStamped) -> Option<Isometry3<f64>> {
    let (tr, r) = (&t.transform.translation, &t.transform.rotation);
    iso([tr.x, tr.y, tr.z], [r.x, r.y, r.z, r.w])
}

/// A geometry_msgs/Pose as the isometry parent_from_child (None if not finite or the
/// quaternion is zero).
pub fn iso_from_pose(p: &crate::msg::geometry_msgs::Pose) -> Option<Isometry3<f64>> {
    let (tr, r) = (&p.position, &p.orientation);
    iso([tr.x, tr.y, tr.z], [r.x, r.y, r.z, r.w])
}

fn iso(tr: [f64; 3], [x, y, z, w]: [f64; 4]) -> Option<Isometry3<f64>> {
    let q = Quaternion::new(w, x, y, z);
    let ok = tr.iter().chain(&[x, y, z, w]).all(|v| v.is_finite()) && q.norm() > 1e-6;
    ok.then(|| Isometry3::from_parts(Translation3::new(tr[0], tr[1], tr[2]), UnitQuaternion::from_quaternion(q)))
}

/// A TransformStamped of `parent_from_child` at `stamp_ns` (the one place that builds them).
pub fn transform_msg(parent: &str, child: &str, stamp_ns: u64, m: &Isometry3<f64>) -> TransformStamped {
    use crate::convert::geom::{quat, vec3};
    use crate::msg::geometry_msgs::Transform;
    TransformStamped {
        header: crate::msg::std_msgs::Header {
            seq: 0,
            stamp: rosrust::Time { sec: (stamp_ns / 1_000_000_000) as u32, nsec: (stamp_ns % 1_000_000_000) as u32 },
            frame_id: parent.into(),
        },
        child_frame_id: child.into(),
        transform: Transform { translation: vec3(&m.translation.vector), rotation: quat(&m.rotation) },
    }
}

impl Default for TfBuffer {
    fn default() -> Self {
        TfBuffer { links: HashMap::new(), cache_ns: 10_000_000_000, max_extrapolation_ns: 100_000_000 }
    }
}

impl TfBuffer {
    pub fn new() -> Self {
        Self::default()
    }

    /// Add every transform of a /tf (or, with `is_static`, /tf_static) message; returns the
    /// invalid ones' errors (they are dropped, the rest is kept).
    pub fn add_message(&mut self, m: &TFMessage, is_static: bool) -> Vec<TfError> {
        m.transforms.iter().filter_map(|t| self.add(t, is_static).err()).collect()
    }

    pub fn add(&mut self, t: &TransformStamped, is_static: bool) -> Result<(), TfError> {
        let child = strip(&t.child_frame_id).to_string();
        let (tr, r) = (&t.transform.translation, &t.transform.rotation);
        crate::valid::point("translation", &crate::msg::geometry_msgs::Point { x: tr.x, y: tr.y, z: tr.z })
            .and_then(|_| crate::valid::quaternion("rotation", r))
            .map_err(|why| TfError::Invalid(child.clone(), why))?;
        let iso = iso_from_msg(t).ok_or_else(|| TfError::Invalid(child.clone(), "zero quaternion".into()))?;
        let stamp = t.header.stamp.sec as u64 * 1_000_000_000 + t.header.stamp.nsec as u64;
        let link = self.links.entry(child).or_insert_with(|| Link { parent: String::new(), history: BTreeMap::new(), is_static });
        link.parent = strip(&t.header.frame_id).to_string();
        link.is_static = is_static;
        if is_static {
            link.history.clear();
            link.history.insert(0, iso);
        } else {
            link.history.insert(stamp, iso);
            let newest = *link.history.keys().next_back().unwrap();
            let cut = newest.saturating_sub(self.cache_ns);
            link.history = link.history.split_off(&cut);
        }
        Ok(())
    }

    /// Forget all dynamic history (the clock jumped back: a bag restarted).
    pub fn clear_dynamic(&mut self) {
        self.links.retain(|_, l| l.is_static);
    }

    fn link_at(&self, child: &str, t_ns: u64) -> Result<Isometry3<f64>, TfError> {
        let l = &self.links[child];
        if l.is_static {
            return Ok(l.history[&0]);
        }
        let (oldest, newest) = (*l.history.keys().next().unwrap(), *l.history.keys().next_back().unwrap());
        let err = || TfError::Extrapolation { child: child.to_string(), t_ns, oldest_ns: oldest, newest_ns: newest };
        if t_ns > newest.saturating_add(self.max_extrapolation_ns) || t_ns.saturating_add(self.max_extrapolation_ns) < oldest {
            return Err(err());
        }
        let before = l.history.range(..=t_ns).next_back();
        let after = l.history.range(t_ns..).next();
        Ok(match (before, after) {
            (Some((&ta, a)), Some((&tb, b))) if tb > ta => {
                let s = (t_ns - ta) as f64 / (tb - ta) as f64;
                let tr = a.translation.vector.lerp(&b.translation.vector, s);
                let rot = a.rotation.slerp(&b.rotation, s);
                Isometry3::from_parts(Translation3::from(tr), rot)
            }
            (Some((_, a)), _) => *a,
            (None, Some((_, b))) => *b,
            (None, None) => return Err(err()),
        })
    }

    /// Chain from `frame` up to the root: (frame, parent) pairs.
    fn ancestors(&self, frame: &str) -> Vec<String> {
        let mut out = vec![frame.to_string()];
        let mut f = frame.to_string();
        while let Some(l) = self.links.get(&f) {
            if out.contains(&l.parent) || out.len() > 64 {
                break;
            }
            out.push(l.parent.clone());
            f = l.parent.clone();
        }
        out
    }

    /// `target_from_source` at `t_ns`.
    pub fn lookup(&self, target: &str, source: &str, t_ns: u64) -> Result<Isometry3<f64>, TfError> {
        let (target, source) = (strip(target), strip(source));
        let up_s = self.ancestors(source);
        let up_t = self.ancestors(target);
        let Some(common) = up_s.iter().find(|f| up_t.contains(f)).cloned() else {
            return Err(TfError::NotConnected(target.into(), source.into()));
        };
        let chain = |up: &[String]| -> Result<Isometry3<f64>, TfError> {
            // common_from_frame
            let mut m = Isometry3::identity();
            for f in up.iter().take_while(|f| **f != common) {
                m = self.link_at(f, t_ns)? * m;
            }
            Ok(m)
        };
        let common_from_source = chain(&up_s)?;
        let common_from_target = chain(&up_t)?;
        Ok(common_from_target.inverse() * common_from_source)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::msg::geometry_msgs::{Quaternion as Q, Transform, Vector3 as V};
    use crate::msg::std_msgs::Header;
    use rosrust::Time;

    fn tf(parent: &str, child: &str, t_ns: u64, x: f64, yaw: f64) -> TransformStamped {
        let (s, c) = (yaw / 2.0).sin_cos();
        TransformStamped {
            header: Header { seq: 0, stamp: Time { sec: (t_ns / 1_000_000_000) as u32, nsec: (t_ns % 1_000_000_000) as u32 }, frame_id: parent.into() },
            child_frame_id: child.into(),
            transform: Transform { translation: V { x, y: 0.0, z: 0.0 }, rotation: Q { x: 0.0, y: 0.0, z: s, w: c } },
        }
    }

    #[test]
    fn chains_static_and_dynamic_links_and_interpolates() {
        let mut b = TfBuffer::new();
        b.add(&tf("uav/base_link", "uav/camera_optical", 0, 0.5, 0.0), true).unwrap();
        b.add(&tf("odom", "uav/base_link", 1_000_000_000, 1.0, 0.0), false).unwrap();
        b.add(&tf("/odom", "uav/base_link", 2_000_000_000, 3.0, std::f64::consts::FRAC_PI_2), false).unwrap();
        let m = b.lookup("odom", "uav/camera_optical", 1_500_000_000).unwrap();
        // base at x = 2, yawed 45 degrees; the camera 0.5 m ahead of it
        let yaw = std::f64::consts::FRAC_PI_4;
        assert!((m.translation.x - (2.0 + 0.5 * yaw.cos())).abs() < 1e-9 && (m.translation.y - 0.5 * yaw.sin()).abs() < 1e-9, "{m:?}");
        // inverse direction
        let inv = b.lookup("uav/camera_optical", "odom", 1_500_000_000).unwrap();
        assert!((inv * m).translation.vector.norm() < 1e-9);
        // static links hold at any time; dynamic ones only near their history
        assert!(b.lookup("uav/base_link", "uav/camera_optical", 99_000_000_000).is_ok());
        assert!(matches!(b.lookup("odom", "uav/base_link", 2_050_000_000), Ok(_)));
        assert!(matches!(b.lookup("odom", "uav/base_link", 2_500_000_000), Err(TfError::Extrapolation { .. })));
        assert!(matches!(b.lookup("odom", "ugv/base_link", 1_500_000_000), Err(TfError::NotConnected(..))));
        b.clear_dynamic();
        assert!(b.lookup("odom", "uav/camera_optical", 1_500_000_000).is_err());
        assert!(b.lookup("uav/base_link", "uav/camera_optical", 0).is_ok());
    }

    #[test]
    fn invalid_transforms_are_dropped() {
        let mut b = TfBuffer::new();
        let mut bad = tf("odom", "x", 0, f64::NAN, 0.0);
        assert!(matches!(b.add(&bad, false), Err(TfError::Invalid(c, why)) if c == "x" && why.contains("non-finite")));
        bad.transform.translation.x = 0.0;
        bad.transform.rotation = Q { x: 0.0, y: 0.0, z: 0.0, w: 0.0 };
        assert!(b.add(&bad, false).is_err());
        bad.transform.rotation = Q { x: 0.0, y: 0.0, z: 0.0, w: 2.0 };
        assert!(matches!(b.add(&bad, false), Err(TfError::Invalid(_, why)) if why.contains("not a unit quaternion")));
        assert!(b.lookup("odom", "x", 0).is_err());
        let m = TFMessage { transforms: vec![tf("odom", "a", 0, 1.0, 0.0), bad] };
        assert_eq!(b.add_message(&m, false).len(), 1);
        assert!(b.lookup("odom", "a", 0).is_ok());
    }
}
