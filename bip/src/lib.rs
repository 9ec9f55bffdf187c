//! Ensemble Bayesian Interaction Primitives (eBIP) with OLS basis selection, MIFS sensor
//! selection and sensor grouping — physics-free, for any multi-DoF time series.
//!
//! **Data.** A demonstration is a T × D matrix (rows = samples at a fixed rate, columns =
//! DoFs named by a [`DofLayout`]); row t has phase t / (T − 1). Each DoF has a [`DofKind`]
//! (pose, input force, joint, operator force) and a [`Role`] (observed or controlled;
//! by default poses and input forces are observed). Training data must be finite
//! ([`fill_gaps`] interpolates missing samples).
//!
//! **Training** ([`BipConfig::fit`], linfa style: a validated config fits a [`Model`]):
//! 1. sensor features ([`Features`]): all input-force DoFs, a MIFS selection ([`mi`]), or
//!    group maxima ([`group_max`]); this gives the model layout ([`Model::layout`]), in which
//!    the sensor block is replaced and every other DoF keeps its raw order;
//! 2. bases: a uniform Gaussian basis per DoF (per kind if [`BipConfig::kind_bases`]), and
//!    for force DoFs optionally one OLS-chosen basis shared by all of them ([`ols`]);
//! 3. ridge least-squares weights per demo and DoF; R = per-DoF reconstruction MSE + floor;
//! 4. the initial ensemble x_j = [0, 1/(T_j − 1), w_j], one member per demo (or a seeded
//!    subset of [`BipConfig::ensemble_size`]).
//!
//! Optionally ([`BipConfig::onset_alignment`], off by default) each demo is first
//! time-warped so that its force onset lies at one common phase ([`warp`]), and its member
//! starts at the pace of its warped approach.
//!
//! [`Variant`] gives the paper's four presets (All, MIFS, Group, Group + OLS).
//!
//! **Filtering.** [`Model::filter`] starts a [`Filter`]; [`Filter::update`] takes one *raw*
//! sample (raw layout; controlled entries ignored; NaN = missing, skipped that step) and
//! runs the constant-phase-velocity prediction and the ensemble-space update ([`enkf`]);
//! [`Filter::predict`] returns h(mean state) at φ̂ + look-ahead for all model DoFs,
//! [`Filter::predict_controlled`] the controlled ones; [`Filter::phase`] the phase and phase
//! velocity (phase per sample) mean and spread. Models save/load as versioned JSON
//! ([`Model::save`], [`Model::load`]).
//!
//! ```
//! use bip::{BipConfig, Dataset, DofKind, DofLayout};
//! use nalgebra::DMatrix;
//!
//! let layout = DofLayout::new(
//!     vec!["partner_x".into(), "robot_joint".into()],
//!     vec![DofKind::Pose, DofKind::Joint],
//! )?;
//! let demos: Vec<DMatrix<f64>> = [40usize, 50, 60]
//!     .iter()
//!     .map(|&t| {
//!         DMatrix::from_fn(t, 2, |i, c| {
//!             let phase = i as f64 / (t - 1) as f64;
//!             (std::f64::consts::TAU * phase + c as f64).sin()
//!         })
//!     })
//!     .collect();
//! let data = Dataset::new(layout, demos)?;
//! let model = BipConfig::default().fit(&data)?;
//! let mut filter = model.filter();
//! for i in 0..25 {
//!     let phase = i as f64 / 49.0;
//!     // The controlled entry is ignored (NaN is fine); a NaN observation is skipped.
//!     filter.update(&[(std::f64::consts::TAU * phase).sin(), f64::NAN])?;
//! }
//! let reference = filter.predict_controlled(0.05); // joint reference at φ̂ + 0.05
//! let phase = filter.phase();
//! assert!(reference[0].is_finite() && phase.phase > 0.3);
//! # Ok::<(), bip::Error>(())
//! ```

pub mod basis;
pub mod config;
pub mod dataset;
pub mod enkf;
pub mod error;
pub mod filter;
pub mod group;
pub mod layout;
pub mod mi;
pub mod model;
pub mod ols;
pub mod warp;

pub use basis::GaussianBasis;
pub use config::{
    BipConfig, DofFloor, EnsembleUpdate, Features, KindBasis, KindFloor, MifsConfig, OlsConfig,
    OnsetAlignment, OnsetVelocity, RelocaliseConfig, Variant,
};
pub use dataset::{Dataset, fill_gaps};
pub use error::{Error, Result};
pub use filter::{Filter, PhaseEstimate};
pub use group::{SensorGroup, group_max};
pub use layout::{DofKind, DofLayout, Role};
pub use model::{FORMAT_VERSION, MifsReport, Model, OlsReport, TrainingReport};
