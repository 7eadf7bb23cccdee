//! The UGV's pose from a detection box and the depth image: the paper's Algorithm 1, and the
//! same with what the paper leaves open fixed.
//!
//! Algorithm 1 (`Method::Paper`): box centroid (u, v) and size (lx, ly); Z = depth at the
//! centroid; X = -(u - cx) Z / f, Y = (cy - v) Z / f; crop the depth ROI of the box, normalise it
//! to [0, 1] (min..max), mask 0 < p <= 0.5 (the near half: the vehicle above the snow), erode,
//! dilate, contours, the largest contour, orientation by PCA,
//! theta = atan2(eigenvector0.y, eigenvector0.x).
//!
//! Frames: the paper's (X, Y) point left and up; in REP-103's camera optical frame (x right,
//! y down, z forward) the same point is (-X, -Y, Z) = ((u - cx) Z / fx, (v - cy) Z / fy, Z),
//! which is what `ImagePose::point` holds.
//!
//! `Method::Robust` fixes, each tested below:
//! - depth hole (or a snowflake's false return) at the centroid: Z is the median depth of the
//!   vehicle's mask pixels, not one pixel;
//! - normalisation by the 2nd and 98th percentiles of the ROI's valid depths, so one flake
//!   return does not squash the vehicle into the "far" half;
//! - PCA over the mask's pixels (the filled blob, not its outline);
//! - a box touching the image edge: flagged, and the position taken from the visible mask's
//!   centroid rather than the clipped box's centre (which is biased inwards);
//! - the 180-degree ambiguity of PCA cannot be resolved from one frame: the track filter
//!   resolves it with the direction of motion (`filter`).
//!
//! `locate` then puts the result on the ground in odom: the ray through the point meets the
//! horizontal plane at the vehicle's mid-height above the ground around it (ground height from
//! the ROI's non-vehicle pixels), which removes the roof-versus-footprint parallax of an
//! oblique view; the major axis is carried onto the ground the same way to give a yaw (mod pi).
use nalgebra::{Isometry3, Point3, Vector3};
use opencv::core::{self as cv, Mat, Point, Size, Vector, CV_64F, CV_8UC1};
use opencv::imgproc;
use opencv::prelude::*;
use snow_common::frames::wrap_angle;
use snow_common::{DepthImage, PinholeCamera, RgbImage};

use crate::yolo::Detection;

#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Algorithm 1 as the paper gives it.
    Paper,
    /// With the fixes listed in the module documentation.
    Robust,
}

#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct PoseConfig {
    pub method: Method,
    /// Side of the square erosion/dilation kernel (px).
    pub kernel_px: i32,
    /// Height above the ground of the point the box centre sees (m): the middle of the UGV's
    /// body (0.15..1.0 m).
    pub target_height_m: f64,
    /// Fewer mask pixels than this: no orientation.
    pub min_mask_px: usize,
    /// Robust method with an RGB image: a pixel whose colour differs from the snow around the
    /// box (median of the ROI's margin) by more than this (sum over R, G, B of 0..255) is the
    /// vehicle too, whatever its depth says (depth noise is 0.1-0.25 m at 25-40 m, the vehicle
    /// 0.65-1.0 m high).
    pub colour_threshold: f64,
    /// Robust method: the UGV's taller end is its front (the simulator's UGV has its cabin
    /// there). The mean height along the major axis then gives the full heading, not only the
    /// axis; off (false) leaves the front to the track filter (direction of motion).
    pub front_is_higher: bool,
    /// The two ends' mean heights must differ by this much for a full heading (m).
    pub front_min_height_diff_m: f64,
    /// Robust method with an RGB image: mask pixels less than this high above the ground (m,
    /// from their depth) whose colour is snow's (`snow_chroma`) are snow or a shadow on it, not
    /// the vehicle, and are left out of the heading (a tree's shadow the UGV stood at the edge
    /// of joined its mask through the colour rule and turned the axis up to 85 deg). 0: off.
    pub ground_band_m: f64,
    /// A colour whose channels (0..255) differ by at most this (max - min) is snow-coloured:
    /// lit, or grey-blue in a shadow. The UGV's chassis is orange (about 160).
    pub snow_chroma: f64,
    /// Robust method with an RGB image: a snow-coloured mask pixel (`snow_chroma`) at least
    /// this fraction as bright as the lit snow round the box is snow, at any height (a drift
    /// rising beside the UGV), and is left out of the heading; the UGV's dark grey cabin is 0.4
    /// of the snow's luma in clear air and brighter in haze or overexposed (0.55 left out too
    /// much of it: the front was told in 74 of the held-out still frames, not 91), a shadow on
    /// snow 0.6-0.7 (left out by `ground_band_m`). 0: off.
    pub snow_luma_frac: f64,
    /// Robust method with an RGB image: a mask pixel whose green channel exceeds both red and
    /// blue by more than this (0..255) is foliage (the UGV has no green: an orange chassis, a
    /// dark grey cabin), and is left out of the heading (a tree's lower branches beside it).
    /// Negative: off.
    pub foliage_green_margin: f64,
    /// Robust method: mask pixels higher than this above the ground (m, from their depth) are
    /// not the vehicle (the simulator's UGV is 1.0 m high) but, say, the canopy of a tree it
    /// stands under the edge of, and are left out of the heading. 0: off.
    pub body_max_height_m: f64,
    /// Robust method: mask pixels farther than this outside the detector's box (px) are left
    /// out of the heading (the depth rule's near half takes in snow banks beside the box where
    /// the ground slopes). Negative: off.
    pub box_margin_px: f64,
}

impl Default for PoseConfig {
    fn default() -> Self {
        PoseConfig { method: Method::Robust, kernel_px: 3, target_height_m: 0.575, min_mask_px: 6, colour_threshold: 60.0, front_is_higher: true, front_min_height_diff_m: 0.08, ground_band_m: 0.3, snow_chroma: 40.0, snow_luma_frac: 0.8, foliage_green_margin: 10.0, body_max_height_m: 1.3, box_margin_px: 1.0 }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct ImagePose {
    /// Pixel the position is taken from (the box centre, or the visible mask's centroid for a
    /// box at the image edge in the robust method).
    pub u: f64,
    pub v: f64,
    /// Depth used (m, along the optical axis).
    pub z: f64,
    /// The point in the camera optical frame (REP-103).
    pub point: Point3<f64>,
    /// The paper's (X, Y): -(u - cx) Z / f, (cy - v) Z / f.
    pub paper_xy: (f64, f64),
    /// Unit major axis of the vehicle's mask in the image (pixels), and its angle
    /// atan2(e.y, e.x); None when the mask is too small.
    pub axis: Option<(f64, f64)>,
    pub theta_img: Option<f64>,
    /// Mask pixels of the largest contour's blob.
    pub mask_px: usize,
    /// Median depth of the ROI's pixels outside the mask (the ground around the vehicle).
    pub ground_depth: Option<f64>,
    pub touches_edge: bool,
    /// The mask's pixel centres (image coordinates) and their depths (NaN where none).
    pub mask_points: Vec<(f64, f64)>,
    pub mask_depths: Vec<f64>,
    /// Their colours (empty without an RGB image of the depth's size).
    pub mask_colours: Vec<[u8; 3]>,
    /// The detection box (x0, y0, x1, y1, pixels).
    pub bbox: [f64; 4],
    /// The lit snow's luma (0..255) round the box: the 90th percentile of the ROI's pixels
    /// outside it (robust method with an RGB image).
    pub snow_luma: Option<f64>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum PoseError {
    /// The box has no pixels inside the depth image.
    EmptyRoi,
    /// No valid depth where it is needed (the centroid for the paper's method, the ROI for the
    /// robust one).
    NoDepth,
    OpenCv(String),
}

impl std::fmt::Display for PoseError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PoseError::EmptyRoi => write!(f, "the box has no pixels inside the depth image"),
            PoseError::NoDepth => write!(f, "no valid depth for the box"),
            PoseError::OpenCv(e) => write!(f, "OpenCV: {e}"),
        }
    }
}

impl From<opencv::Error> for PoseError {
    fn from(e: opencv::Error) -> Self {
        PoseError::OpenCv(e.to_string())
    }
}

fn median(v: &mut [f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    Some(if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) })
}

/// ITU-R 601 luma of an RGB pixel (as `RgbImage::to_grey`).
fn luma(p: &[u8]) -> f64 {
    0.299 * p[0] as f64 + 0.587 * p[1] as f64 + 0.114 * p[2] as f64
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    let i = ((sorted.len() - 1) as f64 * p).round() as usize;
    sorted[i]
}

/// The vehicle's mask inside the ROI, after thresholding, erosion, dilation and keeping the
/// largest contour's blob; also returns each mask pixel's ROI coordinates.
/// The paper's test is 0 < p <= 0.5, which also drops the nearest pixels (p = 0); the robust
/// method keeps every valid depth with p <= 0.5 (`include_nearest`).
fn vehicle_mask(roi: &[f64], rw: usize, rh: usize, lo: f64, hi: f64, kernel: i32, include_nearest: bool, colour: Option<&[bool]>) -> Result<Vec<(usize, usize)>, PoseError> {
    let mut m = Mat::new_rows_cols_with_default(rh as i32, rw as i32, CV_8UC1, cv::Scalar::all(0.0))?;
    {
        let data = m.data_bytes_mut()?;
        let span = hi - lo;
        for (k, &d) in roi.iter().enumerate() {
            let valid = d.is_finite() && d > 0.0 && span > 0.0;
            let p = if valid { ((d - lo) / span).clamp(0.0, 1.0) } else { 0.0 };
            let near = if include_nearest { valid && p <= 0.5 } else { p > 0.0 && p <= 0.5 };
            let distinct = colour.is_some_and(|c| c[k]);
            data[k] = if near || distinct { 255 } else { 0 };
        }
    }
    let k = imgproc::get_structuring_element(imgproc::MORPH_RECT, Size::new(kernel, kernel), Point::new(-1, -1))?;
    let border = imgproc::morphology_default_border_value()?;
    let mut eroded = Mat::default();
    imgproc::erode(&m, &mut eroded, &k, Point::new(-1, -1), 1, cv::BORDER_CONSTANT, border)?;
    let mut opened = Mat::default();
    imgproc::dilate(&eroded, &mut opened, &k, Point::new(-1, -1), 1, cv::BORDER_CONSTANT, border)?;
    let mut contours: Vector<Vector<Point>> = Vector::new();
    imgproc::find_contours(&opened, &mut contours, imgproc::RETR_EXTERNAL, imgproc::CHAIN_APPROX_NONE, Point::new(0, 0))?;
    let mut best: Option<(f64, usize)> = None;
    for (i, c) in contours.iter().enumerate() {
        let a = imgproc::contour_area(&c, false)?;
        if best.is_none_or(|(ba, _)| a > ba) {
            best = Some((a, i));
        }
    }
    let Some((_, bi)) = best else { return Ok(Vec::new()) };
    // the blob of the largest contour: fill it, keep the opened mask's pixels inside it
    let mut fill = Mat::new_rows_cols_with_default(rh as i32, rw as i32, CV_8UC1, cv::Scalar::all(0.0))?;
    imgproc::draw_contours(&mut fill, &contours, bi as i32, cv::Scalar::all(255.0), imgproc::FILLED, imgproc::LINE_8, &cv::no_array(), i32::MAX, Point::new(0, 0))?;
    let (f, o) = (fill.data_bytes()?, opened.data_bytes()?);
    Ok((0..rw * rh).filter(|&k| f[k] != 0 && o[k] != 0).map(|k| (k % rw, k / rw)).collect())
}

/// Major axis by OpenCV's PCA over points (x, y): unit vector of eigenvector 0.
fn pca_axis(points: &[(f64, f64)]) -> Result<Option<(f64, f64)>, PoseError> {
    if points.len() < 2 {
        return Ok(None);
    }
    let mut data = Mat::new_rows_cols_with_default(points.len() as i32, 2, CV_64F, cv::Scalar::all(0.0))?;
    for (i, p) in points.iter().enumerate() {
        *data.at_2d_mut::<f64>(i as i32, 0)? = p.0;
        *data.at_2d_mut::<f64>(i as i32, 1)? = p.1;
    }
    let (mut mean, mut vecs, mut vals) = (Mat::default(), Mat::default(), Mat::default());
    cv::pca_compute2(&data, &mut mean, &mut vecs, &mut vals, 2)?;
    let (ex, ey) = (*vecs.at_2d::<f64>(0, 0)?, *vecs.at_2d::<f64>(0, 1)?);
    let l0 = *vals.at_2d::<f64>(0, 0)?;
    let l1 = if vals.rows() > 1 { *vals.at_2d::<f64>(1, 0)? } else { 0.0 };
    // a round blob has no axis
    if !(l0 > 0.0) || l1 / l0 > 0.9 {
        return Ok(None);
    }
    let n = ex.hypot(ey);
    Ok(Some((ex / n, ey / n)))
}

/// Algorithm 1 (or its robust version) on one box, from depth alone.
pub fn image_pose(depth: &DepthImage, cam: &PinholeCamera, det: &Detection, cfg: &PoseConfig) -> Result<ImagePose, PoseError> {
    image_pose_rgbd(depth, None, cam, det, cfg)
}

/// As `image_pose`; the robust method also uses the RGB image (same size as the depth) for the
/// vehicle's mask.
pub fn image_pose_rgbd(depth: &DepthImage, rgb: Option<&RgbImage>, cam: &PinholeCamera, det: &Detection, cfg: &PoseConfig) -> Result<ImagePose, PoseError> {
    let (w, h) = (depth.width as usize, depth.height as usize);
    let (u, v) = det.centre();
    let (lx, ly) = (det.x1 - det.x0, det.y1 - det.y0);
    // ROI [v - ly/2, v + ly/2) x [u - lx/2, u + lx/2), clamped to the image; the robust method
    // widens it by a margin so that ground is always in it (a box tight around an axis-aligned
    // vehicle has none, and normalisation then spreads the roof's noise over [0, 1])
    let margin = match cfg.method {
        Method::Paper => 0.0,
        Method::Robust => (0.25 * lx.max(ly)).max(2.0),
    };
    let x0 = (u - lx / 2.0 - margin).floor().max(0.0) as usize;
    let y0 = (v - ly / 2.0 - margin).floor().max(0.0) as usize;
    let x1 = ((u + lx / 2.0 + margin).ceil().max(0.0) as usize).min(w);
    let y1 = ((v + ly / 2.0 + margin).ceil().max(0.0) as usize).min(h);
    if x1 <= x0 || y1 <= y0 || !u.is_finite() || !v.is_finite() || det.x1 <= 0.0 || det.y1 <= 0.0 || det.x0 >= w as f64 || det.y0 >= h as f64 {
        return Err(PoseError::EmptyRoi);
    }
    let touches_edge = det.x0 <= 0.5 || det.y0 <= 0.5 || det.x1 >= w as f64 - 0.5 || det.y1 >= h as f64 - 0.5;
    let (rw, rh) = (x1 - x0, y1 - y0);
    let roi: Vec<f64> = (y0..y1).flat_map(|y| (x0..x1).map(move |x| (x, y))).map(|(x, y)| depth.data[y * w + x] as f64).collect();
    let mut valid: Vec<f64> = roi.iter().copied().filter(|d| d.is_finite() && *d > 0.0).collect();
    if valid.is_empty() {
        return Err(PoseError::NoDepth);
    }
    valid.sort_by(|a, b| a.total_cmp(b));
    let (lo, hi) = match cfg.method {
        Method::Paper => (valid[0], valid[valid.len() - 1]),
        Method::Robust => (percentile(&valid, 0.02), percentile(&valid, 0.98)),
    };
    // the lit snow's brightness round the box (the ring's 90th percentile luma)
    let mut snow_luma = None;
    // an RGB image of the depth's size, or none
    let rgb = rgb.filter(|img| img.width == depth.width && img.height == depth.height && img.data.len() == w * h * 3);
    let colour = match (cfg.method, rgb) {
        (Method::Robust, Some(img)) => {
            let px = |x: usize, y: usize| &img.data[(y * w + x) * 3..(y * w + x) * 3 + 3];
            let inside = |x: usize, y: usize| (x as f64 + 0.5) >= det.x0 && (x as f64 + 0.5) < det.x1 && (y as f64 + 0.5) >= det.y0 && (y as f64 + 0.5) < det.y1;
            let ring: Vec<(usize, usize)> = (y0..y1).flat_map(|y| (x0..x1).map(move |x| (x, y))).filter(|&(x, y)| !inside(x, y)).collect();
            if ring.len() >= 8 {
                let bg: Vec<f64> = (0..3).map(|c| median(&mut ring.iter().map(|&(x, y)| px(x, y)[c] as f64).collect::<Vec<_>>()).unwrap_or(0.0)).collect();
                let mut lumas: Vec<f64> = ring.iter().map(|&(x, y)| luma(px(x, y))).collect();
                lumas.sort_by(|a, b| a.total_cmp(b));
                snow_luma = Some(percentile(&lumas, 0.9));
                Some((y0..y1).flat_map(|y| (x0..x1).map(move |x| (x, y))).map(|(x, y)| {
                    let p = px(x, y);
                    inside(x, y) && (0..3).map(|c| (p[c] as f64 - bg[c]).abs()).sum::<f64>() > cfg.colour_threshold
                }).collect::<Vec<bool>>())
            } else {
                None
            }
        }
        _ => None,
    };
    let mask = vehicle_mask(&roi, rw, rh, lo, hi, cfg.kernel_px, cfg.method == Method::Robust, colour.as_deref())?;
    let mut in_mask = vec![false; rw * rh];
    for &(x, y) in &mask {
        in_mask[y * rw + x] = true;
    }
    let mut ground: Vec<f64> = roi.iter().enumerate().filter(|(k, d)| !in_mask[*k] && d.is_finite() && **d > 0.0).map(|(_, d)| *d).collect();
    let ground_depth = median(&mut ground);
    let pts: Vec<(f64, f64)> = mask.iter().map(|&(x, y)| (x as f64 + 0.5, y as f64 + 0.5)).collect();
    let axis = if mask.len() >= cfg.min_mask_px {
        match cfg.method {
            Method::Paper => {
                // PCA over the largest contour's points, as the paper
                let outline = outline_points(&mask, rw, rh);
                pca_axis(&outline)?
            }
            Method::Robust => pca_axis(&pts)?,
        }
    } else {
        None
    };
    let (pu, pv, z) = match cfg.method {
        Method::Paper => {
            let (iu, iv) = ((u.floor() as usize).min(w - 1), (v.floor() as usize).min(h - 1));
            let z = depth.data[iv * w + iu] as f64;
            if !(z.is_finite() && z > 0.0) {
                return Err(PoseError::NoDepth);
            }
            (u, v, z)
        }
        Method::Robust => {
            let mut md: Vec<f64> = mask.iter().map(|&(x, y)| roi[y * rw + x]).filter(|d| d.is_finite() && *d > 0.0).collect();
            let z = median(&mut md).or_else(|| median(&mut valid.clone())).ok_or(PoseError::NoDepth)?;
            if touches_edge && !pts.is_empty() {
                let n = pts.len() as f64;
                let (su, sv) = pts.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0, a.1 + p.1));
                (x0 as f64 + su / n, y0 as f64 + sv / n, z)
            } else {
                (u, v, z)
            }
        }
    };
    let point = cam.back_project(pu, pv, z);
    let f = cam.fx;
    Ok(ImagePose {
        u: pu,
        v: pv,
        z,
        point,
        paper_xy: (-(pu - cam.cx) * z / f, (cam.cy - pv) * z / f),
        axis,
        theta_img: axis.map(|(ex, ey)| ey.atan2(ex)),
        mask_px: mask.len(),
        ground_depth,
        touches_edge,
        mask_points: pts.iter().map(|p| (x0 as f64 + p.0, y0 as f64 + p.1)).collect(),
        mask_depths: mask.iter().map(|&(x, y)| roi[y * rw + x]).collect(),
        bbox: [det.x0, det.y0, det.x1, det.y1],
        snow_luma,
        mask_colours: match rgb {
            Some(img) => mask
                .iter()
                .map(|&(x, y)| {
                    let k = ((y0 + y) * w + x0 + x) * 3;
                    [img.data[k], img.data[k + 1], img.data[k + 2]]
                })
                .collect(),
            _ => Vec::new(),
        },
    })
}

/// The blob's outline pixels (mask pixels with a 4-neighbour outside it).
fn outline_points(mask: &[(usize, usize)], rw: usize, rh: usize) -> Vec<(f64, f64)> {
    let mut grid = vec![false; rw * rh];
    for &(x, y) in mask {
        grid[y * rw + x] = true;
    }
    let at = |x: isize, y: isize| x >= 0 && y >= 0 && (x as usize) < rw && (y as usize) < rh && grid[y as usize * rw + x as usize];
    mask.iter()
        .filter(|&&(x, y)| {
            let (x, y) = (x as isize, y as isize);
            !(at(x - 1, y) && at(x + 1, y) && at(x, y - 1) && at(x, y + 1))
        })
        .map(|&(x, y)| (x as f64 + 0.5, y as f64 + 0.5))
        .collect()
}

/// The UGV on the ground in odom.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GroundPose {
    /// Footprint centre (x, y) and ground height z in odom.
    pub position: Vector3<f64>,
    /// Heading of the major axis, only defined modulo pi (in (-pi/2, pi/2]).
    pub yaw_mod_pi: Option<f64>,
    /// The full heading, where the front could be told from the back (`front_is_higher`).
    pub yaw: Option<f64>,
}

fn ray_to_height(o: &Vector3<f64>, d: &Vector3<f64>, height: f64) -> Option<Vector3<f64>> {
    if d.z.abs() < 1e-6 {
        return None;
    }
    let t = (height - o.z) / d.z;
    (t > 0.0).then(|| o + d * t)
}

/// Per mask pixel of `ip`, whether the robust heading leaves it out as not the vehicle (the
/// ground under the UGV at `ground_z` in odom): outside the box (`box_margin_px`), foliage
/// (`foliage_green_margin`), lit snow at any height (`snow_luma_frac`), snow-coloured at the
/// ground's height (`ground_band_m`: a shadow on it), above the body (`body_max_height_m`).
pub fn not_vehicle(ip: &ImagePose, cam: &PinholeCamera, odom_from_optical: &Isometry3<f64>, ground_z: f64, cfg: &PoseConfig) -> Vec<bool> {
    not_vehicle_at(ip, &mask_heights(ip, cam, odom_from_optical, ground_z), cfg)
}

/// `not_vehicle` with the mask pixels' heights (`mask_heights`) given.
fn not_vehicle_at(ip: &ImagePose, heights: &[f64], cfg: &PoseConfig) -> Vec<bool> {
    let colours = (ip.mask_colours.len() == ip.mask_points.len()).then_some(&ip.mask_colours);
    let [bx0, by0, bx1, by1] = ip.bbox;
    let margin = cfg.box_margin_px;
    let left_out = |k: usize, (u, v): (f64, f64)| {
        if margin >= 0.0 && (u < bx0 - margin || u > bx1 + margin || v < by0 - margin || v > by1 + margin) {
            return true;
        }
        let green = |c: &[u8; 3]| c[1] as f64 - (c[0].max(c[2]) as f64) > cfg.foliage_green_margin;
        if cfg.foliage_green_margin >= 0.0 && colours.is_some_and(|c| green(&c[k])) {
            return true;
        }
        let grey = colours.filter(|c| (c[k].iter().max().unwrap() - c[k].iter().min().unwrap()) as f64 <= cfg.snow_chroma).map(|c| luma(&c[k]));
        if cfg.snow_luma_frac > 0.0 && grey.zip(ip.snow_luma).is_some_and(|(l, snow)| l >= cfg.snow_luma_frac * snow) {
            return true;
        }
        // no depth: no height (NaN), neither above the body nor at the ground
        let h = heights[k];
        (cfg.body_max_height_m > 0.0 && h > cfg.body_max_height_m) || (cfg.ground_band_m > 0.0 && grey.is_some() && h < cfg.ground_band_m)
    };
    ip.mask_points.iter().enumerate().map(|(k, &p)| left_out(k, p)).collect()
}

/// Per mask pixel of `ip`, its height (m) above the ground at `ground_z` (odom), from its depth;
/// NaN where it has none.
pub fn mask_heights(ip: &ImagePose, cam: &PinholeCamera, odom_from_optical: &Isometry3<f64>, ground_z: f64) -> Vec<f64> {
    ip.mask_points
        .iter()
        .zip(&ip.mask_depths)
        .map(|(&(u, v), &d)| if d.is_finite() && d > 0.0 { (odom_from_optical * cam.back_project(u, v, d)).z - ground_z } else { f64::NAN })
        .collect()
}

/// Put an image pose on the ground: see the module documentation.
pub fn locate(ip: &ImagePose, cam: &PinholeCamera, odom_from_optical: &Isometry3<f64>, cfg: &PoseConfig) -> GroundPose {
    let o = odom_from_optical.translation.vector;
    let ray = |u: f64, v: f64| odom_from_optical.rotation * cam.ray(u, v);
    let p_obs = odom_from_optical * ip.point;
    // ground height: the ROI's ground depth along the centre ray, in odom
    let ground_z = ip.ground_depth.map(|gd| (odom_from_optical * cam.back_project(ip.u, ip.v, gd)).z);
    let (position, plane) = match (cfg.method, ground_z) {
        (Method::Robust, Some(gz)) => {
            let h = gz + cfg.target_height_m;
            match ray_to_height(&o, &ray(ip.u, ip.v), h) {
                Some(p) => (Vector3::new(p.x, p.y, gz), h),
                None => (Vector3::new(p_obs.x, p_obs.y, gz), h),
            }
        }
        // the paper: the point seen at the centroid is the vehicle's position
        _ => (p_obs.coords, p_obs.z),
    };
    let fold = |mut y: f64| {
        if y > std::f64::consts::FRAC_PI_2 {
            y -= std::f64::consts::PI;
        } else if y <= -std::f64::consts::FRAC_PI_2 {
            y += std::f64::consts::PI;
        }
        y
    };
    if cfg.method == Method::Robust && ip.mask_points.len() >= cfg.min_mask_px {
        // the mask's pixels on the plane (each with its depth), PCA there (metric, free of
        // perspective), those that are not the vehicle left out where enough is left
        let heights = mask_heights(ip, cam, odom_from_optical, position.z);
        let not_vehicle = not_vehicle_at(ip, &heights, cfg);
        // each pixel on the plane, with its height above the ground (NaN: no depth)
        let all: Vec<((Vector3<f64>, f64), bool)> = ip
            .mask_points
            .iter()
            .enumerate()
            .filter_map(|(k, &(u, v))| ray_to_height(&o, &ray(u, v), plane).map(|q| ((q, heights[k]), not_vehicle[k])))
            .collect();
        let body = all.iter().filter(|p| !p.1).count();
        let g: Vec<(Vector3<f64>, f64)> = all.iter().filter(|p| body < cfg.min_mask_px || !p.1).map(|p| p.0).collect();
        if g.len() >= cfg.min_mask_px {
            let n = g.len() as f64;
            let m = g.iter().fold(Vector3::zeros(), |a, p| a + p.0) / n;
            let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
            for (p, _) in &g {
                let (dx, dy) = (p.x - m.x, p.y - m.y);
                sxx += dx * dx;
                sxy += dx * dy;
                syy += dy * dy;
            }
            let tr = sxx + syy;
            let disc = ((sxx - syy).powi(2) + 4.0 * sxy * sxy).sqrt();
            let (l0, l1) = ((tr + disc) / 2.0, (tr - disc) / 2.0);
            let yaw = (l0 > 0.0 && l1 / l0 < 0.8).then(|| fold(0.5 * (2.0 * sxy).atan2(sxx - syy)));
            let full = yaw.filter(|_| cfg.front_is_higher).and_then(|y| {
                // heights of the mask's pixels above the ground (from their depth), split by the
                // side of the centre along the axis
                let (c, s) = (y.cos(), y.sin());
                let (mut hp, mut np, mut hn, mut nn) = (0.0, 0usize, 0.0, 0usize);
                for &(q, h) in &g {
                    if h.is_nan() {
                        continue;
                    }
                    if (q.x - m.x) * c + (q.y - m.y) * s > 0.0 {
                        hp += h;
                        np += 1;
                    } else {
                        hn += h;
                        nn += 1;
                    }
                }
                if np < 3 || nn < 3 {
                    return None;
                }
                let diff = hp / np as f64 - hn / nn as f64;
                (diff.abs() >= cfg.front_min_height_diff_m).then(|| if diff > 0.0 { y } else { wrap_angle(y + std::f64::consts::PI) })
            });
            return GroundPose { position, yaw_mod_pi: yaw, yaw: full };
        }
    }
    let yaw_mod_pi = ip.axis.and_then(|(ex, ey)| {
        let a = ray_to_height(&o, &ray(ip.u - 3.0 * ex, ip.v - 3.0 * ey), plane)?;
        let b = ray_to_height(&o, &ray(ip.u + 3.0 * ex, ip.v + 3.0 * ey), plane)?;
        Some(fold((b.y - a.y).atan2(b.x - a.x)))
    });
    GroundPose { position, yaw_mod_pi, yaw: None }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// A synthetic depth image: flat ground at `zg`, a 1.0 m high rotated box (the vehicle)
    /// 16 x 9 px centred at (cu, cv) with heading `theta` in the image.
    fn scene(cu: f64, cv_: f64, theta: f64, zg: f32) -> (DepthImage, Detection) {
        let (w, h) = (64u32, 48u32);
        let mut d = DepthImage::new(w, h);
        let (s, c) = theta.sin_cos();
        let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
        for y in 0..h {
            for x in 0..w {
                let (dx, dy) = (x as f64 + 0.5 - cu, y as f64 + 0.5 - cv_);
                let (a, b) = (c * dx + s * dy, -s * dx + c * dy);
                let on = a.abs() <= 8.0 && b.abs() <= 4.5;
                // sensor noise: +-0.05 m, deterministic
                let n = (((x * 7919 + y * 104_729) % 101) as f32 / 100.0 - 0.5) * 0.1;
                d.data[(y * w + x) as usize] = if on { zg - 1.0 } else { zg } + n;
                if on {
                    x0 = x0.min(x as f64);
                    y0 = y0.min(y as f64);
                    x1 = x1.max(x as f64 + 1.0);
                    y1 = y1.max(y as f64 + 1.0);
                }
            }
        }
        (d, Detection { x0, y0, x1, y1, score: 0.9, class: 0 })
    }

    fn cam() -> PinholeCamera {
        PinholeCamera { width: 64, height: 48, fx: 50.0, fy: 50.0, cx: 32.0, cy: 24.0, distortion: [0.0; 8] }
    }

    fn angle_mod_pi(a: f64, b: f64) -> f64 {
        let d = (a - b).rem_euclid(PI);
        d.min(PI - d)
    }

    #[test]
    fn algorithm1_back_projects_with_the_papers_signs_and_rep103() {
        let (d, det) = scene(40.0, 30.0, 0.3, 20.0);
        for method in [Method::Paper, Method::Robust] {
            let p = image_pose(&d, &cam(), &det, &PoseConfig { method, ..Default::default() }).unwrap();
            assert!((p.z - 19.0).abs() < 0.06, "{method:?}: the roof's depth {}", p.z);
            // right of and below the principal point: optical x > 0, y > 0; the paper's X < 0, Y < 0
            assert!(p.point.x > 0.0 && p.point.y > 0.0);
            assert!((p.paper_xy.0 + p.point.x).abs() < 1e-9 && (p.paper_xy.1 + p.point.y).abs() < 1e-9);
            assert!((p.point.x - (p.u - 32.0) * p.z / 50.0).abs() < 1e-9);
            // the paper's PCA over the outline is coarser than over the blob
            let tol = if method == Method::Paper { 0.1 } else { 0.05 };
            assert!(angle_mod_pi(p.theta_img.unwrap(), 0.3) < tol, "{method:?}: {:?}", p.theta_img);
            assert!(!p.touches_edge);
            assert!((p.ground_depth.unwrap() - 20.0).abs() < 0.06);
        }
    }

    #[test]
    fn orientation_over_all_headings() {
        for k in 0..12 {
            let th = -PI / 2.0 + k as f64 * PI / 12.0;
            let (d, det) = scene(32.0, 24.0, th, 25.0);
            let p = image_pose(&d, &cam(), &det, &PoseConfig::default()).unwrap();
            assert!(angle_mod_pi(p.theta_img.unwrap(), th) < 0.06, "heading {th}: {:?}", p.theta_img);
        }
    }

    #[test]
    fn a_depth_hole_at_the_centroid_breaks_the_paper_not_the_robust_method() {
        let (mut d, det) = scene(32.0, 24.0, 0.0, 20.0);
        let (u, v) = det.centre();
        for dy in -1..=1i32 {
            for dx in -1..=1i32 {
                d.data[((v as i32 + dy) * 64 + u as i32 + dx) as usize] = f32::NAN;
            }
        }
        let paper = image_pose(&d, &cam(), &det, &PoseConfig { method: Method::Paper, ..Default::default() });
        assert_eq!(paper.unwrap_err(), PoseError::NoDepth);
        let robust = image_pose(&d, &cam(), &det, &PoseConfig::default()).unwrap();
        assert!((robust.z - 19.0).abs() < 0.06, "{}", robust.z);
    }

    #[test]
    fn a_snowflake_return_in_the_roi_does_not_swallow_the_vehicle() {
        let (mut d, det) = scene(32.0, 24.0, 0.0, 20.0);
        // a flake 3 m from the camera on one pixel of the box's corner (outside the vehicle)
        d.data[(det.y0 as usize) * 64 + det.x0 as usize] = 3.0;
        let paper = image_pose(&d, &cam(), &det, &PoseConfig { method: Method::Paper, ..Default::default() }).unwrap();
        // min..max normalisation puts the whole vehicle (19 m) in the far half: no mask left
        assert_eq!(paper.mask_px, 0);
        assert!(paper.theta_img.is_none());
        let robust = image_pose(&d, &cam(), &det, &PoseConfig::default()).unwrap();
        assert!(robust.mask_px > 100 && robust.theta_img.is_some(), "{}", robust.mask_px);
    }

    #[test]
    fn a_box_at_the_image_edge_is_flagged_and_located_from_what_is_visible() {
        // the vehicle half outside the right edge
        let (d, det) = scene(62.0, 24.0, 0.0, 20.0);
        let p = image_pose(&d, &cam(), &det, &PoseConfig::default()).unwrap();
        assert!(p.touches_edge);
        // the visible part's centroid (x 54..64 -> 59) not the clipped box centre (54 + 64) / 2 = 59 here,
        // but with the vehicle's full extent the box centre would say 62; both are inside the visible part
        assert!(p.u > 54.0 && p.u < 64.0);
        let paper = image_pose(&d, &cam(), &det, &PoseConfig { method: Method::Paper, ..Default::default() }).unwrap();
        assert!(paper.touches_edge);
    }

    #[test]
    fn boxes_outside_or_without_depth_are_errors_not_panics() {
        let (d, _) = scene(32.0, 24.0, 0.0, 20.0);
        let out = Detection { x0: 70.0, y0: 50.0, x1: 80.0, y1: 60.0, score: 0.9, class: 0 };
        assert_eq!(image_pose(&d, &cam(), &out, &PoseConfig::default()).unwrap_err(), PoseError::EmptyRoi);
        let nan = Detection { x0: f64::NAN, ..out };
        assert!(image_pose(&d, &cam(), &nan, &PoseConfig::default()).is_err());
        let mut empty = DepthImage::new(64, 48);
        empty.data.iter_mut().for_each(|v| *v = f32::NAN);
        let inside = Detection { x0: 10.0, y0: 10.0, x1: 20.0, y1: 20.0, score: 0.9, class: 0 };
        assert_eq!(image_pose(&empty, &cam(), &inside, &PoseConfig::default()).unwrap_err(), PoseError::NoDepth);
    }

    /// The camera 20 m above flat ground (z = 0) looking straight down (image x east, image up
    /// north), and the pixel the point (x, y, z) is seen at.
    fn overhead() -> (Isometry3<f64>, impl Fn(f64, f64, f64) -> (f64, f64)) {
        let m = Isometry3::from_parts(nalgebra::Translation3::new(0.0, 0.0, 20.0), nalgebra::UnitQuaternion::from_euler_angles(PI, 0.0, 0.0));
        let inv = m.inverse();
        (m, move |x, y, z| cam().project(&(inv * Point3::new(x, y, z))).unwrap())
    }

    /// The RGB of `scene`'s depth: snow, the vehicle orange where it stands above the ground,
    /// and a shadow's grey-blue on the ground pixels `shade` picks.
    fn scene_rgb(d: &DepthImage, zg: f32, shade: impl Fn(u32, u32) -> bool) -> RgbImage {
        let mut img = RgbImage::new(d.width, d.height);
        for y in 0..d.height {
            for x in 0..d.width {
                let above = d.data[(y * d.width + x) as usize] < zg - 0.5;
                let c = if above { [230, 144, 69] } else if shade(x, y) { [136, 140, 146] } else { [205, 208, 212] };
                img.put(x as i64, y as i64, c);
            }
        }
        img
    }

    #[test]
    fn a_shadow_beside_the_vehicle_is_left_out_of_its_heading() {
        // a tree's shadow on the snow at the vehicle's side, inside its box: it differs from the
        // snow in colour, so the colour rule takes it into the mask; at the ground's height and
        // snow-coloured, it is left out of the heading
        let (m, px) = overhead();
        let (u, v) = px(2.0, 1.0, 0.575);
        let th = 0.5;
        let (d, det) = scene(u, v, th, 20.0);
        let (s, c) = th.sin_cos();
        let rgb = scene_rgb(&d, 20.0, |x, y| {
            let (dx, dy) = (x as f64 + 0.5 - u, y as f64 + 0.5 - v);
            // below the vehicle's long side in the image, within the box
            -s * dx + c * dy > 4.5 && (x as f64) < det.x1 && (y as f64) < det.y1
        });
        let truth = -th; // image y points south: the image angle 0.5 is heading -0.5 rad
        let with = PoseConfig::default();
        let without = PoseConfig { ground_band_m: 0.0, snow_luma_frac: 0.0, ..with };
        let ip = image_pose_rgbd(&d, Some(&rgb), &cam(), &det, &with).unwrap();
        assert_eq!(ip.mask_colours.len(), ip.mask_points.len());
        let shaded = ip.mask_colours.iter().filter(|c| **c == [136, 140, 146]).count();
        assert!(shaded >= 10, "the shadow is in the mask ({shaded} px): the case the rule is for");
        let err = |cfg: &PoseConfig| angle_mod_pi(locate(&ip, &cam(), &m, cfg).yaw_mod_pi.unwrap(), truth);
        assert!(err(&without) > 0.1, "without the rule the shadow turns the axis: {}", err(&without));
        assert!(err(&with) < 0.05, "with it: {}", err(&with));
        // the ground band does it: the shadow (0.67 of the snow's luma) is darker than what the
        // luma rule takes for snow
        assert!(err(&PoseConfig { snow_luma_frac: 0.0, ..with }) < 0.05);
        assert!(!(err(&PoseConfig { ground_band_m: 0.0, ..with }) < 0.1));
    }

    #[test]
    fn a_drift_rising_beside_the_vehicle_is_left_out_of_its_heading() {
        // snow 0.8 m deep in a corner of the box (a drift forming beside the UGV): nearer than
        // the ground, the depth rule takes it in; snow-coloured and as bright as the snow round
        // the box, it is left out of the heading
        let (m, px) = overhead();
        let (u, v) = px(2.0, 1.0, 0.575);
        let th = 0.5;
        let (mut d, det) = scene(u, v, th, 20.0);
        let rgb = scene_rgb(&d, 20.0, |_, _| false);
        for y in 0..d.height {
            for x in 0..d.width {
                let k = (y * d.width + x) as usize;
                if d.data[k] > 19.5 && (x as f64) >= det.x1 - 7.0 && (y as f64) < det.y0 + 6.0 {
                    d.data[k] = 19.2;
                }
            }
        }
        let with = PoseConfig::default();
        let ip = image_pose_rgbd(&d, Some(&rgb), &cam(), &det, &with).unwrap();
        let snow = ip.mask_colours.iter().filter(|c| **c == [205, 208, 212]).count();
        assert!(snow >= 10, "the drift is in the mask ({snow} px): the case the rule is for");
        let err = |cfg: &PoseConfig| angle_mod_pi(locate(&ip, &cam(), &m, cfg).yaw_mod_pi.unwrap_or(f64::NAN), -th);
        assert!(!(err(&PoseConfig { snow_luma_frac: 0.0, ..with }) < 0.1), "without the rule the drift turns the axis (or leaves none)");
        assert!(err(&with) < 0.05, "with it: {}", err(&with));
    }

    #[test]
    fn a_snow_bank_beside_the_box_is_left_out_of_the_heading() {
        // the ground rises 0.8 m right of the vehicle (a bank at the road's edge): the depth
        // rule's near half takes it in; outside the box grown by a pixel, it is left out
        let (m, px) = overhead();
        let (u, v) = px(2.0, 1.0, 0.575);
        let th = 0.0;
        let (mut d, det) = scene(u, v, th, 20.0);
        // beside the vehicle's front half, from its side to the ROI's edge and above the box
        for y in (det.y0 as u32 - 4)..((det.y0 + det.y1) as u32 / 2) {
            for x in (det.x1 as u32)..(det.x1 as u32 + 4) {
                d.data[(y * d.width + x) as usize] = 19.2;
            }
        }
        let rgb = scene_rgb(&d, 20.0, |_, _| false);
        let with = PoseConfig::default();
        let ip = image_pose_rgbd(&d, Some(&rgb), &cam(), &det, &with).unwrap();
        let outside = ip.mask_points.iter().filter(|p| p.0 > det.x1 + 1.0).count();
        assert!(outside >= 10, "the bank is in the mask ({outside} px): the case the rule is for");
        let err = |cfg: &PoseConfig| angle_mod_pi(locate(&ip, &cam(), &m, cfg).yaw_mod_pi.unwrap_or(f64::NAN), -th);
        assert!(!(err(&PoseConfig { box_margin_px: -1.0, ..with }) < 0.2), "without the rule the bank turns the axis (or leaves none)");
        // the bank's column within the pixel the box is grown by stays
        assert!(err(&with) < 0.07, "with it: {}", err(&with));
    }

    #[test]
    fn a_tree_canopy_over_the_vehicle_is_left_out_of_its_heading() {
        // the vehicle stands by a tree: its canopy, 3 m up and dark green, covers the ground at
        // a corner of the box (a rotated vehicle leaves the box's corners to the ground); nearer
        // than the vehicle and unlike the snow, both mask rules take it in; higher than any
        // part of the vehicle, and green, it is left out of the heading
        let (m, px) = overhead();
        let (u, v) = px(2.0, 1.0, 0.575);
        let th = 0.5;
        let (mut d, det) = scene(u, v, th, 20.0);
        let ground: Vec<bool> = d.data.iter().map(|&z| z > 19.5).collect();
        let canopy = |x: u32, y: u32| ground[(y * 64 + x) as usize] && (x as f64) < det.x0 + 8.0 && (y as f64) < det.y0 + 6.0 && (x as f64) >= det.x0 - 4.0 && (y as f64) >= det.y0 - 4.0;
        for y in 0..d.height {
            for x in 0..d.width {
                if canopy(x, y) {
                    d.data[(y * d.width + x) as usize] = 17.0;
                }
            }
        }
        let mut rgb = scene_rgb(&d, 20.0, |_, _| false);
        for y in 0..d.height {
            for x in 0..d.width {
                if canopy(x, y) {
                    rgb.put(x as i64, y as i64, [30, 60, 40]);
                }
            }
        }
        let with = PoseConfig::default();
        let ip = image_pose_rgbd(&d, Some(&rgb), &cam(), &det, &with).unwrap();
        let leaves = ip.mask_colours.iter().filter(|c| **c == [30, 60, 40]).count();
        assert!(leaves >= 10, "the canopy is in the mask ({leaves} px): the case the rule is for");
        let err = |cfg: &PoseConfig| angle_mod_pi(locate(&ip, &cam(), &m, cfg).yaw_mod_pi.unwrap_or(f64::NAN), -th);
        assert!(!(err(&PoseConfig { body_max_height_m: 0.0, box_margin_px: -1.0, foliage_green_margin: -1.0, ..with }) < 0.1), "without the rules the canopy turns the axis (or leaves none)");
        assert!(err(&with) < 0.05, "with them: {}", err(&with));
        // either alone: the canopy is higher than the body, and green
        assert!(err(&PoseConfig { foliage_green_margin: -1.0, ..with }) < 0.05);
        assert!(err(&PoseConfig { body_max_height_m: 0.0, box_margin_px: -1.0, ..with }) < 0.05);
        // low branches (1 m up) only by their green
        let low: Vec<f32> = d.data.iter().map(|&z| if z == 17.0 { 19.0 } else { z }).collect();
        let d_low = DepthImage { data: low, ..d.clone() };
        let ip = image_pose_rgbd(&d_low, Some(&rgb), &cam(), &det, &with).unwrap();
        let err = |cfg: &PoseConfig| angle_mod_pi(locate(&ip, &cam(), &m, cfg).yaw_mod_pi.unwrap_or(f64::NAN), -th);
        assert!(!(err(&PoseConfig { foliage_green_margin: -1.0, ..with }) < 0.08), "low branches turn the axis without the green rule");
        assert!(err(&with) < 0.05, "with it: {}", err(&with));
    }

    #[test]
    fn locate_removes_the_oblique_parallax_and_gives_the_heading() {
        // camera 20 m above flat ground at z = 0, looking straight down, optical x = east,
        // optical y = south (image up = north)
        let rot = nalgebra::UnitQuaternion::from_euler_angles(PI, 0.0, 0.0);
        let odom_from_optical = Isometry3::from_parts(nalgebra::Translation3::new(0.0, 0.0, 20.0), rot);
        let c = cam();
        // the vehicle's 3D box centre (0.575 m up) at (5, 3): project it to find its pixel
        let mid = odom_from_optical.inverse() * Point3::new(5.0, 3.0, 0.575);
        let (u, v) = c.project(&mid).unwrap();
        let (d, det) = scene(u, v, 0.0, 20.0);
        let ip = image_pose(&d, &c, &det, &PoseConfig::default()).unwrap();
        let g = locate(&ip, &c, &odom_from_optical, &PoseConfig::default());
        // one pixel is 0.4 m here: the box's pixel quantisation is the tolerance
        let err = (g.position.xy() - nalgebra::Vector2::new(5.0, 3.0)).norm();
        assert!(err < 0.15, "{:?}", g.position);
        assert!(g.position.z.abs() < 0.06);
        // image x axis is east: heading 0 (mod pi)
        assert!(angle_mod_pi(g.yaw_mod_pi.unwrap(), 0.0) < 0.06, "{:?}", g.yaw_mod_pi);
        // the paper's method takes the roof point: off by the parallax (roof at 1 m, not 0.575)
        let pp = PoseConfig { method: Method::Paper, ..Default::default() };
        let gp = locate(&image_pose(&d, &c, &det, &pp).unwrap(), &c, &odom_from_optical, &pp);
        assert!((gp.position.z - 1.0).abs() < 0.06);
        let err_paper = (gp.position.xy() - nalgebra::Vector2::new(5.0, 3.0)).norm();
        assert!(err_paper > err + 0.05, "paper {err_paper} vs {err}");
    }
}
