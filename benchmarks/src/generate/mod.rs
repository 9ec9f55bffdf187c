//! Demonstration generation (`hugbench generate`): the protocol (presets, training and
//! novel participants, demo seeds), the significant-contact criterion, and the
//! parallel, resumable run that writes a `dataset` directory plus `partners.toml`.
//! `--record` also keeps each demo's `sim::record` episode file
//! (`demos/<id>/episode.jsonl`, see `dataset`), which `hugbench render` draws.
//!
//! # Measured (2026-12-15, 2 shared cores, release build)
//!
//! `hugbench generate --preset paper --out /tmp/h2/paper --jobs 2` (default seed):
//! 150 demos, **112 kept, 38 dropped** (paper: 121 of 150) by [`KeepCriterion`]'s
//! defaults — 34 for both arms in contact < 0.5 s, 4 for a peak channel < 25 raw; no
//! demo hit the 30 s limit. Mean demo length 11.7 s (1749 simulated s). 89 CPU s, i.e.
//! **19.6× real time per CPU second**; 153 s wall on 2 cores that other jobs were
//! loading (load average ≈ 6), so the wall figure understates an idle machine.
//! Sparsity of the kept demos (39 869 frames): 67 % of frames have no pad in contact;
//! a frame in contact has 7.2 of 61 pads on average; 46 of 61 pads ever read contact.
//! Fraction of frames with contact per group: hands 0.22–0.23, upper arms 0.16,
//! distal forearms 0.07, proximal forearms 0.03, chest sides 0.03, chest centre
//! 0.005, back sides 0.02–0.03, back centre 0 (never).
//!
//! `cargo bench -p benchmarks --bench generate` (one thread, one standard hug from
//! 2 m, CPU time): 240 Hz with 4 solver iterations (the default) 19.7× real time per
//! core, 2 iterations 33.6×, 1 iteration 53.7×, 120 Hz/4 36.8×, 120 Hz/2 65.6×,
//! 480 Hz/2 18.5×. Steady-squeeze jitter (30 Hz) 0.75 % at 240 Hz/4, 0.69–1.2 % at
//! 240 Hz/2, 2.8 % at 1 iteration, 3.3 % at 120 Hz/4; the mean squeeze grows
//! monotonically with the torque budget in every setting, but its level differs by up
//! to ~25 % between settings with no convergence (even 960 Hz/8 is not monotonic), so
//! the squeeze level is not a converged quantity of the solver. 240 Hz/4 is kept as the
//! default for its lowest jitter at the ≈20× target; `[episode.sim] solver_iterations
//! = 2` buys 1.7× speed for ~0.5 % more jitter with the same hug contact counts.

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
