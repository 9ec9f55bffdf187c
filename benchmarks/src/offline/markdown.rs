//! `table1.md`: our Table I laid out like the paper's, with the paper's numbers beside ours.

use std::fmt::Write;

use super::evaluate::METRICS;
use super::table::{Marks, Scores, Table1Result};

/// The paper's Table I (Campbell & Yamane 2020): (look-ahead key, metric, [All, MIFS,
/// Group, Group + OLS]) and the state dimensions.
pub struct PaperTable {
    /// State dimension per variant.
    pub dims: [usize; 4],
    /// MAE rows.
    pub rows: [(&'static str, &'static str, [f64; 4]); 9],
}

/// The published numbers (joints rad, forces raw).
pub const PAPER: PaperTable = PaperTable {
    dims: [664, 446, 392, 378],
    rows: [
        ("0.00", "joints", [0.191, 0.180, 0.183, 0.180]),
        ("0.00", "left", [7.224, 7.580, 8.011, 7.937]),
        ("0.00", "right", [3.760, 4.163, 3.936, 3.868]),
        ("0.05", "joints", [0.213, 0.201, 0.209, 0.205]),
        ("0.05", "left", [7.992, 7.965, 8.257, 8.077]),
        ("0.05", "right", [4.058, 4.110, 3.897, 3.850]),
        ("0.10", "joints", [0.250, 0.238, 0.247, 0.243]),
        ("0.10", "left", [9.03, 8.378, 8.257, 8.180]),
        ("0.10", "right", [4.355, 4.061, 3.921, 3.867]),
    ],
};

fn paper_value(key: &str, metric: &str, col: usize) -> Option<f64> {
    PAPER
        .rows
        .iter()
        .find(|(k, m, _)| *k == key && *m == metric)
        .map(|(_, _, v)| v[col])
}

fn label(metric: &str) -> &'static str {
    match metric {
        "joints" => "Joints (rad)",
        "left" => "Left (raw)",
        _ => "Right (raw)",
    }
}

fn fmt_value(v: f64, metric: &str) -> String {
    if metric == "joints" {
        format!("{v:.4}")
    } else {
        format!("{v:.2}")
    }
}

fn fmt_paper(v: f64, metric: &str) -> String {
    if metric == "joints" {
        format!("{v:.3}")
    } else {
        format!("{v:.2}")
    }
}

fn block(
    out: &mut String,
    variants: &[Scores],
    baseline: &Scores,
    marks: &Marks,
    keys: &[String],
    with_paper: bool,
) {
    let _ = write!(out, "| ℓ | | ");
    for v in variants {
        let _ = write!(out, "{} | ", v.name);
    }
    let _ = writeln!(out, "{} |", baseline.name);
    let _ = writeln!(out, "|---|---|{}---|", "---|".repeat(variants.len()));
    let _ = write!(out, "| | Dimension | ");
    for (c, v) in variants.iter().enumerate() {
        let d = v.state_dim.map_or("—".into(), |d| d.to_string());
        if with_paper {
            let _ = write!(out, "{d} ({}) | ", PAPER.dims[c]);
        } else {
            let _ = write!(out, "{d} | ");
        }
    }
    let _ = writeln!(out, "— |");
    for key in keys {
        for metric in METRICS {
            let best = marks.best.get(key).and_then(|m| m.get(metric));
            let worse = marks.worse_than_best.get(key).and_then(|m| m.get(metric));
            let _ = write!(out, "| {key} | {} | ", label(metric));
            for (c, s) in variants.iter().chain(std::iter::once(baseline)).enumerate() {
                let v = s
                    .mae
                    .get(key)
                    .and_then(|e| e.get(metric))
                    .unwrap_or(f64::NAN);
                let mut cell = fmt_value(v, metric);
                if best == Some(&s.name) {
                    cell = format!("**{cell}**");
                } else if worse.is_some_and(|w| w.contains(&s.name)) {
                    cell = format!("{cell} ▲");
                }
                if with_paper
                    && c < variants.len()
                    && let Some(p) = paper_value(key, metric, c)
                {
                    cell = format!("{cell} ({})", fmt_paper(p, metric));
                }
                let _ = write!(out, "{cell} | ");
            }
            let _ = writeln!(out);
        }
    }
}

/// The markdown of `table1.md`.
pub fn table1_markdown(r: &Table1Result) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# Table I — offline mean absolute error ({}-fold cross-validation)\n",
        r.folds
    );
    let _ = writeln!(
        out,
        "{} kept demonstrations (dataset preset `{}`, generation seed {}; {} stored), master seed {}.\n",
        r.demos, r.dataset.preset, r.dataset.seed, r.dataset.stored, r.seed
    );
    let _ = writeln!(
        out,
        "Entries: mean over held-out demos of the per-demo MAE — joints in rad (12 joints), Left / Right \
         in raw operator-force units (the arm's 4 channels). **Bold**: best variant of the row. ▲: \
         significantly worse than the best ({}, p < {}). In parentheses: the paper's Table I \
         (Campbell & Yamane 2020) for reference — a different robot, sensors and partners, so compare \
         the pattern between methods, not the absolute values.\n",
        r.test.name, r.test.alpha
    );
    let _ = writeln!(
        out,
        "## Primary error: reference sent at t vs ground truth at t\n"
    );
    block(
        &mut out,
        &r.variants,
        &r.baseline,
        &r.marks,
        &r.look_aheads,
        true,
    );
    let _ = writeln!(
        out,
        "\n## Forecast error: prediction for φ̂ + ℓ vs ground truth at t + ℓ·T\n"
    );
    block(
        &mut out,
        &r.forecast.variants,
        &r.forecast.baseline,
        &r.forecast.marks,
        &r.look_aheads,
        false,
    );
    let methods: Vec<String> = r
        .test
        .methods_used
        .iter()
        .map(|m| format!("{m:?}").to_lowercase())
        .collect();
    let _ = writeln!(
        out,
        "\nSignificance: {} ({}); p-value computations used here: {}. Wall time {:.1} s.",
        r.test.name,
        r.test.rule,
        methods.join(", "),
        r.wall_s
    );
    out
}
