//! Validation shared by writing (refuse to write bad data) and loading (refuse to read it).

use std::collections::BTreeSet;
use std::path::Path;

use nalgebra::DMatrix;

use super::types::{DemoRecord, Manifest};
use super::*;
use crate::error::{Error, Result};

/// Keys of `meta.json` that mirror [`DemoRecord`] fields.
pub(super) const RESERVED_META_KEYS: [&str; 5] =
    ["id", "participant", "behaviour", "kept", "reason"];

/// Checks that `id` is usable as a directory name: 1–64 of `[A-Za-z0-9_.-]`, not `.`/`..`.
pub fn validate_demo_id(id: &str) -> std::result::Result<(), String> {
    if id.is_empty() || id.len() > 64 {
        return Err(format!("id {id:?} must have 1 to 64 characters"));
    }
    if id == "." || id == ".." {
        return Err(format!("id {id:?} is not a valid directory name"));
    }
    if let Some(c) = id
        .chars()
        .find(|c| !(c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.')))
    {
        return Err(format!(
            "id {id:?} contains {c:?} (allowed: letters, digits, _ - .)"
        ));
    }
    Ok(())
}

/// Validates a manifest; `file` labels errors (normally `DIR/manifest.json`).
pub fn validate_manifest(m: &Manifest, file: &Path) -> Result<()> {
    if m.version != FORMAT_VERSION {
        return Err(Error::invalid(
            file,
            "version",
            format!(
                "unsupported version {} (this build reads {FORMAT_VERSION})",
                m.version
            ),
        ));
    }
    if m.preset.is_empty() {
        return Err(Error::invalid(file, "preset", "empty"));
    }
    let counts = [
        ("dofs.pose", &m.dofs.pose, POSE_DOFS),
        ("dofs.sensors", &m.dofs.sensors, SENSOR_DOFS),
        ("dofs.joints", &m.dofs.joints, JOINT_DOFS),
        ("dofs.operator", &m.dofs.operator, OPERATOR_DOFS),
    ];
    for (field, names, want) in counts {
        if names.len() != want {
            return Err(Error::invalid(
                file,
                field,
                format!("expected {want} names, found {}", names.len()),
            ));
        }
        check_names(file, field, names)?;
    }
    if m.dofs.pose != pose_dof_names() {
        return Err(Error::invalid(
            file,
            "dofs.pose",
            format!(
                "expected the standard keypoint columns {:?}",
                pose_dof_names()
            ),
        ));
    }
    if m.demos.is_empty() {
        return Err(Error::invalid(file, "demos", "no demonstrations listed"));
    }
    let mut ids = BTreeSet::new();
    for (i, d) in m.demos.iter().enumerate() {
        let field = |f: &str| format!("demos[{i}].{f}");
        validate_demo_id(&d.id).map_err(|r| Error::invalid(file, field("id"), r))?;
        if !ids.insert(d.id.as_str()) {
            return Err(Error::invalid(
                file,
                field("id"),
                format!("duplicate id {:?}", d.id),
            ));
        }
        if d.participant.is_empty() {
            return Err(Error::invalid(file, field("participant"), "empty"));
        }
        if d.behaviour.is_empty() {
            return Err(Error::invalid(file, field("behaviour"), "empty"));
        }
        if d.frames < MIN_FRAMES {
            return Err(Error::invalid(
                file,
                field("frames"),
                format!("{} frames; a demo needs at least {MIN_FRAMES}", d.frames),
            ));
        }
    }
    Ok(())
}

/// Validates one record in memory; `dir` (the demo's directory) labels errors with the
/// file each array is stored in.
pub fn validate_record(r: &DemoRecord, dir: &Path) -> Result<()> {
    let meta_file = dir.join(META_FILE);
    validate_demo_id(&r.id).map_err(|e| Error::invalid(&meta_file, "id", e))?;
    if r.participant.is_empty() {
        return Err(Error::invalid(&meta_file, "participant", "empty"));
    }
    if r.behaviour.is_empty() {
        return Err(Error::invalid(&meta_file, "behaviour", "empty"));
    }
    let Some(obj) = r.meta.as_object() else {
        return Err(Error::invalid(&meta_file, "meta", "must be a JSON object"));
    };
    if let Some(k) = RESERVED_META_KEYS.iter().find(|k| obj.contains_key(**k)) {
        return Err(Error::invalid(
            &meta_file,
            *k,
            "reserved key: it is stored from the record's own field",
        ));
    }
    let frames = r.pose.nrows();
    if frames < MIN_FRAMES {
        return Err(Error::invalid(
            dir.join(POSE_FILE),
            "rows",
            format!("{frames} frames; a demo needs at least {MIN_FRAMES}"),
        ));
    }
    check_shape(&dir.join(POSE_FILE), r.pose.shape(), POSE_DOFS, frames)?;
    check_shape(
        &dir.join(POSE_CONF_FILE),
        r.pose_conf.shape(),
        POSE_CONF_DOFS,
        frames,
    )?;
    check_shape(
        &dir.join(SENSORS_FILE),
        r.sensors.shape(),
        SENSOR_DOFS,
        frames,
    )?;
    check_shape(&dir.join(JOINTS_FILE), r.joints.shape(), JOINT_DOFS, frames)?;
    check_shape(
        &dir.join(OPERATOR_FILE),
        r.operator.shape(),
        OPERATOR_DOFS,
        frames,
    )?;
    check_finite(&dir.join(POSE_FILE), &r.pose)?;
    check_finite(&dir.join(POSE_CONF_FILE), &r.pose_conf)?;
    check_finite(&dir.join(JOINTS_FILE), &r.joints)?;
    check_finite(&dir.join(OPERATOR_FILE), &r.operator)?;
    check_pose_conf(dir, &r.pose, &r.pose_conf)
}

fn check_names(file: &Path, field: &str, names: &[String]) -> Result<()> {
    let mut seen = BTreeSet::new();
    for (i, n) in names.iter().enumerate() {
        if n.is_empty() {
            return Err(Error::invalid(file, format!("{field}[{i}]"), "empty name"));
        }
        if !seen.insert(n.as_str()) {
            return Err(Error::invalid(
                file,
                format!("{field}[{i}]"),
                format!("duplicate name {n:?}"),
            ));
        }
    }
    Ok(())
}

/// `(rows, cols)` must be `(frames, cols_want)`.
pub(super) fn check_shape(
    file: &Path,
    (rows, cols): (usize, usize),
    cols_want: usize,
    frames: usize,
) -> Result<()> {
    if cols != cols_want {
        return Err(Error::invalid(
            file,
            "columns",
            format!("expected {cols_want} DoFs, found {cols}"),
        ));
    }
    if rows != frames {
        return Err(Error::invalid(
            file,
            "rows",
            format!("{rows} frames, but the demo has {frames}"),
        ));
    }
    Ok(())
}

fn check_finite(file: &Path, m: &DMatrix<f64>) -> Result<()> {
    for r in 0..m.nrows() {
        for c in 0..m.ncols() {
            let v = m[(r, c)];
            if !v.is_finite() {
                return Err(Error::invalid(
                    file,
                    format!("row {r}, column {c}"),
                    format!("{v} (values must be finite)"),
                ));
            }
        }
    }
    Ok(())
}

/// Confidence in [0, 1]; a keypoint with confidence 0 is missing and must be (0, 0).
fn check_pose_conf(dir: &Path, pose: &DMatrix<f64>, conf: &DMatrix<f64>) -> Result<()> {
    let conf_file = dir.join(POSE_CONF_FILE);
    for r in 0..conf.nrows() {
        for k in 0..POSE_CONF_DOFS {
            let c = conf[(r, k)];
            if !(0.0..=1.0).contains(&c) {
                return Err(Error::invalid(
                    &conf_file,
                    format!("row {r}, column {k}"),
                    format!("confidence {c} outside [0, 1]"),
                ));
            }
            let (x, y) = (pose[(r, 2 * k)], pose[(r, 2 * k + 1)]);
            if c == 0.0 && (x != 0.0 || y != 0.0) {
                return Err(Error::invalid(
                    dir.join(POSE_FILE),
                    format!("row {r}, keypoint {}", KEYPOINTS[k].0),
                    format!(
                        "confidence 0 (missing) but pixel ({x}, {y}); missing keypoints are (0, 0)"
                    ),
                ));
            }
        }
    }
    Ok(())
}
