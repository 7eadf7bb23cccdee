//! Binary segmentation metrics against a ground-truth mask (255 = positive).
use snow_common::MonoImage;

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Confusion {
    pub tp: u64,
    pub fp: u64,
    pub fn_: u64,
    pub tn: u64,
}

impl Confusion {
    pub fn of(pred: &MonoImage, truth: &MonoImage) -> Confusion {
        assert_eq!(pred.data.len(), truth.data.len(), "mask sizes differ");
        let mut c = Confusion::default();
        for (&p, &t) in pred.data.iter().zip(&truth.data) {
            match (p >= 128, t >= 128) {
                (true, true) => c.tp += 1,
                (true, false) => c.fp += 1,
                (false, true) => c.fn_ += 1,
                (false, false) => c.tn += 1,
            }
        }
        c
    }
    pub fn add(&mut self, o: &Confusion) {
        self.tp += o.tp;
        self.fp += o.fp;
        self.fn_ += o.fn_;
        self.tn += o.tn;
    }
    /// IoU of the positive class; 1 when both masks are empty.
    pub fn iou(&self) -> f64 {
        let d = self.tp + self.fp + self.fn_;
        if d == 0 { 1.0 } else { self.tp as f64 / d as f64 }
    }
    pub fn accuracy(&self) -> f64 {
        let n = self.tp + self.fp + self.fn_ + self.tn;
        if n == 0 { 1.0 } else { (self.tp + self.tn) as f64 / n as f64 }
    }
    pub fn f1(&self) -> f64 {
        let d = 2 * self.tp + self.fp + self.fn_;
        if d == 0 { 1.0 } else { 2.0 * self.tp as f64 / d as f64 }
    }
}

/// Boundary F1 (the BF score of Csurka et al., 2013): a boundary pixel of the prediction counts
/// as matched when a ground-truth boundary pixel lies within `tol_px` (Euclidean), and the other
/// way round; precision and recall are summed over images, then F1. A boundary pixel is a
/// positive pixel with a negative 4-neighbour (the image's edge is no boundary).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BoundaryCounts {
    pub pred: u64,
    pub pred_matched: u64,
    pub truth: u64,
    pub truth_matched: u64,
}

pub fn boundary(m: &MonoImage) -> Vec<bool> {
    let (w, h) = (m.width as usize, m.height as usize);
    let on = |x: usize, y: usize| m.data[y * w + x] >= 128;
    let mut b = vec![false; w * h];
    for y in 0..h {
        for x in 0..w {
            if on(x, y) {
                b[y * w + x] = (x > 0 && !on(x - 1, y)) || (x + 1 < w && !on(x + 1, y)) || (y > 0 && !on(x, y - 1)) || (y + 1 < h && !on(x, y + 1));
            }
        }
    }
    b
}

impl BoundaryCounts {
    pub fn of(pred: &MonoImage, truth: &MonoImage, tol_px: f64) -> BoundaryCounts {
        assert_eq!((pred.width, pred.height), (truth.width, truth.height), "mask sizes differ");
        let (w, h) = (pred.width as i64, pred.height as i64);
        let (bp, bt) = (boundary(pred), boundary(truth));
        let r = tol_px.floor() as i64;
        let offsets: Vec<(i64, i64)> = (-r..=r).flat_map(|dy| (-r..=r).map(move |dx| (dx, dy))).filter(|&(dx, dy)| ((dx * dx + dy * dy) as f64) <= tol_px * tol_px).collect();
        let near = |b: &[bool], x: i64, y: i64| {
            offsets.iter().any(|&(dx, dy)| {
                let (u, v) = (x + dx, y + dy);
                u >= 0 && v >= 0 && u < w && v < h && b[(v * w + u) as usize]
            })
        };
        let mut c = BoundaryCounts::default();
        for y in 0..h {
            for x in 0..w {
                let i = (y * w + x) as usize;
                if bp[i] {
                    c.pred += 1;
                    c.pred_matched += near(&bt, x, y) as u64;
                }
                if bt[i] {
                    c.truth += 1;
                    c.truth_matched += near(&bp, x, y) as u64;
                }
            }
        }
        c
    }
    pub fn add(&mut self, o: &BoundaryCounts) {
        self.pred += o.pred;
        self.pred_matched += o.pred_matched;
        self.truth += o.truth;
        self.truth_matched += o.truth_matched;
    }
    /// 1 when neither mask has a boundary.
    pub fn f1(&self) -> f64 {
        if self.pred == 0 && self.truth == 0 {
            return 1.0;
        }
        let p = if self.pred == 0 { 0.0 } else { self.pred_matched as f64 / self.pred as f64 };
        let r = if self.truth == 0 { 0.0 } else { self.truth_matched as f64 / self.truth as f64 };
        if p + r == 0.0 { 0.0 } else { 2.0 * p * r / (p + r) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn iou_accuracy_f1() {
        let t = MonoImage { width: 4, height: 1, data: vec![255, 255, 0, 0] };
        let p = MonoImage { width: 4, height: 1, data: vec![255, 0, 255, 0] };
        let c = Confusion::of(&p, &t);
        assert_eq!(c, Confusion { tp: 1, fp: 1, fn_: 1, tn: 1 });
        assert!((c.iou() - 1.0 / 3.0).abs() < 1e-12);
        assert!((c.accuracy() - 0.5).abs() < 1e-12);
        assert!((c.f1() - 0.5).abs() < 1e-12);
    }

    fn square(w: u32, h: u32, x0: u32, x1: u32, y0: u32, y1: u32) -> MonoImage {
        let data = (0..h).flat_map(|y| (0..w).map(move |x| if x >= x0 && x < x1 && y >= y0 && y < y1 { 255 } else { 0 })).collect();
        MonoImage { width: w, height: h, data }
    }

    #[test]
    fn boundary_f1_tolerates_small_shifts_only() {
        let t = square(40, 40, 10, 30, 10, 30);
        assert_eq!(BoundaryCounts::of(&t, &t, 2.0).f1(), 1.0);
        // 20x20 square: its boundary is the 76-pixel ring
        assert_eq!(BoundaryCounts::of(&t, &t, 2.0).pred, 76);
        let shifted = square(40, 40, 12, 32, 10, 30);
        assert_eq!(BoundaryCounts::of(&shifted, &t, 2.0).f1(), 1.0, "a 2 px shift is within tolerance");
        let far = square(40, 40, 15, 35, 10, 30);
        let f = BoundaryCounts::of(&far, &t, 2.0).f1();
        assert!(f > 0.3 && f < 0.8, "a 5 px shift matches only the horizontal edges: {f}");
        let empty = MonoImage { width: 40, height: 40, data: vec![0; 1600] };
        assert_eq!(BoundaryCounts::of(&empty, &t, 2.0).f1(), 0.0);
        assert_eq!(BoundaryCounts::of(&empty, &empty, 2.0).f1(), 1.0);
        // a mask touching the image edge has no boundary along that edge
        let full = square(40, 40, 0, 40, 0, 20);
        assert_eq!(BoundaryCounts::of(&full, &full, 1.0).pred, 40);
    }
}
