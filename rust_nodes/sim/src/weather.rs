//! Weather and lighting: sun angle and shadows, exposure (overexposure saturates the snow),
//! falling snow in the image, whiteout (extinction toward white), and sensor noise levels.
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Weather {
    pub name: String,
    /// Sun elevation above the horizon and compass bearing (clockwise from north), degrees.
    pub sun_elevation_deg: f64,
    pub sun_azimuth_deg: f64,
    /// Direct sun and diffuse sky light (linear units; snow albedo ~0.9).
    pub sun: f64,
    pub sky: f64,
    /// Camera gain; above ~1.1 bright snow clips at 255.
    pub exposure: f64,
    /// Falling snow: flakes per frame per 1000 pixels.
    pub snowfall: f64,
    /// Extinction coefficient of blowing snow (1/m); 0.03 and up is a whiteout at 30 m.
    pub whiteout: f64,
    /// Pixel noise, standard deviation in 8-bit levels.
    pub pixel_noise: f64,
}

impl Default for Weather {
    fn default() -> Self {
        Weather::preset("clear").unwrap()
    }
}

pub const PRESETS: &[&str] = &["clear", "overcast", "low_sun", "overexposed", "snowfall", "heavy_snow", "whiteout"];

impl Weather {
    pub fn preset(name: &str) -> Option<Weather> {
        let base = Weather {
            name: name.to_string(),
            sun_elevation_deg: 40.0,
            sun_azimuth_deg: 160.0,
            sun: 0.80,
            sky: 0.32,
            exposure: 1.0,
            snowfall: 0.0,
            whiteout: 0.0,
            pixel_noise: 2.0,
        };
        Some(match name {
            "clear" => base,
            "overcast" => Weather { sun: 0.12, sky: 0.85, ..base },
            "low_sun" => Weather { sun_elevation_deg: 12.0, sun_azimuth_deg: 220.0, sun: 0.95, sky: 0.25, ..base },
            "overexposed" => Weather { exposure: 1.35, ..base },
            "snowfall" => Weather { snowfall: 2.0, sun: 0.45, sky: 0.55, whiteout: 0.004, pixel_noise: 3.0, ..base },
            "heavy_snow" => Weather { snowfall: 6.0, sun: 0.2, sky: 0.75, whiteout: 0.012, pixel_noise: 4.0, ..base },
            "whiteout" => Weather { snowfall: 3.0, sun: 0.05, sky: 0.95, whiteout: 0.035, pixel_noise: 4.0, ..base },
            _ => return None,
        })
    }

    /// Weather for one seed under a condition name: a preset as is, or "mixed" (the training
    /// distribution: random sun, exposure 0.9-1.3, light to moderate snowfall).
    pub fn for_condition(condition: &str, seed: u64) -> Result<Weather, String> {
        let mut rng = ChaCha8Rng::seed_from_u64(snow_common::seed::derive(seed, "weather"));
        if condition == "mixed" {
            let mut w = Weather::preset("clear").unwrap();
            w.name = "mixed".into();
            w.sun_elevation_deg = rng.gen_range(18.0..65.0);
            w.sun_azimuth_deg = rng.gen_range(0.0..360.0);
            let overcast = rng.gen_range(0.0..1.0);
            w.sun = 0.85 * (1.0 - overcast) + 0.1;
            w.sky = 0.3 + 0.5 * overcast;
            w.exposure = rng.gen_range(0.9..1.3);
            w.snowfall = if rng.gen_bool(0.5) { rng.gen_range(0.0..2.5) } else { 0.0 };
            w.whiteout = rng.gen_range(0.0..0.006);
            return Ok(w);
        }
        let mut w = Weather::preset(condition)
            .ok_or_else(|| format!("unknown weather '{condition}' (one of mixed, {})", PRESETS.join(", ")))?;
        // the sun's bearing varies by seed under every preset
        w.sun_azimuth_deg = (w.sun_azimuth_deg + rng.gen_range(-90.0..90.0)).rem_euclid(360.0);
        Ok(w)
    }

    /// Unit vector toward the sun (ENU).
    pub fn sun_dir(&self) -> [f64; 3] {
        let (el, az) = (self.sun_elevation_deg.to_radians(), self.sun_azimuth_deg.to_radians());
        [az.sin() * el.cos(), az.cos() * el.cos(), el.sin()]
    }
}
