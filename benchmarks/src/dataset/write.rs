//! Writing datasets: demos first (each file atomically), manifest last.

use std::path::Path;

use super::types::{Dataset, DemoRecord, Manifest};
use super::validate::{validate_manifest, validate_record};
use super::*;
use crate::error::{Error, Result};
use crate::io;

/// Writes the whole dataset into `dir`: removes an old manifest, writes each demo, then
/// the manifest. Everything is validated before anything is written.
pub fn write_dataset(dir: &Path, ds: &Dataset) -> Result<()> {
    let manifest_file = dir.join(MANIFEST_FILE);
    validate_manifest(&ds.manifest, &manifest_file)?;
    if ds.manifest.demos.len() != ds.demos.len() {
        return Err(Error::invalid(
            &manifest_file,
            "demos",
            format!(
                "lists {} demos but {} records were given",
                ds.manifest.demos.len(),
                ds.demos.len()
            ),
        ));
    }
    for (i, (entry, rec)) in ds.manifest.demos.iter().zip(&ds.demos).enumerate() {
        validate_record(rec, &demo_dir(dir, &rec.id))?;
        if *entry != rec.entry() {
            return Err(Error::invalid(
                &manifest_file,
                format!("demos[{i}]"),
                format!("entry {entry:?} does not describe record {:?}", rec.entry()),
            ));
        }
    }
    mark_incomplete(dir)?;
    for rec in &ds.demos {
        write_demo(dir, rec)?;
    }
    write_manifest(dir, &ds.manifest)
}

/// Removes `DIR/manifest.json` if present, so that a run about to (re)write demos can
/// never leave a manifest describing a mix of old and new files.
pub fn mark_incomplete(dir: &Path) -> Result<()> {
    let path = dir.join(MANIFEST_FILE);
    match std::fs::remove_file(&path) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(Error::io(path, "remove", e)),
    }
}

/// Writes one demo into `DIR/demos/<id>/` (validated first; each file atomic).
pub fn write_demo(dir: &Path, rec: &DemoRecord) -> Result<()> {
    let d = demo_dir(dir, &rec.id);
    validate_record(rec, &d)?;
    io::write_npy_f64(&d.join(POSE_FILE), &rec.pose)?;
    io::write_npy_f64(&d.join(POSE_CONF_FILE), &rec.pose_conf)?;
    io::write_npy_u8(&d.join(SENSORS_FILE), &rec.sensors)?;
    io::write_npy_f64(&d.join(JOINTS_FILE), &rec.joints)?;
    io::write_npy_f64(&d.join(OPERATOR_FILE), &rec.operator)?;
    let mut meta = serde_json::Map::new();
    meta.insert("id".into(), rec.id.clone().into());
    meta.insert("participant".into(), rec.participant.clone().into());
    meta.insert("behaviour".into(), rec.behaviour.clone().into());
    meta.insert("kept".into(), rec.kept.into());
    meta.insert("reason".into(), rec.reason.clone().into());
    if let Some(extra) = rec.meta.as_object() {
        meta.extend(extra.iter().map(|(k, v)| (k.clone(), v.clone())));
    }
    io::write_json(&d.join(META_FILE), &serde_json::Value::Object(meta))
}

/// Writes `DIR/manifest.json` (validated first). Call it only once every demo it lists
/// has been written.
pub fn write_manifest(dir: &Path, m: &Manifest) -> Result<()> {
    let path = dir.join(MANIFEST_FILE);
    validate_manifest(m, &path)?;
    io::write_json(&path, m)
}
