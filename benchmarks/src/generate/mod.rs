//! Demonstration generation (`hugbench generate`): the protocol (presets, training and
//! novel participants, demo seeds), the significant-contact criterion, and the
//! parallel, resumable run that writes a `dataset` directory plus `partners.toml`.

pub mod criterion;
pub mod protocol;
pub mod run;

pub use criterion::KeepCriterion;
pub use protocol::{
    DemoPlan, Participant, ParticipantsFile, Protocol, demo_seed, read_participants,
};
pub use run::{
    GENERATOR_VERSION, GenerateOptions, GenerateReport, PARTICIPANTS_FILE, demo_record, dof_names,
    generate, generate_with,
};
