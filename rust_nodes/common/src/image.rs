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
