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
}
