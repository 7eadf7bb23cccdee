//! Detection average precision as YOLOv5's val.py computes it (and COCO): per image, detections
//! sorted by score are matched greedily to unmatched ground truth at IoU >= t; AP is the area
//! under the precision envelope sampled at 101 recall points; mAP@0.5:0.95 averages AP over
//! t = 0.50, 0.55, ..., 0.95. One class here (the UGV), so mAP = AP.
use crate::yolo::{iou, Detection};

pub const IOU_THRESHOLDS: [f64; 10] = [0.5, 0.55, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85, 0.9, 0.95];

/// Everything needed to compute AP later: each detection's score and whether it matched at
/// each IoU threshold, plus the number of ground-truth boxes.
#[derive(Clone, Debug, Default)]
pub struct ApAccumulator {
    scored: Vec<(f64, [bool; 10])>,
    pub n_truth: usize,
}

impl ApAccumulator {
    /// Add one image: its detections and ground-truth boxes (score/class of truth ignored).
    pub fn add_image(&mut self, dets: &[Detection], truth: &[Detection]) {
        self.n_truth += truth.len();
        let mut order: Vec<&Detection> = dets.iter().collect();
        order.sort_by(|a, b| b.score.total_cmp(&a.score));
        let mut used = vec![[false; 10]; truth.len()];
        for d in order {
            let mut hit = [false; 10];
            for (ti, &t) in IOU_THRESHOLDS.iter().enumerate() {
                // best unmatched truth at this threshold
                let best = truth.iter().enumerate().filter(|(j, _)| !used[*j][ti]).map(|(j, g)| (j, iou(d, g))).filter(|&(_, v)| v >= t).max_by(|a, b| a.1.total_cmp(&b.1));
                if let Some((j, _)) = best {
                    used[j][ti] = true;
                    hit[ti] = true;
                }
            }
            self.scored.push((d.score, hit));
        }
    }

    /// AP at threshold index `ti` (101-point interpolation).
    pub fn ap(&self, ti: usize) -> f64 {
        if self.n_truth == 0 {
            return f64::NAN;
        }
        let mut s = self.scored.clone();
        s.sort_by(|a, b| b.0.total_cmp(&a.0));
        let (mut tp, mut fp) = (0.0, 0.0);
        let mut pr: Vec<(f64, f64)> = Vec::with_capacity(s.len());
        for (_, hit) in &s {
            if hit[ti] {
                tp += 1.0;
            } else {
                fp += 1.0;
            }
            pr.push((tp / self.n_truth as f64, tp / (tp + fp)));
        }
        // precision envelope: max precision at recall >= r
        let mut env = vec![0.0; pr.len()];
        let mut m: f64 = 0.0;
        for i in (0..pr.len()).rev() {
            m = m.max(pr[i].1);
            env[i] = m;
        }
        let mut sum = 0.0;
        for k in 0..=100 {
            let r = k as f64 / 100.0;
            let i = pr.partition_point(|p| p.0 < r);
            sum += if i < pr.len() { env[i] } else { 0.0 };
        }
        sum / 101.0
    }

    pub fn map50(&self) -> f64 {
        self.ap(0)
    }

    pub fn map50_95(&self) -> f64 {
        (0..10).map(|i| self.ap(i)).sum::<f64>() / 10.0
    }

    /// Precision and recall at score >= `conf` and IoU 0.5.
    pub fn precision_recall(&self, conf: f64) -> (f64, f64) {
        let kept: Vec<_> = self.scored.iter().filter(|s| s.0 >= conf).collect();
        let tp = kept.iter().filter(|s| s.1[0]).count() as f64;
        (if kept.is_empty() { f64::NAN } else { tp / kept.len() as f64 }, tp / self.n_truth.max(1) as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn b(x0: f64, y0: f64, x1: f64, y1: f64, score: f64) -> Detection {
        Detection { x0, y0, x1, y1, score, class: 0 }
    }

    #[test]
    fn perfect_detections_give_one() {
        let mut a = ApAccumulator::default();
        for i in 0..5 {
            let g = b(10.0 * i as f64, 0.0, 10.0 * i as f64 + 8.0, 8.0, 1.0);
            a.add_image(&[Detection { score: 0.9, ..g }], &[g]);
        }
        a.add_image(&[], &[]);
        assert!((a.map50() - 1.0).abs() < 1e-12 && (a.map50_95() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn misses_false_positives_and_loose_boxes_cost_what_they_should() {
        // two images, one truth each; image 1 found exactly, image 2 missed
        let mut a = ApAccumulator::default();
        let g = b(0.0, 0.0, 10.0, 10.0, 1.0);
        a.add_image(&[Detection { score: 0.9, ..g }], &[g]);
        a.add_image(&[], &[g]);
        // recall reaches 0.5 with precision 1: 51 of 101 points
        assert!((a.map50() - 51.0 / 101.0).abs() < 1e-12, "{}", a.map50());
        // a false positive scored above the true one halves precision at every recall
        let mut c = ApAccumulator::default();
        c.add_image(&[Detection { score: 0.9, ..g }, b(50.0, 50.0, 60.0, 60.0, 0.95)], &[g]);
        assert!((c.map50() - 0.5).abs() < 1e-12, "{}", c.map50());
        // a box shifted by 1 px of 10 (IoU 9/11 = 0.818): counted at 0.5..0.8, not above
        let mut d = ApAccumulator::default();
        d.add_image(&[b(1.0, 0.0, 11.0, 10.0, 0.9)], &[g]);
        assert!((d.map50() - 1.0).abs() < 1e-12);
        assert!((d.map50_95() - 0.7).abs() < 1e-12, "{}", d.map50_95());
        // one detection cannot match two truths, and two detections of one truth: one is a FP
        let mut e = ApAccumulator::default();
        e.add_image(&[Detection { score: 0.9, ..g }, Detection { score: 0.8, ..g }], &[g]);
        let (p, r) = e.precision_recall(0.5);
        assert_eq!((p, r), (0.5, 1.0));
    }
}
