//! Synthetic hug partners: anthropometric specs and their population, an
//! articulated capsule body driven by force- and torque-limited motors in the rapier
//! world, and the behaviours (standard hugs and the paper's edge cases) that drive it.
//!
//! Typical loop, one call per physics step:
//! ```ignore
//! let mut partner = Partner::spawn(&mut world, &spec, StartPose::standard(), &trial)?;
//! loop {
//!     let obs = partner.observe(&world);
//!     partner.act(&mut world, t, &obs);
//!     world.step();
//!     t += world.integration_parameters.dt as f64;
//! }
//! ```

pub mod behaviour;
pub mod body;
pub mod observation;
pub mod population;
pub mod segments;
pub mod spec;
pub mod stats;

mod agent;

pub use agent::{Partner, StartPose, Trial};
pub use behaviour::{Behaviour, GroundTruth, Phase, TrialPlan};
pub use body::{KEYPOINT_COUNT, KEYPOINT_NAMES, SegmentKind, SegmentPose, SegmentShape};
pub use observation::{CONTACT_THRESHOLD_N, Observation, Senses};
pub use population::{Population, sample_population};
pub use spec::{BodySpec, Habits, PartnerSpec, Sex, WrapStyle, read_partners, write_partners};
