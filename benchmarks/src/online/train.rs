//! Training the model that drives the robot: every kept demonstration of the dataset,
//! prepared exactly as the offline protocol prepares a training fold (missing keypoints
//! interpolated, a column never seen in a demo filled with its mean over the others).

use std::path::Path;

use bip::{Model, Variant};
use nalgebra::DMatrix;

use crate::dataset::{Dataset, DofNames};
use crate::error::{Error, Result};
use crate::offline::{Mapping, column_means_of, raw_series, training_series};

/// A trained model and the dataset columns it was trained on.
#[derive(Debug, Clone)]
pub struct Trained {
    /// The BIP model (raw layout = the dataset's columns, `pose.*`, `sensor.*`, …).
    pub model: Model,
    /// The variant it was trained as.
    pub variant: Variant,
    /// The dataset's column names.
    pub dofs: DofNames,
    /// Demonstrations trained on.
    pub demos: usize,
    /// Participants of those demonstrations (sorted, unique): the "seen" partners.
    pub participants: Vec<String>,
}

impl Trained {
    /// `model` as trained on the kept demos of `data`.
    fn new(model: Model, variant: Variant, data: &Dataset) -> Trained {
        let mut participants: Vec<String> = data.kept().map(|d| d.participant.clone()).collect();
        participants.sort();
        participants.dedup();
        Trained {
            model,
            variant,
            dofs: data.manifest.dofs.clone(),
            demos: data.kept().count(),
            participants,
        }
    }
}

/// Fits `variant` (on top of `base`, seeded with `seed`) on every kept demo of `data`.
pub fn train(
    data: &Dataset,
    variant: Variant,
    base: &bip::BipConfig,
    seed: u64,
) -> Result<Trained> {
    let map = Mapping::new(&data.manifest.dofs)?;
    let kept: Vec<_> = data.kept().collect();
    if kept.len() < 2 {
        return Err(Error::arg(
            "online training",
            format!(
                "the dataset keeps {} demos; at least 2 are needed",
                kept.len()
            ),
        ));
    }
    let series: Vec<DMatrix<f64>> = kept
        .iter()
        .enumerate()
        .map(|(i, d)| raw_series(d, i, None))
        .collect();
    let fallback = column_means_of(&series.iter().collect::<Vec<_>>());
    let prepared: Vec<DMatrix<f64>> = series
        .iter()
        .map(|m| training_series(m, &fallback))
        .collect::<Result<_>>()?;
    let bip_data = bip::Dataset::new(map.layout.clone(), prepared)
        .map_err(|e| Error::arg("online training data", e.to_string()))?;
    let mut cfg = base.clone();
    cfg.seed = seed;
    let cfg = variant
        .config(&cfg, &map.groups)
        .map_err(|e| Error::arg("online.bip", e.to_string()))?;
    let model = cfg
        .fit(&bip_data)
        .map_err(|e| Error::arg("online training", format!("{}: {e}", variant.label())))?;
    Ok(Trained::new(model, variant, data))
}

/// Loads a model saved with [`bip::Model::save`], checking it against the dataset's
/// columns.
pub fn load(path: &Path, data: &Dataset, variant: Variant) -> Result<Trained> {
    let map = Mapping::new(&data.manifest.dofs)?;
    let model =
        Model::load(path, &map.layout).map_err(|e| Error::invalid(path, "model", e.to_string()))?;
    Ok(Trained::new(model, variant, data))
}
