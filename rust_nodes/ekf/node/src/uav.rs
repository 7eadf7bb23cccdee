//! The UAV's localisation as ekf.launch wires it, in one process for the offline evaluations
//! and the replay tests' golden runs: navsat_transform (config/navsat.yaml) turning each fix into
//! odometry/gps, and the EKF (config/ekf.yaml) fusing it as `odom0` beside the IMU, through the
//! same conversions as the nodes.
use crate::{imu_from_msg, pose_from_msg, twist_from_msg};
use nalgebra::Isometry3;
use snow_common::geodesy::Geodetic;
use snow_ekf::navsat::{NavSat, NavSatConfig};
use snow_ekf::{EkfConfig, Fuser, Rejection, SensorKind};
use snow_msgs::msg::{geometry_msgs, sensor_msgs};

pub struct Localiser {
    pub fuser: Fuser,
    pub navsat: NavSat,
    /// The EKF's input that odometry/gps feeds (the first odometry input).
    gps_odom: usize,
    imu: usize,
}

impl Localiser {
    /// The EKF and navsat_transform configured as given (the EKF with an odometry input for
    /// odometry/gps and an IMU input).
    pub fn new(ekf: EkfConfig, navsat: NavSatConfig) -> Localiser {
        let fuser = Fuser::new(ekf);
        let gps_odom = fuser.sensor_id(SensorKind::Odom, 0).expect("an odom0 input for odometry/gps");
        let imu = fuser.sensor_id(SensorKind::Imu, 0).expect("an imu0 input");
        Localiser { fuser, navsat: NavSat::new(navsat), gps_odom, imu }
    }

    /// The UAV's (config/ekf.yaml, config/navsat.yaml), the world origin at `datum`.
    pub fn uav(datum: &Geodetic) -> Localiser {
        let mut n = NavSatConfig::uav();
        n.datum = vec![datum.lat_deg, datum.lon_deg, 0.0, datum.alt_m];
        Localiser::new(EkfConfig::uav(), n)
    }

    /// An IMU message, to navsat_transform and the EKF (in base_link: the UAV's IMU mounting is
    /// the identity).
    pub fn on_imu(&mut self, m: &sensor_msgs::Imu) -> Result<(), Rejection> {
        if snow_msgs::valid::imu(m).is_ok() && m.orientation_covariance[0] != -1.0 {
            let q = &m.orientation;
            self.navsat.on_imu(nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q.w, q.x, q.y, q.z)));
        }
        self.fuser.push_imu_from(self.imu, imu_from_msg(m), &nalgebra::UnitQuaternion::identity())
    }

    /// The estimate at `t` (s) as ekf_node would publish it: None until `publish_once_measured`
    /// is met (config/ekf.yaml: the position measured), as before the filter has started.
    /// (`Fuser::estimate_at` gives the IMU-only estimate from the first message on.)
    pub fn estimate_at(&self, t: f64) -> Option<snow_ekf::Estimate> {
        if !self.fuser.publishable() {
            return None;
        }
        self.fuser.estimate_at(t)
    }

    /// A fix: through navsat_transform into the world frame, then to the EKF as odometry/gps.
    /// Ok(false) while navsat_transform has no transform yet.
    pub fn on_fix(&mut self, m: &sensor_msgs::NavSatFix) -> Result<bool, String> {
        snow_msgs::valid::fix(m)?;
        let t = m.header.stamp.seconds();
        if let Some(e) = self.estimate_at(t) {
            self.navsat.on_odometry(Isometry3::from_parts(e.position.into(), e.orientation));
        }
        let g = Geodetic { lat_deg: m.latitude, lon_deg: m.longitude, alt_m: m.altitude };
        let Some(w) = self.navsat.on_fix(t, &g, &m.position_covariance)? else { return Ok(false) };
        let mut pose = geometry_msgs::PoseWithCovariance::default();
        pose.pose.position = geometry_msgs::Point { x: w.position.x, y: w.position.y, z: w.position.z };
        pose.pose.orientation.w = 1.0;
        for i in 0..3 {
            for j in 0..3 {
                pose.covariance[i * 6 + j] = w.covariance[i * 3 + j];
            }
        }
        let id = Isometry3::identity();
        self.fuser
            .push_odom_from(self.gps_odom, pose_from_msg(&pose, t), twist_from_msg(&Default::default(), t), &id, &id)
            .map(|_| true)
            .map_err(|e| e.to_string())
    }
}

impl std::ops::Deref for Localiser {
    type Target = Fuser;
    fn deref(&self) -> &Fuser {
        &self.fuser
    }
}

impl std::ops::DerefMut for Localiser {
    fn deref_mut(&mut self) -> &mut Fuser {
        &mut self.fuser
    }
}
