//! What any causal IMU + GPS filter can reach: the steady-state position error of the optimal
//! (Kalman) filter for one axis, with the true noise model and perfect attitude, by iterating the
//! discrete Riccati recursion. State: position, velocity, accelerometer bias; the accelerometer
//! drives the prediction (white noise plus a bias random walk) and GPS measures position with
//! white noise. GPS's slowly drifting bias is not observable from these sensors and adds its own
//! variance on top (`with_gps_bias`).
use nalgebra::{Matrix3, RowVector3, Vector3};

#[derive(Clone, Copy, Debug)]
pub struct AxisNoise {
    /// Accelerometer white noise per sample (m/s^2) and its rate (Hz).
    pub accel_noise: f64,
    pub imu_rate_hz: f64,
    /// Accelerometer bias random walk (m/s^2 per sqrt(s)).
    pub accel_bias_walk: f64,
    /// GPS white noise (m) and rate (Hz).
    pub gps_sigma: f64,
    pub gps_rate_hz: f64,
}

/// RMS over time of the optimal filter's position standard deviation in steady state (m),
/// GPS white noise only (the GPS bias left out).
pub fn steady_state_position_sigma(n: &AxisNoise) -> f64 {
    let dt = 1.0 / n.imu_rate_hz;
    let f = Matrix3::new(1.0, dt, -0.5 * dt * dt, 0.0, 1.0, -dt, 0.0, 0.0, 1.0);
    let g = Vector3::new(0.5 * dt * dt, dt, 0.0);
    let mut q = g * g.transpose() * n.accel_noise.powi(2);
    q[(2, 2)] = n.accel_bias_walk.powi(2) * dt;
    let h = RowVector3::new(1.0, 0.0, 0.0);
    let r = n.gps_sigma.powi(2);
    let every = (n.imu_rate_hz / n.gps_rate_hz).round().max(1.0) as usize;
    let mut p = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 0.01));
    // converge (time constants of tens of seconds), then average one GPS period
    let settle = (600.0 * n.imu_rate_hz) as usize / every * every;
    let mut acc = 0.0;
    for k in 0..settle + every {
        p = f * p * f.transpose() + q;
        if k % every == 0 {
            let s = (h * p * h.transpose())[(0, 0)] + r;
            let kg = p * h.transpose() / s;
            p = (Matrix3::identity() - kg * h) * p;
        }
        if k >= settle {
            acc += p[(0, 0)];
        }
    }
    (acc / every as f64).sqrt()
}

/// The bound with the GPS bias's standard deviation added in quadrature.
pub fn with_gps_bias(sigma: f64, gps_bias_sigma: f64) -> f64 {
    sigma.hypot(gps_bias_sigma)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_continuous_double_integrator_formula() {
        // Without bias walk and with fast sampling, the steady-state position variance of a
        // double integrator driven by white acceleration (PSD qa) measured with white position
        // noise (PSD rp) is sqrt(2) * qa^(1/4) * rp^(3/4).
        let n = AxisNoise { accel_noise: 0.03, imu_rate_hz: 1000.0, accel_bias_walk: 0.0, gps_sigma: 0.3, gps_rate_hz: 1000.0 };
        let qa = n.accel_noise.powi(2) / n.imu_rate_hz;
        let rp = n.gps_sigma.powi(2) / n.gps_rate_hz;
        let expect = (2f64.sqrt() * qa.powf(0.25) * rp.powf(0.75)).sqrt();
        let got = steady_state_position_sigma(&n);
        assert!((got / expect - 1.0).abs() < 0.03, "{got} vs {expect}");
    }

    #[test]
    fn more_noise_never_helps() {
        let base = AxisNoise { accel_noise: 0.03, imu_rate_hz: 100.0, accel_bias_walk: 0.0005, gps_sigma: 0.3, gps_rate_hz: 5.0 };
        let s0 = steady_state_position_sigma(&base);
        assert!(s0 < base.gps_sigma);
        for worse in [
            AxisNoise { accel_noise: 0.06, ..base },
            AxisNoise { accel_bias_walk: 0.005, ..base },
            AxisNoise { gps_sigma: 0.5, ..base },
            AxisNoise { gps_rate_hz: 1.0, ..base },
        ] {
            assert!(steady_state_position_sigma(&worse) > s0);
        }
        assert!((with_gps_bias(0.3, 0.4) - 0.5).abs() < 1e-12);
    }
}
