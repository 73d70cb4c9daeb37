//! Sweep summaries: counts accumulated chunk by chunk with polars column operations, so that a
//! sweep of any size summarises in constant memory, and shards' summaries add up to the whole.

use polars::prelude::*;
use serde::{Deserialize, Serialize};

use crate::columns::{bools, column, counts, floats};
use crate::error::Result;
use crate::paths::SummaryTable;
use crate::schema::{Alg, FAMILY_NAMES, SweepColumn};

/// Edges of the distance-to-singularity bins (dimensionless margins); the last bin is open.
pub const MARGIN_BIN_EDGES: [f64; 8] = [0.0, 1e-4, 1e-3, 1e-2, 3e-2, 0.1, 0.3, 1.0];

/// The singularity families in column order.
pub const FAMILIES: [&str; 3] = FAMILY_NAMES;

/// Agreement counts of one margin bin.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct BinCount {
    /// Samples in the bin where at least one algorithm found a solution.
    pub compared: u64,
    /// Of those, samples where both chose the same solution.
    pub agree: u64,
}

/// Additive counts over a sweep (or a shard of one).
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct SweepSummary {
    /// Samples seen.
    pub samples: u64,
    /// Samples whose q1 is real.
    pub reachable: u64,
    /// Reachable samples by number of valid slots (index 0..=8).
    pub valid_count: [u64; 9],
    /// Samples where Algorithm 1 found a solution.
    pub alg1_found: u64,
    /// Samples where Algorithm 2 found a solution.
    pub alg2_found: u64,
    /// Samples where at least one found a solution.
    pub compared: u64,
    /// Of those, samples where both chose the same solution.
    pub agree: u64,
    /// Per family (wrist, elbow, shoulder), per bin of that family's smallest margin over the
    /// valid slots ([`MARGIN_BIN_EDGES`]).
    pub by_margin: [[BinCount; MARGIN_BIN_EDGES.len()]; 3],
    /// Sum of Algorithm 2's visited states over the compared samples.
    pub alg2_states: u64,
    /// Sum of angle values Algorithm 2 computed.
    pub alg2_angles: u64,
    /// Sum of angle values the eight-slot solution computed.
    pub alg1_angles: u64,
}

fn trues(mask: &BooleanChunked) -> u64 {
    u64::from(mask.sum().unwrap_or(0))
}

fn sum_u32(frame: &DataFrame, name: &str) -> Result<u64> {
    Ok(u64::from(counts(frame, name)?.sum().unwrap_or(0)))
}

impl SweepSummary {
    /// Adds the rows of one chunk (a frame with the sweep schema).
    pub fn add_frame(&mut self, frame: &DataFrame) -> Result<()> {
        let reachable = bools(frame, &SweepColumn::Reachable.name())?;
        let agree = bools(frame, &SweepColumn::Agree.name())?;
        let alg1 = column(frame, &SweepColumn::Slot(Alg::One).name())?.is_not_null();
        let alg2 = column(frame, &SweepColumn::Slot(Alg::Two).name())?.is_not_null();
        let compared = &alg1 | &alg2;
        let valid = counts(frame, &SweepColumn::ValidCount.name())?;

        self.samples += frame.height() as u64;
        self.reachable += trues(reachable);
        for (k, slot) in self.valid_count.iter_mut().enumerate() {
            *slot += trues(&(valid.equal(k as u32) & reachable.clone()));
        }
        self.alg1_found += trues(&alg1);
        self.alg2_found += trues(&alg2);
        self.compared += trues(&compared);
        let agreeing = &compared & agree;
        self.agree += trues(&agreeing);
        for f in 0..FAMILIES.len() {
            let margin = floats(frame, &SweepColumn::MinFamilyMargin(f).name())?;
            for (b, lo) in MARGIN_BIN_EDGES.iter().enumerate() {
                let mut in_bin = margin.gt_eq(*lo);
                if let Some(hi) = MARGIN_BIN_EDGES.get(b + 1) {
                    in_bin = &in_bin & &margin.lt(*hi);
                }
                let cell = &mut self.by_margin[f][b];
                cell.compared += trues(&(&in_bin & &compared));
                cell.agree += trues(&(&in_bin & &agreeing));
            }
        }
        self.alg2_states += sum_u32(frame, &SweepColumn::TraceLen.name())?;
        self.alg2_angles += sum_u32(frame, &SweepColumn::AnglesComputed(Alg::Two).name())?;
        self.alg1_angles += sum_u32(frame, &SweepColumn::AnglesComputed(Alg::One).name())?;
        Ok(())
    }

    /// Adds another summary (of a disjoint set of samples).
    pub fn merge(&mut self, other: &SweepSummary) {
        self.samples += other.samples;
        self.reachable += other.reachable;
        for (a, b) in self.valid_count.iter_mut().zip(other.valid_count) {
            *a += b;
        }
        self.alg1_found += other.alg1_found;
        self.alg2_found += other.alg2_found;
        self.compared += other.compared;
        self.agree += other.agree;
        for (fa, fb) in self.by_margin.iter_mut().zip(&other.by_margin) {
            for (a, b) in fa.iter_mut().zip(fb) {
                a.compared += b.compared;
                a.agree += b.agree;
            }
        }
        self.alg2_states += other.alg2_states;
        self.alg2_angles += other.alg2_angles;
        self.alg1_angles += other.alg1_angles;
    }

    /// Share of compared samples where the algorithms agree (NaN when none were compared).
    pub fn agreement_rate(&self) -> f64 {
        ratio(self.agree, self.compared)
    }
}

/// `a / b` as a float (NaN for `b = 0`).
pub fn ratio(a: u64, b: u64) -> f64 {
    if b == 0 {
        f64::NAN
    } else {
        a as f64 / b as f64
    }
}

fn percent(a: u64, b: u64) -> String {
    if b == 0 {
        "-".into()
    } else {
        format!("{:.2} %", 100.0 * a as f64 / b as f64)
    }
}

/// A bin's label, e.g. `[1e-3, 1e-2)`.
pub fn bin_label(b: usize) -> String {
    let lo = MARGIN_BIN_EDGES[b];
    match MARGIN_BIN_EDGES.get(b + 1) {
        Some(hi) => format!("[{lo:e}, {hi:e})"),
        None => format!(">= {lo:e}"),
    }
}

/// The overview, solution-count and agreement-by-margin tables for named sweeps.
pub fn sweep_tables(sweeps: &[(String, SweepSummary)]) -> Vec<SummaryTable> {
    let overview = SummaryTable {
        title: "Sweeps: reachability and Algorithm 1 vs 2 agreement".into(),
        headers: [
            "sweep",
            "samples",
            "reachable",
            "Alg 1 found",
            "Alg 2 found",
            "agreement",
            "Alg 2 states / sample",
            "Alg 2 angles / sample",
            "all-slot angles / sample",
        ]
        .map(String::from)
        .to_vec(),
        rows: sweeps
            .iter()
            .map(|(name, s)| {
                vec![
                    name.clone(),
                    s.samples.to_string(),
                    percent(s.reachable, s.samples),
                    percent(s.alg1_found, s.samples),
                    percent(s.alg2_found, s.samples),
                    format!("{} of {}", percent(s.agree, s.compared), s.compared),
                    format!("{:.2}", ratio(s.alg2_states, s.samples)),
                    format!("{:.2}", ratio(s.alg2_angles, s.samples)),
                    format!("{:.2}", ratio(s.alg1_angles, s.samples)),
                ]
            })
            .collect(),
    };
    let counts = SummaryTable {
        title: "Share of reachable samples by number of valid IK solutions".into(),
        headers: [
            "sweep",
            "reachable",
            "8",
            "6",
            "4",
            "2",
            "0",
            "odd (1, 3, 5, 7)",
        ]
        .map(String::from)
        .to_vec(),
        rows: sweeps
            .iter()
            .map(|(name, s)| {
                let n = s.reachable;
                let odd = s.valid_count[1] + s.valid_count[3] + s.valid_count[5] + s.valid_count[7];
                vec![
                    name.clone(),
                    n.to_string(),
                    percent(s.valid_count[8], n),
                    percent(s.valid_count[6], n),
                    percent(s.valid_count[4], n),
                    percent(s.valid_count[2], n),
                    percent(s.valid_count[0], n),
                    percent(odd, n),
                ]
            })
            .collect(),
    };
    let mut tables = vec![overview, counts];
    for (name, s) in sweeps {
        tables.push(SummaryTable {
            title: format!(
                "{name}: agreement rate by distance to each singularity family (smallest margin \
                 over the valid solutions; agreement % and samples compared)"
            ),
            headers: std::iter::once("margin bin".to_string())
                .chain(FAMILIES.iter().map(|f| f.to_string()))
                .collect(),
            rows: (0..MARGIN_BIN_EDGES.len())
                .map(|b| {
                    std::iter::once(bin_label(b))
                        .chain((0..3).map(|f| {
                            let c = s.by_margin[f][b];
                            format!("{} ({})", percent(c.agree, c.compared), c.compared)
                        }))
                        .collect()
                })
                .collect(),
        });
    }
    tables
}
