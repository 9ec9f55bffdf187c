//! Loading datasets with full validation: anything incomplete or malformed is an error
//! naming the file and field, never a panic or a silently partial dataset.

use std::path::Path;

use serde_json::Value;

use super::types::{Dataset, DemoRecord, Manifest};
use super::validate::{RESERVED_META_KEYS, validate_demo_id, validate_manifest, validate_record};
use super::*;
use crate::error::{Error, Result};
use crate::io;

/// Loads and validates `DIR/manifest.json` and every demo it lists.
pub fn load_dataset(dir: &Path) -> Result<Dataset> {
    let manifest = load_manifest(dir)?;
    let manifest_file = dir.join(MANIFEST_FILE);
    let mut demos = Vec::with_capacity(manifest.demos.len());
    for (i, entry) in manifest.demos.iter().enumerate() {
        let rec = load_demo(dir, &entry.id)?;
        if rec.frames() != entry.frames {
            return Err(Error::invalid(
                &manifest_file,
                format!("demos[{i}].frames"),
                format!(
                    "{} but {} has {} rows",
                    entry.frames,
                    demo_dir(dir, &entry.id).join(POSE_FILE).display(),
                    rec.frames()
                ),
            ));
        }
        let meta_file = demo_dir(dir, &entry.id).join(META_FILE);
        let pairs = [
            ("participant", &entry.participant, &rec.participant),
            ("behaviour", &entry.behaviour, &rec.behaviour),
            ("reason", &entry.reason, &rec.reason),
        ];
        for (field, want, got) in pairs {
            if want != got {
                return Err(Error::invalid(
                    &meta_file,
                    field,
                    format!("{got:?} but manifest.json demos[{i}] says {want:?}"),
                ));
            }
        }
        if entry.kept != rec.kept {
            return Err(Error::invalid(
                &meta_file,
                "kept",
                format!(
                    "{} but manifest.json demos[{i}] says {}",
                    rec.kept, entry.kept
                ),
            ));
        }
        demos.push(rec);
    }
    Ok(Dataset { manifest, demos })
}

/// Loads and validates `DIR/manifest.json` alone.
pub fn load_manifest(dir: &Path) -> Result<Manifest> {
    let path = dir.join(MANIFEST_FILE);
    if !path.exists() {
        return Err(Error::invalid(
            &path,
            "manifest",
            "missing: the dataset is incomplete (interrupted generate?) or not a dataset",
        ));
    }
    let value: Value = io::read_json(&path)?;
    // Check the version before the schema: another version may have other fields.
    match value.get("version") {
        None => return Err(Error::invalid(&path, "version", "missing")),
        Some(v) if v.as_u64() != Some(u64::from(FORMAT_VERSION)) => {
            return Err(Error::invalid(
                &path,
                "version",
                format!("unsupported version {v} (this build reads {FORMAT_VERSION})"),
            ));
        }
        Some(_) => {}
    }
    let m: Manifest = serde_json::from_value(value)
        .map_err(|e| Error::invalid(&path, "schema", e.to_string()))?;
    validate_manifest(&m, &path)?;
    Ok(m)
}

/// Loads and validates one demo from `DIR/demos/<id>/` (all six files). Usable without a
/// manifest, e.g. to decide whether an interrupted run may reuse the demo.
pub fn load_demo(dir: &Path, id: &str) -> Result<DemoRecord> {
    let d = demo_dir(dir, id);
    let meta_file = d.join(META_FILE);
    validate_demo_id(id).map_err(|e| Error::invalid(&meta_file, "id", e))?;
    let meta: Value = io::read_json(&meta_file)?;
    let Value::Object(mut obj) = meta else {
        return Err(Error::invalid(&meta_file, "meta", "must be a JSON object"));
    };
    let mut take_str = |key: &str| -> Result<String> {
        match obj.remove(key) {
            Some(Value::String(s)) => Ok(s),
            Some(other) => Err(Error::invalid(
                &meta_file,
                key,
                format!("expected a string, found {other}"),
            )),
            None => Err(Error::invalid(&meta_file, key, "missing")),
        }
    };
    let meta_id = take_str("id")?;
    let participant = take_str("participant")?;
    let behaviour = take_str("behaviour")?;
    let reason = take_str("reason")?;
    let kept = match obj.remove("kept") {
        Some(Value::Bool(b)) => b,
        Some(other) => {
            return Err(Error::invalid(
                &meta_file,
                "kept",
                format!("expected true/false, found {other}"),
            ));
        }
        None => return Err(Error::invalid(&meta_file, "kept", "missing")),
    };
    debug_assert!(RESERVED_META_KEYS.iter().all(|k| !obj.contains_key(*k)));
    if meta_id != id {
        return Err(Error::invalid(
            &meta_file,
            "id",
            format!("{meta_id:?} but the directory is {id:?}"),
        ));
    }
    let rec = DemoRecord {
        id: meta_id,
        participant,
        behaviour,
        kept,
        reason,
        pose: io::read_npy_f64(&d.join(POSE_FILE))?,
        pose_conf: io::read_npy_f64(&d.join(POSE_CONF_FILE))?,
        sensors: io::read_npy_u8(&d.join(SENSORS_FILE))?,
        joints: io::read_npy_f64(&d.join(JOINTS_FILE))?,
        operator: io::read_npy_f64(&d.join(OPERATOR_FILE))?,
        meta: Value::Object(obj),
    };
    validate_record(&rec, &d)?;
    Ok(rec)
}

/// The demo `id` of an interrupted run, if all its files are present and valid and its
/// free-form `meta` equals `expected_meta` (same partner, seed, ...): then a resumed
/// generator may keep it instead of simulating it again.
pub fn reusable_demo(dir: &Path, id: &str, expected_meta: &Value) -> Option<DemoRecord> {
    load_demo(dir, id).ok().filter(|r| r.meta == *expected_meta)
}
