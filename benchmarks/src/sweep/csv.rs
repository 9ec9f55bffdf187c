//! `sweep.csv`: one row per point — index, swept parameters, flattened result fields.

use std::collections::{BTreeMap, BTreeSet};

use serde_json::Value as Json;

use super::grid::Grid;
use super::run::PointRecord;

/// The CSV text. Result objects are flattened with `.`-joined keys (columns sorted);
/// arrays are embedded as JSON text; a non-object result is one `result` column. A result
/// key that collides with `index` or a parameter name is prefixed with `result.`.
pub(super) fn sweep_csv(grid: &Grid, points: &[PointRecord]) -> String {
    let param_names: Vec<&str> = grid.axes.iter().map(|a| a.name.as_str()).collect();
    let reserved: BTreeSet<&str> = param_names.iter().copied().chain(["index"]).collect();
    let rows: Vec<BTreeMap<String, String>> = points
        .iter()
        .map(|p| {
            let mut cells = BTreeMap::new();
            flatten("", &p.result, &mut cells);
            cells
                .into_iter()
                .map(|(k, v)| {
                    if reserved.contains(k.as_str()) {
                        (format!("result.{k}"), v)
                    } else {
                        (k, v)
                    }
                })
                .collect()
        })
        .collect();
    let columns: BTreeSet<&String> = rows.iter().flat_map(|r| r.keys()).collect();
    let mut out = String::new();
    let header: Vec<String> = ["index"]
        .into_iter()
        .chain(param_names.iter().copied())
        .map(escape)
        .chain(columns.iter().map(|c| escape(c)))
        .collect();
    out.push_str(&header.join(","));
    out.push('\n');
    for (p, row) in points.iter().zip(&rows) {
        let mut cells = vec![p.index.to_string()];
        for name in &param_names {
            cells.push(
                p.params
                    .get(*name)
                    .map(|v| v.to_string())
                    .unwrap_or_default(),
            );
        }
        for c in &columns {
            cells.push(row.get(*c).map(|s| escape(s)).unwrap_or_default());
        }
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out
}

fn flatten(prefix: &str, v: &Json, out: &mut BTreeMap<String, String>) {
    let key = if prefix.is_empty() {
        "result".to_string()
    } else {
        prefix.to_string()
    };
    match v {
        Json::Object(map) => {
            for (k, child) in map {
                let path = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&path, child, out);
            }
        }
        Json::Null => {
            out.insert(key, String::new());
        }
        Json::String(s) => {
            out.insert(key, s.clone());
        }
        other => {
            out.insert(key, other.to_string());
        }
    }
}

fn escape(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}
