//! `snow_nav eval ekf`: simulated flights through the EKF, through the same message
//! conversions as ekf_node (sim -> sensor_msgs -> measurements), against ground truth.
use anyhow::Result;
use nalgebra::Vector3;
use serde_json::{json, Value};
use snow_common::geodesy::{EnuFrame, Geodetic};
use snow_ekf::EkfConfig;
use snow_ekf_node::uav::Localiser;
use snow_sim::scenario::{Output, ScenarioConfig, Sim};
use snow_sim_node::{to_ros, RosOut};

pub struct Flight {
    /// (t, estimate - truth) at the truth rate, after the warm-up.
    pub err: Vec<(f64, Vector3<f64>)>,
    pub gps_err: Vec<Vector3<f64>>,
    pub outage: Option<(f64, f64)>,
    pub rejected: u64,
}

/// The UAV's localisation as ekf.launch sets it up for a simulated scenario (navsat_transform
/// with the simulator's datum, the EKF with `cfg`).
pub fn fuser_for(sc: &ScenarioConfig, cfg: &EkfConfig) -> Localiser {
    let d = sc.gps.datum;
    let mut n = snow_ekf::navsat::NavSatConfig::uav();
    n.datum = vec![d.lat_deg, d.lon_deg, 0.0, d.alt_m];
    Localiser::new(cfg.clone(), n)
}

/// Give the localisation what its nodes would get of one simulator message (IMU, GPS); true if
/// it was one.
pub fn feed(loc: &mut Localiser, m: &RosOut) -> bool {
    match m {
        RosOut::Imu(msg) => {
            let _ = loc.on_imu(msg);
            true
        }
        RosOut::Fix(msg) => {
            let _ = loc.on_fix(msg);
            true
        }
        _ => false,
    }
}

pub fn fly(seed: u64, scenario: &str, duration: f64, warmup: f64, cfg: &EkfConfig) -> Result<Flight> {
    let sc = ScenarioConfig { duration_s: duration, ..ScenarioConfig::named(scenario).map_err(anyhow::Error::msg)? };
    let outage = sc.gps.outages.first().map(|&(s, d)| (s + sc.time_offset_s, d));
    let datum = sc.gps.datum;
    let mut sim = Sim::new(seed, sc).map_err(anyhow::Error::msg)?;
    sim.set_render(false);
    let mut fuser = fuser_for(&sim.cfg, cfg);
    let enu = EnuFrame::new(datum);
    let (mut err, mut gps_err) = (Vec::new(), Vec::new());
    while sim.time() < duration {
        let steps = sim.step();
        for s in &steps {
            for m in to_ros(&sim, s, false) {
                if let RosOut::Fix(msg) = &m {
                    let p = enu.to_enu(&Geodetic { lat_deg: msg.latitude, lon_deg: msg.longitude, alt_m: msg.altitude });
                    gps_err.push(p - sim.uav.state.p);
                }
                feed(&mut fuser, &m);
            }
        }
        fuser.process();
        for s in &steps {
            if let Output::Truth(t) = &s.out {
                if s.t - sim.cfg.time_offset_s >= warmup {
                    if let Some(e) = fuser.estimate_at(s.t) {
                        err.push((s.t, e.position - t.uav.p));
                    }
                }
            }
        }
    }
    Ok(Flight { err, gps_err, outage, rejected: fuser.stats.rejected })
}

/// Per-axis RMS position error of the optimal causal filter for the simulator's noise model
/// (snow_ekf::bound): what no IMU+GPS filter beats, GPS bias included.
pub fn optimal_bound(sc: &ScenarioConfig) -> Value {
    use snow_ekf::bound::{steady_state_position_sigma, with_gps_bias, AxisNoise};
    let axis = |gps_sigma: f64, bias: f64| {
        let n = AxisNoise {
            accel_noise: sc.imu.accel_noise,
            imu_rate_hz: sc.imu.rate_hz,
            accel_bias_walk: sc.imu.accel_bias_walk,
            gps_sigma,
            gps_rate_hz: sc.gps.rate_hz,
        };
        with_gps_bias(steady_state_position_sigma(&n), bias)
    };
    let h = axis(sc.gps.sigma_h, sc.gps.bias_sigma_h);
    json!({"x": h, "y": h, "z": axis(sc.gps.sigma_v, sc.gps.bias_sigma_v)})
}

fn rms(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x * x, n + 1));
    if n == 0 { f64::NAN } else { (s / n as f64).sqrt() }
}

pub fn eval(seeds: &[u64], duration: f64, warmup: f64, cfg: &EkfConfig, quiet: bool) -> Result<Value> {
    let pb = crate::progress(2 * seeds.len() as u64, "flying", quiet);
    let mut flights = Vec::new();
    let mut outages = Vec::new();
    for &s in seeds {
        flights.push(fly(s, "default", duration, warmup, cfg)?);
        pb.inc(1);
        outages.push(fly(s, "gps_outage", duration, warmup, cfg)?);
        pb.inc(1);
    }
    pb.finish_and_clear();
    let all: Vec<Vector3<f64>> = flights.iter().flat_map(|f| f.err.iter().map(|e| e.1)).collect();
    let gps: Vec<Vector3<f64>> = flights.iter().flat_map(|f| f.gps_err.iter().copied()).collect();
    let max_axis = |v: &[Vector3<f64>], i: usize| v.iter().map(|e| e[i].abs()).fold(0.0, f64::max);
    let rms_axis = |v: &[Vector3<f64>], i: usize| rms(v.iter().map(|e| e[i]));
    let horiz = |v: &[Vector3<f64>]| rms(v.iter().map(|e| e.x.hypot(e.y)));
    let mut out_max: f64 = 0.0;
    let mut out_growth: f64 = 0.0;
    for f in &outages {
        let (s, d) = f.outage.unwrap();
        let during: Vec<f64> = f.err.iter().filter(|(t, _)| *t >= s && *t < s + d).map(|(_, e)| e.norm()).collect();
        let at_start = f.err.iter().filter(|(t, _)| *t >= s).map(|(_, e)| e.norm()).next().unwrap_or(0.0);
        let m = during.iter().copied().fold(0.0, f64::max);
        out_max = out_max.max(m);
        out_growth = out_growth.max(m - at_start);
    }
    let bound = optimal_bound(&ScenarioConfig::default());
    Ok(json!({
        "optimal_rms_bound_m": bound,
        "max_abs_error_m": {"x": max_axis(&all, 0), "y": max_axis(&all, 1), "z": max_axis(&all, 2)},
        "rms_error_m": {"x": rms_axis(&all, 0), "y": rms_axis(&all, 1), "z": rms_axis(&all, 2)},
        "rms_horizontal_m": horiz(&all),
        "gps_max_abs_error_m": {"x": max_axis(&gps, 0), "y": max_axis(&gps, 1), "z": max_axis(&gps, 2)},
        "gps_rms_error_m": {"x": rms_axis(&gps, 0), "y": rms_axis(&gps, 1), "z": rms_axis(&gps, 2)},
        "gps_rms_horizontal_m": horiz(&gps),
        "outage_max_error_m": out_max,
        "outage_error_growth_m": out_growth,
        "rejected_measurements": flights.iter().map(|f| f.rejected).sum::<u64>(),
        "n_flights": flights.len(),
        "duration_s": duration,
        "warmup_s": warmup,
        "seeds": seeds,
    }))
}
