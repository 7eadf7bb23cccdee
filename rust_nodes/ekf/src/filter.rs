//! The filter proper: robot_localization's 15-state kinematic model, predicted with a
//! numerically differentiated Jacobian, corrected by any subset of the state with angle-wrapped
//! innovations, Mahalanobis gating and the Joseph-form covariance update.
use crate::idx::*;
use nalgebra::{DMatrix, DVector, Rotation3, SMatrix, SVector, Vector3};
use snow_common::frames::wrap_angle;

/// robot_localization's 15 states, then 3 accelerometer biases (body frame, m/s^2): the IMU
/// measures acceleration + bias. With `estimate_accel_bias: false` the biases keep zero
/// variance and the filter is the plain 15-state one.
pub const STATE: usize = 18;
pub const PUBLISHED: usize = 15;
pub const BAX: usize = 15;
pub type State = SVector<f64, STATE>;
pub type Cov = SMatrix<f64, STATE, STATE>;

#[derive(Clone, Debug)]
pub struct Ekf {
    pub x: State,
    pub p: Cov,
    /// Process noise per second.
    pub q: Cov,
    pub coriolis: bool,
    /// robot_localization's dynamic_process_noise_covariance: the pose block of the process
    /// noise scaled by the squared norm of the twist (vx vy vz vroll vpitch vyaw).
    pub dynamic_noise: bool,
    /// robot_localization's two_d_mode: `EkfConfig::TWO_D_ZERO` held at zero, their variance
    /// at `TWO_D_VARIANCE`, uncorrelated.
    pub two_d: bool,
}

/// The variance two_d_mode holds its zeroed variables at (robot_localization's 1e-9).
pub const TWO_D_VARIANCE: f64 = 1e-9;

#[derive(Clone, Debug, PartialEq)]
pub enum UpdateOutcome {
    Accepted,
    /// Innovation beyond the gate: its Mahalanobis distance (standard deviations).
    Gated(f64),
    /// The innovation covariance was not invertible or the numbers were not finite.
    Singular,
}

fn is_angle(i: usize) -> bool {
    (ROLL..=YAW).contains(&i)
}

/// robot_localization's transfer function over `dt`, plus (when `coriolis`) the transport
/// term of a body-frame velocity, dv/dt = a - w x v, which robot_localization leaves out and
/// which matters for a UAV that yaws while it moves and has no velocity sensor.
pub fn transition(x: &State, dt: f64, coriolis: bool) -> State {
    let (r, p, y) = (x[ROLL], x[PITCH], x[YAW]);
    let rot = Rotation3::from_euler_angles(r, p, y);
    let v = Vector3::new(x[VX], x[VY], x[VZ]);
    let a = Vector3::new(x[AX], x[AY], x[AZ]);
    let dp = rot * (v * dt + a * (0.5 * dt * dt));
    let (sr, cr) = r.sin_cos();
    let (cp, tp) = (p.cos(), p.tan());
    let cp = if cp.abs() < 1e-6 { 1e-6f64.copysign(cp) } else { cp };
    let (wr, wp, wy) = (x[VROLL], x[VPITCH], x[VYAW]);
    let mut n = *x; // biases: constant
    n[X] += dp.x;
    n[Y] += dp.y;
    n[Z] += dp.z;
    n[ROLL] = wrap_angle(r + dt * (wr + sr * tp * wp + cr * tp * wy));
    n[PITCH] = wrap_angle(p + dt * (cr * wp - sr * wy));
    n[YAW] = wrap_angle(y + dt * (sr / cp * wp + cr / cp * wy));
    let mut dv = a;
    if coriolis {
        dv -= Vector3::new(wr, wp, wy).cross(&v);
    }
    n[VX] += dv.x * dt;
    n[VY] += dv.y * dt;
    n[VZ] += dv.z * dt;
    n
}

impl Ekf {
    pub fn new(x0: State, p0_diag: &[f64; STATE], q_diag: &[f64; STATE]) -> Ekf {
        Ekf::with_matrices(x0, Cov::from_diagonal(&State::from_column_slice(p0_diag)), Cov::from_diagonal(&State::from_column_slice(q_diag)))
    }

    pub fn with_matrices(x0: State, p0: Cov, q: Cov) -> Ekf {
        Ekf { x: x0, p: p0, q, coriolis: true, dynamic_noise: false, two_d: false }
    }

    /// The process noise over `dt`.
    fn noise(&self, dt: f64) -> Cov {
        let mut q = self.q * dt;
        if self.dynamic_noise {
            let speed2 = self.x.fixed_rows::<6>(VX).norm_squared();
            q.fixed_view_mut::<6, 6>(0, 0).scale_mut(speed2);
        }
        q
    }

    /// two_d_mode: the out-of-plane variables at zero, certain and uncorrelated.
    pub fn force_two_d(&mut self) {
        if !self.two_d {
            return;
        }
        for i in crate::EkfConfig::TWO_D_ZERO {
            self.x[i] = 0.0;
            self.p.row_mut(i).fill(0.0);
            self.p.column_mut(i).fill(0.0);
            self.p[(i, i)] = TWO_D_VARIANCE;
        }
    }

    /// Jacobian of `transition` at the current state (central differences).
    pub fn jacobian(&self, dt: f64) -> Cov {
        let mut f = Cov::zeros();
        for j in 0..STATE {
            let h = 1e-6 * (1.0 + self.x[j].abs());
            let (mut a, mut b) = (self.x, self.x);
            a[j] += h;
            b[j] -= h;
            let (fa, fb) = (transition(&a, dt, self.coriolis), transition(&b, dt, self.coriolis));
            for i in 0..STATE {
                let mut d = fa[i] - fb[i];
                if is_angle(i) {
                    d = wrap_angle(d);
                }
                f[(i, j)] = d / (2.0 * h);
            }
        }
        f
    }

    pub fn predict(&mut self, dt: f64) {
        if !(dt > 0.0) {
            return;
        }
        let f = self.jacobian(dt);
        self.x = transition(&self.x, dt, self.coriolis);
        self.p = f * self.p * f.transpose() + self.noise(dt);
        self.symmetrize();
        self.force_two_d();
    }

    /// Predict over `dt` in sub-steps of at most 50 ms, so long gaps (a GPS-only stretch, an
    /// estimate asked for ahead of the data) keep the linearisation good.
    pub fn predict_over(&mut self, dt: f64) {
        if !(dt > 0.0) {
            return;
        }
        let steps = (dt / 0.05).ceil().max(1.0) as usize;
        for _ in 0..steps {
            self.predict(dt / steps as f64);
        }
    }

    fn symmetrize(&mut self) {
        self.p = (self.p + self.p.transpose()) * 0.5;
    }

    /// Fuse measurement `z` of the state variables `which` with covariance `r`; `gate` in
    /// standard deviations (infinite = no gating).
    pub fn update(&mut self, which: &[usize], z: &[f64], r: &DMatrix<f64>, gate: f64) -> UpdateOutcome {
        self.update_with(which, &[], z, r, gate)
    }

    /// As `update`, with extra terms: row k also measures `coef` times state `j` for each
    /// (k, j, coef) in `extra` (the accelerometer measures acceleration plus bias).
    pub fn update_with(&mut self, which: &[usize], extra: &[(usize, usize, f64)], z: &[f64], r: &DMatrix<f64>, gate: f64) -> UpdateOutcome {
        let m = which.len();
        if m == 0 {
            return UpdateOutcome::Accepted;
        }
        if z.iter().any(|v| !v.is_finite()) || r.iter().any(|v| !v.is_finite()) {
            return UpdateOutcome::Singular;
        }
        let mut h = DMatrix::<f64>::zeros(m, STATE);
        let mut y = DVector::<f64>::zeros(m);
        for (k, &i) in which.iter().enumerate() {
            h[(k, i)] = 1.0;
            y[k] = z[k] - self.x[i];
        }
        for &(k, j, c) in extra {
            h[(k, j)] += c;
            y[k] -= c * self.x[j];
        }
        for (k, &i) in which.iter().enumerate() {
            if is_angle(i) {
                y[k] = wrap_angle(y[k]);
            }
        }
        let p = DMatrix::from_column_slice(STATE, STATE, self.p.as_slice());
        let pht = &p * h.transpose();
        let s = &h * &pht + r;
        let Some(s_inv) = s.clone().cholesky().map(|c| c.inverse()) else {
            return UpdateOutcome::Singular;
        };
        let d2 = (y.transpose() * &s_inv * &y)[(0, 0)];
        if !d2.is_finite() {
            return UpdateOutcome::Singular;
        }
        if gate.is_finite() && d2.sqrt() > gate {
            return UpdateOutcome::Gated(d2.sqrt());
        }
        let k = &pht * &s_inv;
        let dx = &k * &y;
        for i in 0..STATE {
            self.x[i] += dx[i];
            if is_angle(i) {
                self.x[i] = wrap_angle(self.x[i]);
            }
        }
        // Joseph form: P = (I - K H) P (I - K H)^T + K R K^T
        let ikh = DMatrix::<f64>::identity(STATE, STATE) - &k * &h;
        let pn = &ikh * &p * ikh.transpose() + &k * r * k.transpose();
        self.p = Cov::from_column_slice(pn.as_slice());
        self.symmetrize();
        self.force_two_d();
        UpdateOutcome::Accepted
    }

    /// Smallest eigenvalue of P (for health checks and tests).
    pub fn min_eigenvalue(&self) -> f64 {
        self.p.symmetric_eigenvalues().min()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ekf() -> Ekf {
        Ekf::new(State::zeros(), &[1.0; STATE], &[0.01; STATE])
    }

    #[test]
    fn full_state_measurement_with_tiny_covariance_yields_that_state() {
        let mut f = ekf();
        let z: Vec<f64> = (0..STATE).map(|i| 0.1 * (i as f64 + 1.0) * if i % 2 == 0 { 1.0 } else { -1.0 }).collect();
        let which: Vec<usize> = (0..STATE).collect();
        let r = DMatrix::from_diagonal_element(STATE, STATE, 1e-12);
        assert_eq!(f.update(&which, &z, &r, f64::INFINITY), UpdateOutcome::Accepted);
        for i in 0..STATE {
            assert!((f.x[i] - z[i]).abs() < 1e-9, "state {i}: {} vs {}", f.x[i], z[i]);
        }
        assert!(f.p.diagonal().iter().all(|&v| v < 1e-9 && v >= 0.0));
    }

    #[test]
    fn angle_innovations_wrap() {
        let mut f = ekf();
        f.x[YAW] = 3.1;
        let r = DMatrix::from_diagonal_element(1, 1, 1e-9);
        f.update(&[YAW], &[-3.1], &r, f64::INFINITY);
        // the short way round: through pi, not back through zero
        assert!((f.x[YAW] - (-3.1)).abs() < 1e-6, "{}", f.x[YAW]);
        let mut g = ekf();
        g.x[YAW] = 3.1;
        let r = DMatrix::from_diagonal_element(1, 1, 1.0);
        g.p[(YAW, YAW)] = 1.0;
        g.update(&[YAW], &[-3.1], &r, f64::INFINITY);
        // halfway between 3.1 and -3.1 the short way is pi
        assert!((g.x[YAW].abs() - std::f64::consts::PI).abs() < 1e-3, "{}", g.x[YAW]);
    }

    #[test]
    fn gating_rejects_a_ten_sigma_outlier() {
        let mut f = ekf();
        f.p = Cov::identity() * 0.01;
        let r = DMatrix::from_diagonal_element(1, 1, 0.09);
        // S = 0.01 + 0.09 = 0.1, sigma 0.316: 10 sigma = 3.16 m
        let out = f.update(&[X], &[3.17], &r, 5.0);
        assert!(matches!(out, UpdateOutcome::Gated(d) if d > 9.9), "{out:?}");
        assert_eq!(f.x[X], 0.0, "state untouched");
        assert_eq!(f.update(&[X], &[0.5], &r, 5.0), UpdateOutcome::Accepted);
    }

    #[test]
    fn non_finite_measurements_do_not_touch_the_state() {
        let mut f = ekf();
        let before = f.clone();
        let r = DMatrix::from_diagonal_element(1, 1, 0.1);
        assert_eq!(f.update(&[X], &[f64::NAN], &r, 5.0), UpdateOutcome::Singular);
        let rn = DMatrix::from_diagonal_element(1, 1, f64::INFINITY);
        assert_eq!(f.update(&[X], &[1.0], &rn, 5.0), UpdateOutcome::Singular);
        assert_eq!(f.x, before.x);
        assert_eq!(f.p, before.p);
    }

    #[test]
    fn accelerometer_bias_is_learnt_from_position_fixes() {
        // at rest, the accelerometer reads a 0.05 m/s^2 bias on x; position fixes say no motion
        let mut q = [0.0; STATE];
        q[VX] = 1e-5;
        q[AX] = 4.0;
        q[BAX] = 1e-8;
        let mut p0 = [0.01; STATE];
        p0[BAX] = 0.01;
        let mut f = Ekf::new(State::zeros(), &p0, &q);
        let r_acc = DMatrix::from_diagonal_element(1, 1, 1e-3);
        let r_pos = DMatrix::from_diagonal_element(1, 1, 0.09);
        for k in 0..6000 {
            f.predict(0.01);
            f.update_with(&[AX], &[(0, BAX, 1.0)], &[0.05], &r_acc, f64::INFINITY);
            if k % 20 == 0 {
                f.update(&[X], &[0.0], &r_pos, f64::INFINITY);
            }
        }
        assert!((f.x[BAX] - 0.05).abs() < 0.005, "bias {}", f.x[BAX]);
        assert!(f.x[AX].abs() < 0.005 && f.x[X].abs() < 0.05);
    }

    #[test]
    fn constant_velocity_and_turn_prediction() {
        let mut f = ekf();
        f.x[VX] = 2.0;
        f.x[YAW] = std::f64::consts::FRAC_PI_2;
        for _ in 0..100 {
            f.predict(0.01);
        }
        // 2 m/s along body x, which points north (+y)
        assert!((f.x[Y] - 2.0).abs() < 1e-9 && f.x[X].abs() < 1e-9, "{} {}", f.x[X], f.x[Y]);
        let mut g = ekf();
        g.x[VYAW] = 0.5;
        for _ in 0..100 {
            g.predict(0.01);
        }
        assert!((g.x[YAW] - 0.5).abs() < 1e-9);
    }

    #[test]
    fn covariance_stays_symmetric_positive_definite_over_long_runs() {
        use rand::SeedableRng;
        use rand_distr::{Distribution, Normal};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let n = Normal::new(0.0, 1.0).unwrap();
        let mut q = [1e-6; STATE];
        q[..15].copy_from_slice(&crate::config::RL_PROCESS_NOISE);
        let mut f = Ekf::new(State::zeros(), &[1.0; STATE], &q);
        for k in 0..60_000 {
            f.predict(0.01);
            // IMU-like: orientation, rates, accelerations
            let which = [ROLL, PITCH, YAW, VROLL, VPITCH, VYAW, AX, AY, AZ];
            let z: Vec<f64> = which.iter().map(|_| 0.05 * n.sample(&mut rng)).collect();
            let r = DMatrix::from_diagonal(&DVector::from_vec(vec![2.5e-5, 2.5e-5, 1e-4, 4e-6, 4e-6, 4e-6, 1e-3, 1e-3, 1e-3]));
            // the accelerometer measures acceleration plus bias
            let extra = [(6, BAX, 1.0), (7, BAX + 1, 1.0), (8, BAX + 2, 1.0)];
            f.update_with(&which, &extra, &z, &r, f64::INFINITY);
            if k % 20 == 0 {
                let z: Vec<f64> = (0..3).map(|_| 0.3 * n.sample(&mut rng)).collect();
                let r = DMatrix::from_diagonal(&DVector::from_vec(vec![0.09, 0.09, 0.25]));
                f.update(&[X, Y, Z], &z, &r, 5.0);
            }
            if k % 5000 == 0 {
                assert!((f.p - f.p.transpose()).abs().max() < 1e-12);
                assert!(f.min_eigenvalue() > 0.0, "P lost positive definiteness at step {k}");
            }
        }
        assert!(f.min_eigenvalue() > 0.0);
        assert!(f.x.iter().all(|v| v.is_finite()));
    }
}
