//! One module per `hugbench` command: each defines its clap `Args` and
//! `run(&Args, &Common) -> anyhow::Result<()>`. Commands whose experiment is not built
//! yet return [`NotBuilt`] (exit status 2) instead of pretending to work.

pub mod generate;
pub mod merge;
pub mod online;
pub mod partners;
pub mod perf;
pub mod render;
pub mod reproduce;
pub mod sensors;
pub mod sweep;
pub mod table1;

/// A command (or part of one) whose experiment does not exist in this build.
#[derive(Debug, thiserror::Error)]
#[error("not built yet ({reason})")]
pub struct NotBuilt {
    /// What is missing.
    pub reason: &'static str,
}

/// The error a placeholder command returns.
pub fn not_built(reason: &'static str) -> anyhow::Error {
    NotBuilt { reason }.into()
}

/// Size of a generated dataset / reproduction.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum Preset {
    /// Small and fast: minutes on 2 cores; what the end-to-end tests run.
    Quick,
    /// The paper's protocol: 4 training participants, 150 demonstrations, 2 novel.
    Paper,
}

impl Preset {
    /// The name as typed and stored in manifests.
    pub fn as_str(self) -> &'static str {
        match self {
            Preset::Quick => "quick",
            Preset::Paper => "paper",
        }
    }
}
