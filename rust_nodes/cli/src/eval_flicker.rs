//! How much a recorded mission's costmap flickered: in /map/updates (mapper_node's changed
//! cells, with their new values) the cells whose cost crossed the lethal bar (100) or the
//! inscribed bar (99, what blocks a path) either way, a map update and a cell.
//!
//! A cell's first value in the updates is where it starts (the full grid before it is not
//! read): only its changes after that are counted. Updates whose cost and cell lists differ in
//! length are dropped and counted in `bad_updates`.

use anyhow::Result;
use serde_json::{json, Value};
use snow_msgs::bag::read_topic;
use snow_msgs::msg::snow_nav_msgs::MapUpdate;
use std::collections::HashMap;
use std::path::Path;

/// The crossings of one bar: how many, in how many cells, the most in one cell.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Crossings {
    pub total: u64,
    pub cells: usize,
    pub max_per_cell: u32,
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Flicker {
    /// Updates counted (within the window, well formed).
    pub updates: u64,
    pub bad_updates: u64,
    /// Crossings of cost 100 (lethal), and of 99 (inscribed: lethal or within the footprint).
    pub lethal: Crossings,
    pub inscribed: Crossings,
}

/// Count the crossings over the updates (stamp s, cells, their new costs) whose stamps lie in
/// [from, to], in the order given; updates before `from` only set the cells' values.
pub fn count<'a>(updates: impl IntoIterator<Item = (f64, &'a [u32], &'a [i8])>, from: f64, to: f64) -> Flicker {
    let mut last: HashMap<u32, i8> = HashMap::new();
    let (mut lethal, mut inscribed): (HashMap<u32, u32>, HashMap<u32, u32>) = (HashMap::new(), HashMap::new());
    let mut f = Flicker::default();
    for (t, cells, cost) in updates {
        if cells.len() != cost.len() {
            f.bad_updates += 1;
            continue;
        }
        let counted = t >= from && t <= to;
        f.updates += counted as u64;
        for (&k, &v) in cells.iter().zip(cost) {
            let Some(p) = last.insert(k, v) else { continue };
            if !counted {
                continue;
            }
            if (p >= 100) != (v >= 100) {
                *lethal.entry(k).or_default() += 1;
            }
            if (p >= 99) != (v >= 99) {
                *inscribed.entry(k).or_default() += 1;
            }
        }
    }
    let sum = |m: &HashMap<u32, u32>| Crossings { total: m.values().map(|&n| n as u64).sum(), cells: m.len(), max_per_cell: m.values().copied().max().unwrap_or(0) };
    f.lethal = sum(&lethal);
    f.inscribed = sum(&inscribed);
    f
}

/// `count` over a bag's /map/updates (header stamps, sim seconds), as JSON.
pub fn run(bag: &Path, from: f64, to: f64) -> Result<Value> {
    let ups: Vec<(u64, MapUpdate)> = read_topic(bag, "/map/updates")?;
    anyhow::ensure!(!ups.is_empty(), "{}: no /map/updates in the bag", bag.display());
    let f = count(ups.iter().map(|(_, u)| (u.header.stamp.seconds(), &u.cells[..], &u.cost[..])), from, to);
    let per = |n: u64| if f.updates > 0 { n as f64 / f.updates as f64 } else { f64::NAN };
    Ok(json!({
        "bag": bag.display().to_string(),
        "updates": f.updates,
        "bad_updates": f.bad_updates,
        "lethal_crossings": f.lethal.total,
        "lethal_cells": f.lethal.cells,
        "lethal_max_per_cell": f.lethal.max_per_cell,
        "lethal_crossings_per_update": per(f.lethal.total),
        "inscribed_crossings": f.inscribed.total,
        "inscribed_cells": f.inscribed.cells,
        "inscribed_max_per_cell": f.inscribed.max_per_cell,
        "inscribed_crossings_per_update": per(f.inscribed.total),
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use snow_common::grid::GridSpec;
    use snow_msgs::bag::BagWriter;

    #[test]
    fn crossings_are_counted_each_way_per_cell_from_a_cells_first_value() {
        let ups: Vec<(f64, Vec<u32>, Vec<i8>)> = vec![
            (1.0, vec![5, 6, 7], vec![98, 100, 40]), // first values: nothing counted
            (2.0, vec![5, 6], vec![100, 99]),        // 5 crosses both bars; 6 only lethal's
            (3.0, vec![5, 7], vec![98, 99]),         // 5 back across both; 7 up to inscribed
            (4.0, vec![5], vec![100, 1]),            // malformed: dropped
            (5.0, vec![6, 8], vec![40, 100]),        // 6 down across the inscribed bar; 8 first
        ];
        let it = || ups.iter().map(|(t, c, v)| (*t, &c[..], &v[..]));
        let f = count(it(), f64::NEG_INFINITY, f64::INFINITY);
        assert_eq!((f.updates, f.bad_updates), (4, 1));
        assert_eq!(f.lethal, Crossings { total: 3, cells: 2, max_per_cell: 2 }, "5 twice, 6 once");
        assert_eq!(f.inscribed, Crossings { total: 4, cells: 3, max_per_cell: 2 }, "5 twice, 7 and 6 once");
        // a window: the updates before it set the values only
        let f = count(it(), 2.5, 10.0);
        assert_eq!(f.updates, 2);
        assert_eq!(f.lethal, Crossings { total: 1, cells: 1, max_per_cell: 1 });
        assert_eq!(f.inscribed.total, 3);
        assert_eq!(count(std::iter::empty(), 0.0, 1.0), Flicker::default());
    }

    #[test]
    fn a_bags_map_updates_are_read_and_one_without_them_is_an_error() {
        let dir = std::env::temp_dir().join(format!("snow_nav_flicker_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let g = GridSpec { origin: [0.0, 0.0], resolution: 0.5, width: 4, height: 4 };
        let bag = dir.join("u.bag");
        let mut w = BagWriter::create(&bag).unwrap();
        for (i, c) in [50i8, 100, 50, 100].iter().enumerate() {
            let cost = vec![*c; g.len()];
            let h = snow_msgs::msg::std_msgs::Header { stamp: snow_msgs::Time::from_nanos(((i + 1) as i64) * 1_000_000_000), ..Default::default() };
            w.write("/map/updates", (i as u64 + 1) * 1_000_000_000, &snow_msgs::grid::map_update(&g, &[3], &vec![0; g.len()], &cost, i as u64, h)).unwrap();
        }
        w.finish().unwrap();
        let r = run(&bag, 0.0, 100.0).unwrap();
        assert_eq!((r["updates"].as_u64(), r["lethal_crossings"].as_u64(), r["lethal_max_per_cell"].as_u64()), (Some(4), Some(3), Some(3)), "{r}");
        assert!((r["lethal_crossings_per_update"].as_f64().unwrap() - 0.75).abs() < 1e-12);
        let empty = dir.join("e.bag");
        let mut w = BagWriter::create(&empty).unwrap();
        w.write("/other", 1, &snow_msgs::msg::std_msgs::Header::default()).unwrap();
        w.finish().unwrap();
        assert!(run(&empty, 0.0, 1.0).unwrap_err().to_string().contains("no /map/updates"));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
