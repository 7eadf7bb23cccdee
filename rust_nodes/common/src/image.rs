//! Plain image buffers (row-major, tightly packed) shared by the simulator, the nodes and the
//! CLI, with PNG output. Conversions to and from sensor_msgs/Image live in `snow_msgs`.
use anyhow::{Context, Result};
use std::path::Path;

#[derive(Clone, Debug, PartialEq)]
pub struct RgbImage {
    pub width: u32,
    pub height: u32,
    /// r, g, b per pixel
    pub data: Vec<u8>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct MonoImage {
    pub width: u32,
    pub height: u32,
    pub data: Vec<u8>,
}

/// Metric depth along the optical axis; 0 or NaN means no return.
#[derive(Clone, Debug, PartialEq)]
pub struct DepthImage {
    pub width: u32,
    pub height: u32,
    pub data: Vec<f32>,
}

impl RgbImage {
    pub fn new(width: u32, height: u32) -> Self {
        RgbImage { width, height, data: vec![0; (width * height * 3) as usize] }
    }
    /// ITU-R 601 luma, as OpenCV's cvtColor RGB2GRAY.
    pub fn to_grey(&self) -> MonoImage {
        let data = self
            .data
            .chunks_exact(3)
            .map(|p| ((299 * p[0] as u32 + 587 * p[1] as u32 + 114 * p[2] as u32 + 500) / 1000) as u8)
            .collect();
        MonoImage { width: self.width, height: self.height, data }
    }
    pub fn save_png(&self, path: &Path) -> Result<()> {
        write_png(path, self.width, self.height, png::ColorType::Rgb, &self.data)
    }
    /// Set pixel (x, y) to `c`; nothing outside the image.
    pub fn put(&mut self, x: i64, y: i64, c: [u8; 3]) {
        if x >= 0 && y >= 0 && x < self.width as i64 && y < self.height as i64 {
            let k = ((y * self.width as i64 + x) * 3) as usize;
            self.data[k..k + 3].copy_from_slice(&c);
        }
    }
    /// A straight line from pixel position `a` to `b` (at most 400 steps), clipped to the image.
    pub fn line(&mut self, a: (f64, f64), b: (f64, f64), c: [u8; 3]) {
        let n = ((b.0 - a.0).hypot(b.1 - a.1).ceil() as usize).clamp(1, 400);
        for i in 0..=n {
            let f = i as f64 / n as f64;
            self.put((a.0 + f * (b.0 - a.0)) as i64, (a.1 + f * (b.1 - a.1)) as i64, c);
        }
    }
    /// The outline of the pixels [x0, x1] x [y0, y1], clipped to the image.
    pub fn rect(&mut self, x0: i64, y0: i64, x1: i64, y1: i64, c: [u8; 3]) {
        for x in x0..=x1 {
            self.put(x, y0, c);
            self.put(x, y1, c);
        }
        for y in y0..=y1 {
            self.put(x0, y, c);
            self.put(x1, y, c);
        }
    }
    /// The pixels [x0, x0 + w) x [y0, y0 + h) (black where outside the image).
    pub fn crop(&self, x0: i64, y0: i64, w: u32, h: u32) -> RgbImage {
        let mut out = RgbImage::new(w, h);
        for y in 0..h as i64 {
            for x in 0..w as i64 {
                let (sx, sy) = (x0 + x, y0 + y);
                if sx >= 0 && sy >= 0 && sx < self.width as i64 && sy < self.height as i64 {
                    let s = ((sy * self.width as i64 + sx) * 3) as usize;
                    let d = ((y * w as i64 + x) * 3) as usize;
                    out.data[d..d + 3].copy_from_slice(&self.data[s..s + 3]);
                }
            }
        }
        out
    }
    /// Each pixel repeated `k` x `k` times (nearest neighbour), for looking at small details.
    pub fn upscaled(&self, k: u32) -> RgbImage {
        let k = k.max(1);
        let mut out = RgbImage::new(self.width * k, self.height * k);
        for y in 0..out.height {
            for x in 0..out.width {
                let s = (((y / k) * self.width + x / k) * 3) as usize;
                let d = ((y * out.width + x) * 3) as usize;
                out.data[d..d + 3].copy_from_slice(&self.data[s..s + 3]);
            }
        }
        out
    }
}

impl MonoImage {
    pub fn new(width: u32, height: u32) -> Self {
        MonoImage { width, height, data: vec![0; (width * height) as usize] }
    }
    pub fn save_png(&self, path: &Path) -> Result<()> {
        write_png(path, self.width, self.height, png::ColorType::Grayscale, &self.data)
    }
}

impl DepthImage {
    pub fn new(width: u32, height: u32) -> Self {
        DepthImage { width, height, data: vec![0.0; (width * height) as usize] }
    }
    /// 16-bit PNG in millimetres (0 = no return), the usual depth-dataset convention.
    pub fn save_png_mm(&self, path: &Path) -> Result<()> {
        let mut bytes = Vec::with_capacity(self.data.len() * 2);
        for &d in &self.data {
            let mm = if d.is_finite() && d > 0.0 { (d * 1000.0).round().min(65535.0) as u16 } else { 0 };
            bytes.extend_from_slice(&mm.to_be_bytes());
        }
        let file = std::fs::File::create(path).with_context(|| format!("creating {}", path.display()))?;
        let mut enc = png::Encoder::new(std::io::BufWriter::new(file), self.width, self.height);
        enc.set_color(png::ColorType::Grayscale);
        enc.set_depth(png::BitDepth::Sixteen);
        enc.write_header()?.write_image_data(&bytes)?;
        Ok(())
    }
    /// False-colour rendering for people (near = warm, far = cool, no return = black).
    pub fn colorize(&self, near: f32, far: f32) -> RgbImage {
        let mut out = RgbImage::new(self.width, self.height);
        for (i, &d) in self.data.iter().enumerate() {
            if !(d.is_finite() && d > 0.0) {
                continue;
            }
            let t = ((d - near) / (far - near)).clamp(0.0, 1.0);
            let (r, g, b) = turbo(1.0 - t);
            out.data[3 * i..3 * i + 3].copy_from_slice(&[r, g, b]);
        }
        out
    }
}

/// A compact polynomial approximation of the Turbo colormap.
fn turbo(x: f32) -> (u8, u8, u8) {
    let x = x.clamp(0.0, 1.0) as f64;
    let r = 0.1357 + x * (4.5974 - x * (42.3277 - x * (130.5887 - x * (150.5666 - x * 58.1375))));
    let g = 0.0914 + x * (2.1856 + x * (4.8052 - x * (14.0195 - x * (4.2109 + x * 2.7747))));
    let b = 0.1067 + x * (12.5925 - x * (60.1097 - x * (109.0745 - x * (88.5066 - x * 26.8183))));
    let c = |v: f64| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    (c(r), c(g), c(b))
}

pub fn write_png(path: &Path, w: u32, h: u32, color: png::ColorType, data: &[u8]) -> Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).ok();
    }
    let file = std::fs::File::create(path).with_context(|| format!("creating {}", path.display()))?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w, h);
    enc.set_color(color);
    enc.set_depth(png::BitDepth::Eight);
    enc.write_header()?.write_image_data(data)?;
    Ok(())
}

/// Place images side by side (same height) into one RGB picture.
pub fn hstack(images: &[&RgbImage], gap: u32) -> RgbImage {
    let h = images.iter().map(|i| i.height).max().unwrap_or(0);
    let w: u32 = images.iter().map(|i| i.width).sum::<u32>() + gap * images.len().saturating_sub(1) as u32;
    let mut out = RgbImage::new(w, h);
    out.data.iter_mut().for_each(|b| *b = 255);
    let mut x0 = 0;
    for im in images {
        for y in 0..im.height {
            let src = &im.data[(y * im.width * 3) as usize..((y + 1) * im.width * 3) as usize];
            let o = ((y * w + x0) * 3) as usize;
            out.data[o..o + src.len()].copy_from_slice(src);
        }
        x0 += im.width + gap;
    }
    out
}

/// Place images one above the other (left-aligned) into one RGB picture.
pub fn vstack(images: &[&RgbImage], gap: u32) -> RgbImage {
    let w = images.iter().map(|i| i.width).max().unwrap_or(0);
    let h: u32 = images.iter().map(|i| i.height).sum::<u32>() + gap * images.len().saturating_sub(1) as u32;
    let mut out = RgbImage::new(w, h);
    out.data.iter_mut().for_each(|b| *b = 255);
    let mut y0 = 0;
    for im in images {
        for y in 0..im.height {
            let src = &im.data[(y * im.width * 3) as usize..((y + 1) * im.width * 3) as usize];
            let o = (((y0 + y) * w) * 3) as usize;
            out.data[o..o + src.len()].copy_from_slice(src);
        }
        y0 += im.height + gap;
    }
    out
}

impl From<&MonoImage> for RgbImage {
    fn from(m: &MonoImage) -> Self {
        RgbImage { width: m.width, height: m.height, data: m.data.iter().flat_map(|&v| [v, v, v]).collect() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drawing_crops_and_upscaling_stay_inside_the_image() {
        let mut img = RgbImage::new(8, 6);
        img.put(-1, 0, [9, 9, 9]);
        img.put(8, 5, [9, 9, 9]);
        assert!(img.data.iter().all(|&v| v == 0), "nothing drawn outside");
        img.line((0.5, 0.5), (7.5, 5.5), [255, 0, 0]);
        assert_eq!(&img.data[0..3], &[255, 0, 0]);
        assert_eq!(&img.data[(5 * 8 + 7) * 3..(5 * 8 + 7) * 3 + 3], &[255, 0, 0], "both ends");
        img.rect(-2, -2, 20, 20, [0, 255, 0]);
        let mut r = RgbImage::new(8, 6);
        r.rect(1, 1, 3, 2, [0, 0, 255]);
        let blue = r.data.chunks(3).filter(|p| p == &[0, 0, 255]).count();
        assert_eq!(blue, 6, "the outline of 3 x 2 pixels");
        let c = r.crop(-1, 0, 4, 3);
        assert_eq!((c.width, c.height), (4, 3));
        assert_eq!(&c.data[0..3], &[0, 0, 0], "outside: black");
        assert_eq!(&c.data[(4 + 2) * 3..(4 + 2) * 3 + 3], &[0, 0, 255], "pixel (1, 1) lands at (2, 1)");
        let u = r.upscaled(3);
        assert_eq!((u.width, u.height), (24, 18));
        assert_eq!(&u.data[(3 * 24 + 3) * 3..(3 * 24 + 3) * 3 + 3], &[0, 0, 255]);
        assert_eq!(&u.data[(5 * 24 + 5) * 3..(5 * 24 + 5) * 3 + 3], &[0, 0, 255]);
    }
}
