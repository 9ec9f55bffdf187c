//! Ensemble Bayesian Interaction Primitives (eBIP) with OLS basis selection, MIFS sensor
//! selection and sensor grouping — physics-free, for any multi-DoF time series.
//!
//! Pipeline of [`BipConfig::fit`]:
//! 1. sensor features: all input-force DoFs, a MIFS selection ([`mi`]) or group maxima
//!    ([`group_max`]), giving the model layout;
//! 2. bases: a uniform Gaussian basis per DoF, or for force DoFs an OLS-chosen one ([`ols`]);
//! 3. ridge least-squares weights per demo and DoF; R = per-DoF reconstruction MSE + floor;
//! 4. the initial ensemble x_j = [0, 1/(T_j − 1), w_j], one member per demo.
//!
//! [`Filter::update`] runs the ensemble filter ([`enkf`]) on raw samples (NaN = missing);
//! [`Filter::predict`] returns h(mean state) at φ̂ + look-ahead.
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

pub use basis::GaussianBasis;
pub use config::{BipConfig, Features, KindBasis, MifsConfig, OlsConfig, Variant};
pub use dataset::{Dataset, fill_gaps};
pub use error::{Error, Result};
pub use filter::{Filter, PhaseEstimate};
pub use group::{SensorGroup, group_max};
pub use layout::{DofKind, DofLayout, Role};
pub use model::{FORMAT_VERSION, MifsReport, Model, OlsReport, TrainingReport};
