//! The demonstration protocol: presets, participants (training and novel) and the
//! list of demos with their seeds.

use std::path::Path;

use serde::{Deserialize, Serialize};
use sim::episode::EpisodeConfig;
use sim::partner::{Behaviour, PartnerSpec, StartPose, sample_population};

use crate::commands::Preset;
use crate::error::{Error, Result};

/// Named RNG stream of the participant sample (from the master seed).
pub const STREAM_PARTICIPANTS: u64 = 0x4745_4e50; // "GENP"
/// Named RNG stream of the per-demo seeds (from the master seed).
pub const STREAM_DEMOS: u64 = 0x4745_4e44; // "GEND"

/// One participant of the protocol.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Participant {
    /// Seen in training (true) or a novel participant kept for online tests (false).
    pub seen: bool,
    /// Demonstrations this participant performs (0 for novel participants).
    pub demos: usize,
    /// Body and habits.
    pub spec: PartnerSpec,
}

/// `DIR/partners.toml`: every participant with its `seen` flag.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParticipantsFile {
    pub participant: Vec<Participant>,
}

/// A whole generation protocol.
#[derive(Debug, Clone, PartialEq)]
pub struct Protocol {
    /// Preset name stored in the manifest.
    pub preset: String,
    /// Master seed.
    pub seed: u64,
    /// Training participants first, then novel ones.
    pub participants: Vec<Participant>,
    /// Episode settings shared by every demo.
    pub episode: EpisodeConfig,
    /// Behaviours cycled through per participant (demo k gets `behaviours[k % len]`).
    pub behaviours: Vec<Behaviour>,
}

/// One planned demonstration.
#[derive(Debug, Clone, PartialEq)]
pub struct DemoPlan {
    /// Position in generation order.
    pub index: usize,
    /// Directory name (`d000`, …).
    pub id: String,
    /// Index into [`Protocol::participants`].
    pub participant: usize,
    pub behaviour: Behaviour,
    /// Episode seed, from (master seed, index) only.
    pub seed: u64,
}

/// Demos per training participant of the paper preset: 150 over 4 participants.
pub const PAPER_DEMOS: [usize; 4] = [38, 38, 37, 37];
/// Training participants and demos each of the quick preset.
pub const QUICK_PARTICIPANTS: usize = 2;
pub const QUICK_DEMOS_EACH: usize = 6;
/// Novel participants sampled by both presets.
pub const NOVEL_PARTICIPANTS: usize = 2;

/// The episode seed of demo `index`: independent of the thread count and of the
/// other demos.
pub fn demo_seed(master: u64, index: usize) -> u64 {
    sim::episode::derive_seed(
        master ^ (index as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15),
        STREAM_DEMOS,
    )
}

impl Protocol {
    /// The preset's protocol. `partners`, if given, replaces the sampled participants:
    /// with 3 or more specs the last two are novel and the others split the preset's
    /// demo count evenly; with 1–2 all are training participants.
    pub fn preset(
        preset: Preset,
        seed: u64,
        partners: Option<Vec<PartnerSpec>>,
    ) -> Result<Protocol> {
        let (counts, mut episode): (Vec<usize>, EpisodeConfig) = match preset {
            Preset::Paper => (PAPER_DEMOS.to_vec(), EpisodeConfig::default()),
            Preset::Quick => {
                // Start closer so each demo is a few seconds shorter.
                let ep = EpisodeConfig {
                    start: StartPose::facing_robot(1.4),
                    ..EpisodeConfig::default()
                };
                (vec![QUICK_DEMOS_EACH; QUICK_PARTICIPANTS], ep)
            }
        };
        episode.record_frames = false;
        let total: usize = counts.iter().sum();
        let participants = match partners {
            None => {
                let n = counts.len() + NOVEL_PARTICIPANTS;
                let specs =
                    sample_population(n, sim::episode::derive_seed(seed, STREAM_PARTICIPANTS))
                        .map_err(|e| Error::arg("participants", e.to_string()))?;
                specs
                    .into_iter()
                    .enumerate()
                    .map(|(i, spec)| Participant {
                        seen: i < counts.len(),
                        demos: counts.get(i).copied().unwrap_or(0),
                        spec,
                    })
                    .collect()
            }
            Some(specs) => {
                if specs.is_empty() {
                    return Err(Error::arg("--partners", "the file lists no partners"));
                }
                let training = if specs.len() >= 3 {
                    specs.len() - NOVEL_PARTICIPANTS
                } else {
                    specs.len()
                };
                specs
                    .into_iter()
                    .enumerate()
                    .map(|(i, spec)| {
                        let demos = if i < training {
                            total / training + usize::from(i < total % training)
                        } else {
                            0
                        };
                        Participant {
                            seen: i < training,
                            demos,
                            spec,
                        }
                    })
                    .collect()
            }
        };
        let p = Protocol {
            preset: preset.as_str().to_string(),
            seed,
            participants,
            episode,
            behaviours: vec![Behaviour::StandardHugLong, Behaviour::StandardHugShort],
        };
        p.validate()?;
        Ok(p)
    }

    /// Checks the participants and the episode settings.
    pub fn validate(&self) -> Result<()> {
        self.episode
            .validate()
            .map_err(|e| Error::arg("episode", e.to_string()))?;
        if self.behaviours.is_empty() {
            return Err(Error::arg("behaviours", "empty"));
        }
        for (i, p) in self.participants.iter().enumerate() {
            p.spec.validate().map_err(|e| {
                Error::arg(format!("participant[{i}] ({})", p.spec.name), e.to_string())
            })?;
            if self.participants[..i]
                .iter()
                .any(|q| q.spec.name == p.spec.name)
            {
                return Err(Error::arg(
                    format!("participant[{i}]"),
                    format!("duplicate name `{}`", p.spec.name),
                ));
            }
        }
        Ok(())
    }

    /// Every demo in generation order: participant by participant.
    pub fn demos(&self) -> Vec<DemoPlan> {
        let mut out = Vec::new();
        for (pi, p) in self.participants.iter().enumerate() {
            for k in 0..p.demos {
                let index = out.len();
                out.push(DemoPlan {
                    index,
                    id: format!("d{index:03}"),
                    participant: pi,
                    behaviour: self.behaviours[k % self.behaviours.len()],
                    seed: demo_seed(self.seed, index),
                });
            }
        }
        out
    }

    /// The participants file content.
    pub fn participants_file(&self) -> ParticipantsFile {
        ParticipantsFile {
            participant: self.participants.clone(),
        }
    }
}

/// Reads `DIR/partners.toml` written by `hugbench generate`.
pub fn read_participants(path: &Path) -> Result<Vec<Participant>> {
    let f: ParticipantsFile = crate::io::read_toml(path)?;
    for (i, p) in f.participant.iter().enumerate() {
        p.spec
            .validate()
            .map_err(|e| Error::invalid(path, format!("participant[{i}].spec"), e.to_string()))?;
    }
    Ok(f.participant)
}
