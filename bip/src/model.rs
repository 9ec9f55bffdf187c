//! Training (`BipConfig::fit`) and the trained model with save/load.

use std::path::{Path, PathBuf};

use nalgebra::DMatrix;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::basis::GaussianBasis;
use crate::config::{BipConfig, Features, OnsetVelocity};
use crate::dataset::Dataset;
use crate::error::{Error, Result, config_err, data_err};
use crate::filter::Filter;
use crate::group::{Column, FeatureMap};
use crate::layout::{DofKind, DofLayout, Role};
use crate::mi::{MifsParams, default_bins, first_pc_scores, mifs_select};
use crate::ols::select_centres;
use crate::warp;

/// Version of the model file format written by [`Model::save`].
pub const FORMAT_VERSION: u32 = 1;

/// RNG stream ids (purposes) derived from the master seed.
pub(crate) const STREAM_ENSEMBLE_SUBSET: u64 = 1;
pub(crate) const STREAM_FILTER: u64 = 2;

pub(crate) fn stream(seed: u64, purpose: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(purpose);
    rng
}

/// MIFS outcome in DoF names.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MifsReport {
    /// Selected sensors (raw DoF names), in selection order.
    pub selected: Vec<String>,
    /// Their relevance max_k I(f; o_k) (nats).
    pub relevance: Vec<f64>,
    /// Their MIFS gain when selected (nats).
    pub gain: Vec<f64>,
    /// Relevance of every candidate sensor: (name, nats), raw order.
    pub candidates: Vec<(String, f64)>,
    /// Bins per variable used.
    pub bins: usize,
}

/// OLS outcome.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OlsReport {
    /// Chosen centres (phase), in selection order.
    pub centres: Vec<f64>,
    /// Error-reduction ratio of each chosen centre.
    pub err: Vec<f64>,
    /// Unexplained energy fraction 1 − Σ err.
    pub unexplained: f64,
    /// Model DoFs the OLS basis applies to.
    pub dofs: Vec<String>,
}

/// Figures from training.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainingReport {
    /// Number of training demos.
    pub demo_count: usize,
    /// Demo indices forming the initial ensemble.
    pub ensemble_members: Vec<usize>,
    /// Per model DoF: mean over demos of the mean squared reconstruction error.
    pub reconstruction_mse: Vec<f64>,
    /// Per model DoF: R diagonal (reconstruction MSE + floor).
    pub r_diag: Vec<f64>,
    /// MIFS selection, when used.
    pub mifs: Option<MifsReport>,
    /// OLS selection, when used.
    pub ols: Option<OlsReport>,
}

/// A trained ensemble BIP model. State s = [φ, φ̇, w_1, …, w_D] (weights per model DoF).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Model {
    format_version: u32,
    config: BipConfig,
    raw_layout: DofLayout,
    layout: DofLayout,
    features: FeatureMap,
    bases: Vec<GaussianBasis>,
    dof_basis: Vec<usize>,
    offsets: Vec<usize>,
    ensemble: DMatrix<f64>,
    report: TrainingReport,
}

impl BipConfig {
    /// Trains a model on `data` (see the crate docs for the pipeline).
    pub fn fit(&self, data: &Dataset) -> Result<Model> {
        self.validate()?;
        if data.len() < 2 {
            return Err(data_err(format!(
                "an ensemble needs at least 2 demonstrations, got {}",
                data.len()
            )));
        }
        let raw = data.layout();
        let uniform =
            GaussianBasis::uniform(self.basis_count, self.basis_variance, self.basis_max_centre);
        let (features, layout, mifs) = self.feature_map(data, &uniform)?;
        let demos: Vec<DMatrix<f64>> = data
            .demos()
            .iter()
            .map(|d| features.apply(d))
            .collect::<Result<_>>()?;
        let (demos, velocities) = self.align_onsets(demos, &layout);

        let mut bases = vec![uniform];
        let mut dof_basis = vec![0; layout.len()];
        for kb in &self.kind_bases {
            let b = bases.len();
            bases.push(GaussianBasis::uniform(
                kb.count,
                kb.variance,
                self.basis_max_centre,
            ));
            for d in layout.indices_of_kind(kb.kind) {
                dof_basis[d] = b;
            }
        }
        let mut ols = None;
        if let Some(o) = &self.ols {
            let force: Vec<usize> = (0..layout.len())
                .filter(|&i| layout.kinds[i].is_force())
                .collect();
            if force.is_empty() {
                return Err(config_err(
                    "ols",
                    "OLS is enabled but the layout has no force DoFs",
                ));
            }
            let cand = GaussianBasis::uniform(o.candidates, o.variance, self.basis_max_centre);
            let (basis, sel) = select_centres(
                &demos,
                &force,
                &cand,
                o.phase_samples,
                o.tolerance,
                o.max_count,
            )?;
            ols = Some(OlsReport {
                centres: basis.centres.clone(),
                err: sel.err,
                unexplained: sel.unexplained,
                dofs: force.iter().map(|&i| layout.names[i].clone()).collect(),
            });
            for &i in &force {
                dof_basis[i] = bases.len();
            }
            bases.push(basis);
        }
        let mut offsets = Vec::with_capacity(layout.len());
        let mut w_len = 0;
        for &b in &dof_basis {
            offsets.push(w_len);
            w_len += bases[b].len();
        }

        let members = self.ensemble_members(demos.len());
        let mut ensemble = DMatrix::zeros(2 + w_len, members.len());
        let mut mse = vec![0.0; layout.len()];
        for (j, demo) in demos.iter().enumerate() {
            let slot = members.iter().position(|&m| m == j);
            if let Some(s) = slot {
                ensemble[(0, s)] = 0.0;
                ensemble[(1, s)] = velocities[j];
            }
            for (b, basis) in bases.iter().enumerate() {
                let cols: Vec<usize> = (0..layout.len()).filter(|&d| dof_basis[d] == b).collect();
                if cols.is_empty() {
                    continue;
                }
                let y = demo.select_columns(&cols);
                let w = basis.fit(&y, self.ridge).map_err(|e| {
                    Error::Numerical(format!("demo {j} ({} samples): {e}", demo.nrows()))
                })?;
                let resid = &basis.design(demo.nrows()) * &w - &y;
                for (k, &d) in cols.iter().enumerate() {
                    mse[d] += resid.column(k).norm_squared() / demo.nrows() as f64;
                    if let Some(s) = slot {
                        for bi in 0..basis.len() {
                            ensemble[(2 + offsets[d] + bi, s)] = w[(bi, k)];
                        }
                    }
                }
            }
        }
        for v in &mut mse {
            *v /= demos.len() as f64;
        }
        let r_diag = mse
            .iter()
            .zip(layout.names.iter().zip(&layout.kinds))
            .map(|(v, (n, &k))| v + self.r_floor_for(n, k))
            .collect();
        Ok(Model {
            format_version: FORMAT_VERSION,
            config: self.clone(),
            raw_layout: raw.clone(),
            layout,
            features,
            bases,
            dof_basis,
            offsets,
            ensemble,
            report: TrainingReport {
                demo_count: demos.len(),
                ensemble_members: members,
                reconstruction_mse: mse,
                r_diag,
                mifs,
                ols,
            },
        })
    }

    /// The demos, warped by `onset_alignment` when it is set, and each demo's member
    /// phase velocity (phase per sample).
    fn align_onsets(
        &self,
        demos: Vec<DMatrix<f64>>,
        layout: &DofLayout,
    ) -> (Vec<DMatrix<f64>>, Vec<f64>) {
        let mean = |d: &DMatrix<f64>| 1.0 / (d.nrows() - 1) as f64;
        let Some(a) = &self.onset_alignment else {
            let v = demos.iter().map(mean).collect();
            return (demos, v);
        };
        let force = layout.indices_of_kind(DofKind::OperatorForce);
        demos
            .into_iter()
            .map(|d| match warp::onset_row(&d, &force, a.threshold) {
                Some(k) => {
                    let r = warp::target_row(d.nrows(), a.phase);
                    let v = match a.velocity {
                        OnsetVelocity::Approach => r as f64 / ((d.nrows() - 1) as f64 * k as f64),
                        OnsetVelocity::Mean => mean(&d),
                    };
                    (warp::warp(&d, k, r), v)
                }
                None => {
                    let v = mean(&d);
                    (d, v)
                }
            })
            .unzip()
    }

    /// All demos, or a seeded subset of `ensemble_size` of them (sorted).
    fn ensemble_members(&self, n: usize) -> Vec<usize> {
        let k = self.ensemble_size.unwrap_or(n).min(n);
        let mut idx: Vec<usize> = (0..n).collect();
        if k < n {
            let mut rng = stream(self.seed, STREAM_ENSEMBLE_SUBSET);
            for i in 0..k {
                let j = rng.random_range(i..n);
                idx.swap(i, j);
            }
            idx.truncate(k);
            idx.sort_unstable();
        }
        idx
    }

    /// Builds the raw → model column map and model layout for the feature mode.
    fn feature_map(
        &self,
        data: &Dataset,
        uniform: &GaussianBasis,
    ) -> Result<(FeatureMap, DofLayout, Option<MifsReport>)> {
        let raw = data.layout();
        let sensors = raw.indices_of_kind(DofKind::InputForce);
        let mut mifs_report = None;
        // (column, name, kind, role) of the sensor-derived DoFs.
        let feats: Vec<(Column, String, DofKind, Role)> = match self.features {
            Features::All => sensors
                .iter()
                .map(|&i| {
                    (
                        Column::Copy(i),
                        raw.names[i].clone(),
                        raw.kinds[i],
                        raw.roles[i],
                    )
                })
                .collect(),
            Features::Mifs => {
                let outputs = raw.indices_of_kind(DofKind::OperatorForce);
                if sensors.is_empty() || outputs.is_empty() {
                    return Err(config_err(
                        "features",
                        "MIFS needs input_force and operator_force DoFs in the layout",
                    ));
                }
                let weights: Vec<DMatrix<f64>> = data
                    .demos()
                    .iter()
                    .enumerate()
                    .map(|(j, d)| {
                        uniform.fit(d, self.ridge).map_err(|e| {
                            Error::Numerical(format!("MIFS, demo {j} ({} samples): {e}", d.nrows()))
                        })
                    })
                    .collect::<Result<_>>()?;
                let scores = |col: usize| {
                    let mut c = DMatrix::zeros(weights.len(), uniform.len());
                    for (j, w) in weights.iter().enumerate() {
                        c.row_mut(j).copy_from(&w.column(col).transpose());
                    }
                    first_pc_scores(&c)
                };
                let cand: Vec<Vec<f64>> = sensors.iter().map(|&s| scores(s)).collect();
                let outs: Vec<Vec<f64>> = outputs.iter().map(|&o| scores(o)).collect();
                let bins = self.mifs.bins.unwrap_or_else(|| default_bins(data.len()));
                let sel = mifs_select(
                    &cand,
                    &outs,
                    &MifsParams {
                        bins,
                        bias_correction: self.mifs.bias_correction,
                        beta: self.mifs.beta,
                        threshold: self.mifs.threshold,
                        max_selected: self.mifs.max_selected.unwrap_or(usize::MAX),
                    },
                );
                let mut chosen: Vec<usize> = sel.selected.iter().map(|&k| sensors[k]).collect();
                mifs_report = Some(MifsReport {
                    selected: chosen.iter().map(|&i| raw.names[i].clone()).collect(),
                    relevance: sel.relevance,
                    gain: sel.gain,
                    candidates: sensors
                        .iter()
                        .zip(&sel.all_relevance)
                        .map(|(&i, &r)| (raw.names[i].clone(), r))
                        .collect(),
                    bins,
                });
                chosen.sort_unstable();
                chosen
                    .iter()
                    .map(|&i| {
                        (
                            Column::Copy(i),
                            raw.names[i].clone(),
                            raw.kinds[i],
                            raw.roles[i],
                        )
                    })
                    .collect()
            }
            Features::Group => {
                let mut out = Vec::new();
                for (g, grp) in self.groups.iter().enumerate() {
                    let mut cols = Vec::new();
                    for m in &grp.members {
                        let i = raw.index_of(m).ok_or_else(|| {
                            config_err(
                                &format!("groups[{g}].members"),
                                format!("group `{}`: no DoF named `{m}`", grp.name),
                            )
                        })?;
                        if raw.kinds[i] != DofKind::InputForce {
                            return Err(config_err(
                                &format!("groups[{g}].members"),
                                format!(
                                    "group `{}`: DoF `{m}` is not an input_force DoF",
                                    grp.name
                                ),
                            ));
                        }
                        cols.push(i);
                    }
                    let role = raw.roles[cols[0]];
                    out.push((
                        Column::Max(cols),
                        grp.name.clone(),
                        DofKind::InputForce,
                        role,
                    ));
                }
                out
            }
        };
        let first_sensor = sensors.first().copied().unwrap_or(raw.len());
        let (mut columns, mut names, mut kinds, mut roles) = (vec![], vec![], vec![], vec![]);
        let mut push = |c: Column, n: String, k: DofKind, r: Role| {
            columns.push(c);
            names.push(n);
            kinds.push(k);
            roles.push(r);
        };
        for i in 0..raw.len() {
            if i == first_sensor {
                for (c, n, k, r) in feats.iter().cloned() {
                    push(c, n, k, r);
                }
            }
            if raw.kinds[i] != DofKind::InputForce {
                push(
                    Column::Copy(i),
                    raw.names[i].clone(),
                    raw.kinds[i],
                    raw.roles[i],
                );
            }
        }
        let layout = DofLayout::with_roles(names, kinds, roles)?;
        if layout.indices_with_role(Role::Observed).is_empty() {
            return Err(data_err("the model has no observed DoF"));
        }
        let map = FeatureMap {
            raw_width: raw.len(),
            columns,
        };
        Ok((map, layout, mifs_report))
    }
}

impl Model {
    /// Model-space DoF layout (after MIFS selection / grouping).
    pub fn layout(&self) -> &DofLayout {
        &self.layout
    }

    /// The raw layout the model was trained on; filter inputs use it.
    pub fn raw_layout(&self) -> &DofLayout {
        &self.raw_layout
    }

    /// The configuration it was trained with.
    pub fn config(&self) -> &BipConfig {
        &self.config
    }

    /// Training figures (reconstruction error, R, MIFS and OLS selections).
    pub fn report(&self) -> &TrainingReport {
        &self.report
    }

    /// State dimension 2 + Σ_d B_d.
    pub fn state_dim(&self) -> usize {
        self.ensemble.nrows()
    }

    /// Number of ensemble members E.
    pub fn ensemble_size(&self) -> usize {
        self.ensemble.ncols()
    }

    /// The basis used by model DoF `dof`.
    pub fn basis_of(&self, dof: usize) -> Option<&GaussianBasis> {
        self.dof_basis.get(dof).map(|&b| &self.bases[b])
    }

    /// Model-space indices of the controlled DoFs.
    pub fn controlled_indices(&self) -> Vec<usize> {
        self.layout.indices_with_role(Role::Controlled)
    }

    /// The initial ensemble (state_dim × E, one member per column).
    pub fn initial_ensemble(&self) -> &DMatrix<f64> {
        &self.ensemble
    }

    /// Maps a raw series (T × raw DoFs) to model DoFs (T × model DoFs).
    pub fn transform(&self, raw: &DMatrix<f64>) -> Result<DMatrix<f64>> {
        self.features.apply(raw)
    }

    /// A filter seeded from the config seed.
    pub fn filter(&self) -> Filter {
        self.filter_with_seed(self.config.seed)
    }

    /// A filter whose perturbations come from `seed`.
    pub fn filter_with_seed(&self, seed: u64) -> Filter {
        Filter::new(
            self.ensemble.clone(),
            self.features.clone(),
            self.layout.clone(),
            self.bases.clone(),
            self.dof_basis.clone(),
            self.offsets.clone(),
            self.report.r_diag.clone(),
            self.config.process_noise,
            self.config.monotone_phase,
            self.config.update,
            self.config.relocalise,
            stream(seed, STREAM_FILTER),
        )
    }

    /// Serialises to JSON.
    pub fn to_json(&self) -> Result<String> {
        serde_json::to_string(self).map_err(|e| Error::Numerical(format!("serialising model: {e}")))
    }

    /// Parses JSON written by [`Model::to_json`], rejecting another format version or a raw
    /// layout different from `expected`.
    pub fn from_json(json: &str, expected: &DofLayout) -> Result<Model> {
        Self::parse(json, expected, PathBuf::new())
    }

    /// Writes the model atomically (temporary file in the same directory, then rename).
    pub fn save(&self, path: &Path) -> Result<()> {
        let json = self.to_json()?;
        let mut tmp = path.as_os_str().to_owned();
        tmp.push(".tmp");
        let tmp = PathBuf::from(tmp);
        let io = |source| Error::Io {
            path: path.to_path_buf(),
            source,
        };
        std::fs::write(&tmp, json).map_err(io)?;
        std::fs::rename(&tmp, path).map_err(io)
    }

    /// Reads a model file; see [`Model::from_json`] for the checks.
    pub fn load(path: &Path, expected: &DofLayout) -> Result<Model> {
        let json = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(&json, expected, path.to_path_buf())
    }

    fn parse(json: &str, expected: &DofLayout, path: PathBuf) -> Result<Model> {
        let bad = |reason: String| Error::ModelFile {
            path: path.clone(),
            reason,
        };
        let value: serde_json::Value =
            serde_json::from_str(json).map_err(|e| bad(format!("not JSON: {e}")))?;
        match value.get("format_version").and_then(|v| v.as_u64()) {
            Some(v) if v == FORMAT_VERSION as u64 => {}
            Some(v) => {
                return Err(bad(format!(
                    "format_version {v}, this build reads {FORMAT_VERSION}"
                )));
            }
            None => return Err(bad("missing format_version".into())),
        }
        let model: Model =
            serde_json::from_value(value).map_err(|e| bad(format!("malformed model: {e}")))?;
        if let Some(reason) = layout_mismatch(&model.raw_layout, expected) {
            return Err(bad(format!("DoF layout mismatch: {reason}")));
        }
        model.check_consistency().map_err(|e| bad(e.to_string()))?;
        Ok(model)
    }

    /// Internal shape checks on a parsed model (files may be edited by hand).
    fn check_consistency(&self) -> Result<()> {
        self.layout.validate()?;
        let d = self.layout.len();
        let ok = self.dof_basis.len() == d
            && self.offsets.len() == d
            && self.features.columns.len() == d
            && self.report.r_diag.len() == d
            && self.features.raw_width == self.raw_layout.len()
            && self.dof_basis.iter().all(|&b| b < self.bases.len())
            && self.ensemble.ncols() >= 2
            && self.report.r_diag.iter().all(|r| r.is_finite() && *r > 0.0)
            && self.features.columns.iter().all(|c| match c {
                Column::Copy(i) => *i < self.raw_layout.len(),
                Column::Max(v) => !v.is_empty() && v.iter().all(|i| *i < self.raw_layout.len()),
            });
        let w_len: usize = self.dof_basis.iter().map(|&b| self.bases[b].len()).sum();
        if !ok || self.ensemble.nrows() != 2 + w_len {
            return Err(data_err("inconsistent model dimensions"));
        }
        Ok(())
    }
}

fn layout_mismatch(found: &DofLayout, expected: &DofLayout) -> Option<String> {
    if found.len() != expected.len() {
        return Some(format!(
            "model has {} raw DoFs, expected {}",
            found.len(),
            expected.len()
        ));
    }
    (0..found.len()).find_map(|i| {
        (found.names[i] != expected.names[i]
            || found.kinds[i] != expected.kinds[i]
            || found.roles[i] != expected.roles[i])
            .then(|| {
                format!(
                    "DoF {i}: model has `{}` ({:?}, {:?}), expected `{}` ({:?}, {:?})",
                    found.names[i],
                    found.kinds[i],
                    found.roles[i],
                    expected.names[i],
                    expected.kinds[i],
                    expected.roles[i]
                )
            })
    })
}
