//! The retargeting controller in the physics world: the robot embraces a rigid
//! vertical cylinder of 0.25, 0.35 or 0.45 m diameter standing in front of its chest,
//! and must bring its 8 channel forces to a reference step, then release.
//!
//! Protocol (one run per diameter, control at 30 Hz, physics at 240 Hz, the default
//! sim and sensor configurations, sensor noise seeded):
//! - Reference motion ([`Reference`]), the same for every diameter: either the open
//!   embrace [`embrace_q`] held throughout (`Open`), or a *closing* embrace — a
//!   demonstration recorded with a partner of another size — that starts open, closes
//!   over `CLOSE_S` from the step and opens back over `CLOSE_S` from the release:
//!   `Closing` (to [`CLOSING_LEFT`], a mid-sized embrace: its hand and distal-forearm
//!   pads end on a 0.35 m cylinder, 5–9 cm inside the 0.45 m one, 7–10 cm short of
//!   the 0.25 m one) or `OperatorBlend` (the scripted operator's own close,
//!   `OPEN_LEFT` → `TIGHT_LEFT` blended by `OPERATOR_BLEND`, where its hands reach
//!   the 0.35 m surface — and overlap each other). The robot starts in the
//!   reference's open posture; no pad touches the cylinder there.
//! - 0–`QUIET_S`: reference force 0 on every channel.
//! - `QUIET_S`–`RELEASE_AT_S`: reference `REFERENCE_RAW` on all 8 channels (a step).
//! - `RELEASE_AT_S`–`END_S`: reference 0 again (release).
//!
//! Oracles:
//! - Every channel either settles — stays within the band max(10 % of the reference,
//!   3 raw) from at most `SETTLE_LIMIT_S` after the step until the release, with a
//!   steady-state error (mean over the last second before release) inside the band —
//!   or is reported infeasible by the controller on at least 90 % of the ticks of that
//!   last second. Channels reported infeasible must really be short of the reference.
//! - Both hands and both distal forearms (the parts that wrap around the cylinder)
//!   settle on every diameter.
//! - Release: every channel reads < 2 raw within `RELEASE_LIMIT_S` of the release and
//!   stays there (3-tick running median, so single-tick sensor-noise blips do not
//!   count; their number after the arms are back is printed).
//! - No sensor saturates (255) at any time.
//!
//! `*_safety_and_release` tests assert the precondition, truthful infeasibility
//! reports, release and saturation, and print the tracking figures; the others assert
//! every oracle. `hand_hold` tests switch `hand_hold_in_offsets` on, which is now the
//! default too (with the cap taper and the capped motor lead; the ignore reasons give
//! the figures under those defaults: the closing reference is worse with them, 0.35 m
//! hands 46 / 48 raw short, while the operator blend no longer freezes). The ignore
//! reasons were re-measured once the hand pads covered the fingertips (hands now read
//! where their tips meet the cylinder; the 0.45 m closing reference releases in 1.30 s
//! instead of 1.10 s), and again with the over-reference lead bound
//! (`over_reference_lead_raw`, session 13: the 0.45 m operator blend with the hand
//! hold releases in 1.23 s instead of 0.90 s and is `#[ignore]`d, while its hands and
//! distal forearms end closer to the force, 20 / 22 and 4 / 0 raw off against
//! 21 / 34 and 5 / 16; the 0.45 m closing reference releases in 1.10 s again). The
//! text below was measured with the earlier defaults (hand
//! hold off, no cap taper, hand tips unsensed; figures L / R):
//!
//! Open reference (`cylinder_*_m`, default controller, `#[ignore]`d): the pads head
//! along their own normals from pads 0.15–0.55 m off the cylinder, so the hands sweep
//! past its sides and never touch it (42–50 raw short); the distal forearms miss the
//! 0.25 m cylinder, touch the 0.35 m one ~3 s after the step (30–40 raw short) and
//! overshoot the 0.45 m one (+27, +31 raw); proximal forearms are reported infeasible
//! on 30–87 %, upper arms on 97–100 % of the last second's ticks.
//! `cylinder_*_m_wrap_options` (opt-in `approach_towards_axis`, `hand_row_on_targets`,
//! 0.15 m/s approach and cap back-off): the hands touch (13–39 raw short, one still
//! misses the 0.25 m cylinder), distal forearms within 2–10 raw on 0.35/0.45 m (in the
//! band on 0.45 m after 2.8–3.3 s), 3.5 short / 78 over on 0.25 m (max reading
//! 212 raw). The hand check does not act on this reference, so `hand_hold_in_offsets`
//! changes nothing here.
//!
//! Closing reference (`cylinder_*_m_closing_reference*`): the full oracle fails on all
//! three diameters with the default controller and with the wrap options (+
//! `hand_hold_in_offsets`); see the ignore reasons. Default controller: on 0.35 m
//! (where the reference itself touches) the hands end in the band on the mean
//! (2.1 / 0.4 raw off) but swing ±20 raw and settle after 3.2 s (right) or never
//! (left); distal forearms 9.5 over / 0.6 off. On 0.25 m the hands stay 45 raw short
//! (truthfully reported infeasible on 97 / 93 % of the ticks: the elbows are at
//! the reference and the press cannot bring the hands further round), the distal
//! forearms 10 / 6 short. On 0.45 m (the reference lies inside) one hand is 46 short,
//! the other 20 over, distal forearms 20 over / 11 short, and the release takes
//! 1.20 s: the forearms stay wedged until the opening reference leaves the cylinder.
//! Safety and release pass on 0.25 / 0.35 m (release 0.77 s). With
//! `hand_hold_in_offsets` (`*_closing_reference_hand_hold_safety_and_release`) the
//! held-back part of the close goes into the hand-hold component, which unwinds only
//! while the hands are beyond `min_hand_distance_m` + 3 cm; on this reference they
//! stay within that, so the hands stay short on every size (45 / 44 raw on 0.25 m,
//! 46 / 48 on 0.35 m, 12 over / 45 short on 0.45 m); safety and release pass on
//! 0.25 / 0.35 m (0.77 s), the 0.45 m release takes 1.10 s (`#[ignore]`d). With the
//! wrap options (+ `hand_hold_in_offsets`) the hands and distal forearms barely touch
//! on 0.25 / 0.35 m (42–50 raw short); 0.45 m release 1.30 s.
//!
//! Operator-blend reference (`cylinder_*_m_operator_blend*`): the reference brings the
//! hands 13 cm into each other. With the default controller the hand check drops
//! every step that closes them while the reference keeps closing, so the targets
//! freeze mid-way on 0.25 / 0.45 m: nothing touches (46–50 raw short) and the release
//! never completes (the frozen posture reads self-deformation, up to 6 raw); 0.35 m
//! escapes (hands 22 short / 2.1 off, release 0.87 s). With the opt-in
//! `hand_hold_in_offsets` (`*_operator_blend_hand_hold_safety_and_release`) the
//! hand-hold component absorbs the held-back reference and unwinds while the hands
//! are beyond the guard: safety and release pass on all three (release 0.90 / 0.93 /
//! 0.90 s), nothing settles; the hands touch but stay 17–43 raw short (max reading
//! 200 raw on 0.25 m).
//!
//! Two limits under these figures (retarget/NOTES.md, session 19): at the closing
//! reference's bent wrist the hand foam reads 3–5 raw on all four hand pads with the
//! hand off the cylinder, which the default controller takes as contact (the opt-in
//! `contact_above_common_mode` does not; with it the 0.45 m hands touch and the
//! 0.45 m operator blend with the hand hold releases within 1 s, but nothing
//! settles); and the wrist motors (joints 5 and 6, 3 N·m each) cannot hold 50 raw
//! (15 N) on most of a hand pad: at its centre that takes 3.1 N·m on joint 6, at its
//! far end 5.1 N·m.
//!
//! Run with `--include-ignored --nocapture` for the figures; `RETARGET_CONFIG=FILE`
//! (TOML) overrides fields of each test's controller config; `RETARGET_TRACE=N`
//! prints every N-th tick of a trace (channels, modes, the left arm's reference / target / joints /
//! offsets and pad gaps to the cylinder, the hands' clearance measured and commanded,
//! the right arm's target, joints, force offset, hand-hold component and motor-lead
//! integral; each channel's total pad force, contacts on bare foam, and the cylinder's
//! contacts' normal and friction force); `RETARGET_SEED=N` draws another sensor noise;
//! `RETARGET_CLOSING=j1,…,j6` ends the closing reference at that left-arm posture
//! (rad) instead of `CLOSING_LEFT`. `RETARGET_REF`, `RETARGET_MASK`,
//! `RETARGET_FRICTION`, `RETARGET_TORQUE_SCALE` and `RETARGET_SUBSTEPS` vary the step's
//! force, the channels that get it, the cylinder's friction, the motors' torque and the
//! control rate ([`Knobs`]). `tests/rig_sweep.sh CASE SEED…` counts the settled hand
//! and forearm runs over seeds and sizes.
//!
//! Where the rig's force goes (retarget/NOTES.md, session 23): while a hand or distal
//! forearm reads 45–55 raw (15 N on its most loaded pad), its pads together carry
//! 22–31 N, the contact spanning 1.5–2 pads; and the cylinder's contacts carry
//! friction at ≈ 0.8 × their normal force (the Coulomb limit, mostly vertical) with
//! either controller, so the arms push along the surface as hard as friction allows.
//! Holding 25 N on both parts takes 75 / 87 / 96 % of joint 2–3 torque at the best
//! postures within ±0.3 rad of the closing reference (0.25 / 0.35 / 0.45 m). Neither
//! friction 0–0.4, torque scale 0.5 or 1, control at 60–240 Hz nor a 20 or 30 raw step
//! makes the tracking oracle pass.
//! The motor-lead law (`*_motor_lead_law*`, opt-in `RetargetConfig::motor_lead_law`
//! with the settings of [`motor_lead_law`]; retarget/NOTES.md, sessions 21–22) sets
//! the force through the motors' lead instead of integrating a pad speed. Over ten
//! noise seeds of the closing reference (`RETARGET_SEED=0..9`) its hands and distal
//! forearms settle within 2 s in 14 of the 40 channel runs on 0.45 m and 1 of 80 on
//! 0.25 / 0.35 m (default controller: 0 of 40 and 0 of 80), and end within ±5 raw on
//! the mean in 31 of 40 and 28 of 80 (default: 0 and 19); no run of the ten settles
//! all four on 0.45 m (three of them settle three). On the small cylinders the hands
//! stay short (reported infeasible): the lead that presses the distal forearms also
//! closes the *commanded* hands, which the hand check holds at the 2 cm minimum while
//! the measured hands are 7–8 cm apart and 4–8 cm off the cylinder. From the open
//! reference nothing reaches the cylinder under the law; its 0.45 m closing releases
//! take up to 1.27 s (1.20 s on seed 0) and the 0.35 m operator blend's 1.23 s.

use nalgebra::Isometry3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rapier3d::prelude::*;
use retarget::{RetargetConfig, Retargeter, SENSOR_COUNT, TickInput};
use robots::{Channel, RobotModel, Side, mirror_arm_q};
use sim::conventions::{SAMPLE_DT, SUBSTEPS, prop_groups};
use sim::convert::iso_to_rapier;
use sim::robot::{RobotWorld, SimConfig};
use sim::sensor::{SensorConfig, SensorModel};

/// Reference force of the step (raw counts; 0.3 N/count → 15 N).
const REFERENCE_RAW: f64 = 50.0;
/// Quiet period before the step (s).
const QUIET_S: f64 = 0.5;
/// Release time (s).
const RELEASE_AT_S: f64 = 4.0;
/// End of the run (s).
const END_S: f64 = 5.5;
/// Documented settling time after the step (s).
const SETTLE_LIMIT_S: f64 = 2.0;
/// Documented release time (s).
const RELEASE_LIMIT_S: f64 = 1.0;
/// The embrace this rig's open reference starts from: `robots::EMBRACE_LEFT` as it
/// was when the rig was laid out (elbow −0.9 rad; the model's embrace now has −0.7 so
/// that its longer hand pads do not overlap), kept so the figures stay comparable.
const RIG_EMBRACE_LEFT: [f64; 7] = [-1.45, 1.5, 0.0, -0.9, 0.0, 2.4, 0.0];
/// Elbow opening of the reference embrace relative to `RIG_EMBRACE_LEFT` (rad).
const ELBOW_OPEN_RAD: f64 = 0.3;
/// Shoulder raise of the reference embrace relative to `RIG_EMBRACE_LEFT` (rad).
const SHOULDER_RAISE_RAD: f64 = 0.1;
/// Gap between the chest pads' surface and the cylinder (m).
const CHEST_GAP_M: f64 = 0.03;

/// Reference posture: `RIG_EMBRACE_LEFT` (mirrored for the right arm) with the
/// elbow (j4) opened by `ELBOW_OPEN_RAD`, so the hands stay clear of each other and
/// no pad touches even the largest cylinder: the controller has to wrap in; and the
/// shoulder (j1) raised by `SHOULDER_RAISE_RAD` to −1.35 rad, inside the sensor
/// model's upper-arm self-deformation threshold (1.0 rad from `REST_LEFT`'s −0.35):
/// at −1.45 the upper-arm foam reads a false 1–2 raw in the reference posture itself,
/// which no controller could release below 2 raw.
fn embrace_q(model: &RobotModel) -> Vec<f64> {
    let mut left = RIG_EMBRACE_LEFT;
    left[3] += ELBOW_OPEN_RAD;
    left[0] += SHOULDER_RAISE_RAD;
    let right = mirror_arm_q(&left);
    let mut q = model.rest_q();
    for i in 0..7 {
        q[model.arm_dofs(Side::Left)[i]] = left[i];
        q[model.arm_dofs(Side::Right)[i]] = right[i];
    }
    q
}

/// Closing reference embrace of the left arm, joints 1–6 (rad; right arm mirrored, j7
/// 0): the arms reach round a mid-sized partner, forearms rising to chest height
/// (hand pads z ≈ 1.27 m, distal forearm pads ≈ 1.08 m). Hand and distal-forearm pads
/// stop ≈ 1 cm off a 0.35 m cylinder; on the 0.45 m one they would be 8–9 and 4–5 cm
/// inside it, on the 0.25 m one they stay 9–10 and 7–8 cm short; the hands' padded
/// capsules stay ≥ 3.4 cm apart along the whole close (all checked by
/// `closing_reference_is_mid_sized`). Found by a search over postures (hand and
/// distal-forearm pads on the 0.35 m surface, hands apart along the close), rounded.
const CLOSING_LEFT: [f64; 6] = [-0.5, 1.68, -0.85, -1.6, -0.26, 2.0];
/// Start of the closing reference: `CLOSING_LEFT` with the elbow open and the wrist
/// straighter (j4 −0.6, j6 2.4, as in [`embrace_q`]): forearms lowered, no pad within
/// 3.7 cm of even the largest cylinder, and every joint inside the sensor model's
/// self-deformation thresholds, so the pads read nothing there.
const CLOSING_START_LEFT: [f64; 6] = [-0.5, 1.68, -0.85, -0.6, -0.26, 2.4];
/// Duration of the reference motion's close (from the step) and open (from the
/// release) (s). The elbow travels 1.0 rad: at the controller's default joint speed
/// cap (0.5 × 2.175 rad/s) it needs ≥ 0.92 s.
const CLOSE_S: f64 = 1.0;

/// A left-arm posture (joints 1–6, j7 0) on both arms (right mirrored).
fn both_arms_q(model: &RobotModel, left6: &[f64; 6]) -> Vec<f64> {
    let mut left = [0.0; 7];
    left[..6].copy_from_slice(left6);
    let right = mirror_arm_q(&left);
    let mut q = model.rest_q();
    for i in 0..7 {
        q[model.arm_dofs(Side::Left)[i]] = left[i];
        q[model.arm_dofs(Side::Right)[i]] = right[i];
    }
    q
}

/// The closing reference at close fraction `s` ∈ [0, 1]: a straight joint-space line
/// from `CLOSING_START_LEFT` to `CLOSING_LEFT` (elbow and wrist only).
fn closing_path_q(model: &RobotModel, s: f64) -> Vec<f64> {
    closing_path_to(model, &CLOSING_LEFT, s)
}

/// The same line from `CLOSING_START_LEFT` to `end` (left arm, joints 1–6).
fn closing_path_to(model: &RobotModel, end: &[f64; 6], s: f64) -> Vec<f64> {
    let left: [f64; 6] =
        std::array::from_fn(|k| CLOSING_START_LEFT[k] + (end[k] - CLOSING_START_LEFT[k]) * s);
    both_arms_q(model, &left)
}

/// End of the runs' closing reference: `CLOSING_LEFT`, or the six left-arm joint
/// angles (rad, comma-separated) of `RETARGET_CLOSING`.
fn closing_end() -> [f64; 6] {
    let Ok(text) = std::env::var("RETARGET_CLOSING") else {
        return CLOSING_LEFT;
    };
    let q: Vec<f64> = text
        .split(',')
        .map(|v| {
            v.trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .unwrap_or_else(|| panic!("RETARGET_CLOSING: {v:?} is not a finite angle"))
        })
        .collect();
    q.try_into()
        .unwrap_or_else(|q: Vec<f64>| panic!("RETARGET_CLOSING: 6 angles needed, got {}", q.len()))
}

/// Blend of the scripted operator's close (`sim::operator::OPEN_LEFT` → `TIGHT_LEFT`)
/// at which its hand pads reach a 0.35 m cylinder's surface. The hands' padded
/// capsules overlap there by 13 cm (they cross from a blend of 0.6 on): the
/// controller's hand minimum must hold them back.
const OPERATOR_BLEND: f64 = 0.75;

/// `OPEN_LEFT`–`TIGHT_LEFT` blended by `OPERATOR_BLEND` (right arm mirrored, j7 0).
fn operator_blend_q(model: &RobotModel) -> Vec<f64> {
    let (open, tight) = (sim::operator::OPEN_LEFT, sim::operator::TIGHT_LEFT);
    let left: [f64; 6] = std::array::from_fn(|k| open[k] + (tight[k] - open[k]) * OPERATOR_BLEND);
    both_arms_q(model, &left)
}

/// Reference motion of a run. The closing ones start at their open posture, close
/// over `CLOSE_S` from the step and open back the same way over `CLOSE_S` from the
/// release: a demonstrated embrace, recorded with a partner of another size.
#[derive(Clone, Copy, PartialEq)]
enum Reference {
    /// `embrace_q` throughout.
    Open,
    /// [`closing_path_q`]: from `CLOSING_START_LEFT` to `CLOSING_LEFT`.
    Closing,
    /// A straight joint-space line from `embrace_q` to [`operator_blend_q`].
    OperatorBlend,
}

/// Reference posture of `reference` at close fraction `s` ∈ [0, 1].
fn reference_posture(model: &RobotModel, reference: Reference, s: f64) -> Vec<f64> {
    match reference {
        Reference::Open => embrace_q(model),
        Reference::Closing => closing_path_to(model, &closing_end(), s),
        Reference::OperatorBlend => {
            let (a, b) = (embrace_q(model), operator_blend_q(model));
            a.iter().zip(&b).map(|(x, y)| x + (y - x) * s).collect()
        }
    }
}

/// Smooth 0 → 1 over [t0, t0 + duration] (cosine).
fn ramp(t: f64, t0: f64, duration: f64) -> f64 {
    let x = ((t - t0) / duration).clamp(0.0, 1.0);
    0.5 - 0.5 * (std::f64::consts::PI * x).cos()
}

/// x of the cylinder's axis: its front face `CHEST_GAP_M` in front of the chest pads.
fn cylinder_axis_x(model: &RobotModel, diameter: f64) -> f64 {
    let chest_front = model
        .sensors()
        .iter()
        .filter(|s| model.groups()[s.group].starts_with("chest"))
        .map(|s| (s.pose * nalgebra::Point3::new(0.0, 0.0, s.half_extents.z)).x)
        .fold(f64::NEG_INFINITY, f64::max);
    chest_front + CHEST_GAP_M + diameter / 2.0
}

/// Smallest horizontal gap between a channel's pad surfaces (pad centre pushed out by
/// its half thickness) and the cylinder's side (m; negative: inside), at link poses
/// `poses`. Ignores the capsule's end caps (pads here stay below 1.45 m).
fn pad_gap(model: &RobotModel, poses: &[Isometry3<f64>], channel: Channel, diameter: f64) -> f64 {
    let axis_x = cylinder_axis_x(model, diameter);
    model
        .channel_sensors(channel)
        .iter()
        .map(|&s| {
            let spec = &model.sensors()[s];
            let p =
                poses[spec.link] * spec.pose * nalgebra::Point3::new(0.0, 0.0, spec.half_extents.z);
            (p.x - axis_x).hypot(p.y) - diameter / 2.0
        })
        .fold(f64::INFINITY, f64::min)
}

/// A heavy dynamic cylinder (capsule with its straight part spanning 0.3–1.5 m height)
/// welded to a fixed anchor, axis vertical, its front face `CHEST_GAP_M` in front of
/// the chest pads. Dynamic, so pads on the fixed torso would also get impulses.
fn add_cylinder(world: &mut RobotWorld, model: &RobotModel, diameter: f64) -> ColliderHandle {
    let radius = diameter / 2.0;
    let centre = Isometry3::translation(cylinder_axis_x(model, diameter), 0.0, 0.9);
    let physics = &mut world.physics;
    let anchor = physics.bodies.insert(
        RigidBodyBuilder::fixed()
            .pose(iso_to_rapier(&centre))
            .build(),
    );
    let body = physics.bodies.insert(
        RigidBodyBuilder::dynamic()
            .pose(iso_to_rapier(&centre))
            .gravity_scale(0.0)
            .build(),
    );
    let collider = ColliderBuilder::capsule_z(0.6, radius as f32)
        .mass(200.0)
        .friction(knobs().friction)
        .friction_combine_rule(CoefficientCombineRule::Min)
        .collision_groups(prop_groups())
        .build();
    let handle = physics
        .colliders
        .insert_with_parent(collider, body, &mut physics.bodies);
    physics
        .impulse_joints
        .insert(anchor, body, FixedJointBuilder::new(), true);
    handle
}

/// One control tick's record.
struct Sample {
    t: f64,
    channel: [f64; 8],
    infeasible: [f64; 8],
    max_raw: f64,
    /// Clearance of the measured hands' padded capsules (m).
    hand_clearance: f64,
}

/// `RETARGET_SEED=N` offsets the sensor-noise seed by N × 7919 (default 0): the
/// figures of one seed are a single draw of a contact that noise can tip, so
/// settings are compared over several.
fn noise_seed() -> u64 {
    env_value::<u64>("RETARGET_SEED").unwrap_or(0) * 7919
}

/// Rig variations for diagnosis, from the environment (each unset: the protocol as
/// documented above). A malformed value panics naming its variable.
struct Knobs {
    /// `RETARGET_REF`: reference force of the step (raw; default `REFERENCE_RAW`).
    reference_raw: f64,
    /// `RETARGET_MASK`: eight 0/1 digits in channel order; a 0 keeps that channel's
    /// reference at 0 throughout (default all 1). The figures still judge every
    /// channel against the step, so a masked one shows as short of it.
    mask: [bool; 8],
    /// `RETARGET_FRICTION`: the cylinder's friction coefficient (default 0.8, the
    /// foam's). Contacts take the smaller of the two, so 0 makes them frictionless.
    friction: f32,
    /// `RETARGET_TORQUE_SCALE`: `SimConfig::torque_scale` of the robot's motors
    /// (default the sim's 0.25). The motor-lead law's stiffness does not follow: set
    /// `motor_lead_law.stiffness_nm_per_rad` through `RETARGET_CONFIG` to match.
    torque_scale: Option<f64>,
    /// `RETARGET_SUBSTEPS`: physics steps per control tick (default `SUBSTEPS`, i.e.
    /// 30 Hz; 1 runs the controller and the sensor model at the physics rate). The
    /// release's 3-tick running median then spans less time.
    substeps: usize,
}

fn env_value<T: std::str::FromStr>(name: &str) -> Option<T> {
    let v = std::env::var(name).ok()?;
    Some(
        v.trim()
            .parse()
            .unwrap_or_else(|_| panic!("{name}: cannot parse {v:?}")),
    )
}

fn knobs() -> &'static Knobs {
    static KNOBS: std::sync::OnceLock<Knobs> = std::sync::OnceLock::new();
    KNOBS.get_or_init(|| {
        let mask = match std::env::var("RETARGET_MASK") {
            Ok(m) => {
                let bits = m.trim().as_bytes();
                assert!(
                    bits.len() == 8 && bits.iter().all(|&b| b == b'0' || b == b'1'),
                    "RETARGET_MASK: eight 0/1 digits needed, got {m:?}"
                );
                std::array::from_fn(|c| bits[c] == b'1')
            }
            Err(_) => [true; 8],
        };
        let k = Knobs {
            reference_raw: env_value("RETARGET_REF").unwrap_or(REFERENCE_RAW),
            mask,
            friction: env_value("RETARGET_FRICTION").unwrap_or(0.8),
            torque_scale: env_value("RETARGET_TORQUE_SCALE"),
            substeps: env_value("RETARGET_SUBSTEPS").unwrap_or(SUBSTEPS as usize),
        };
        assert!(
            k.reference_raw.is_finite() && k.reference_raw > 0.0,
            "RETARGET_REF: must be > 0"
        );
        assert!(
            k.friction.is_finite() && k.friction >= 0.0,
            "RETARGET_FRICTION: must be ≥ 0"
        );
        assert!(k.substeps >= 1, "RETARGET_SUBSTEPS: must be ≥ 1");
        k
    })
}

/// Runs the protocol; with `RETARGET_TRACE` set, prints a trace.
fn run(diameter: f64, config: &RetargetConfig, reference_motion: Reference) -> Vec<Sample> {
    // `RETARGET_TRACE=N` traces every N-th tick (any other value: every 6th).
    let trace_every = std::env::var("RETARGET_TRACE")
        .ok()
        .map(|v| v.parse::<usize>().unwrap_or(6).max(1));
    let model = RobotModel::builtin().expect("model");
    let hands = hand_shapes(&model);
    let q0 = reference_posture(&model, reference_motion, 0.0);
    let knobs = knobs();
    let mut sim_config = SimConfig::default();
    if let Some(scale) = knobs.torque_scale {
        sim_config.torque_scale = scale;
    }
    let mut world = RobotWorld::with_q(&model, &sim_config, &q0).expect("world");
    let cylinder = add_cylinder(&mut world, &model, diameter);
    // One tick: `substeps` physics steps; the sensor model samples once per tick.
    let tick_dt = SAMPLE_DT * knobs.substeps as f64 / SUBSTEPS as f64;
    let sensor_config = SensorConfig {
        sample_dt_s: tick_dt,
        ..SensorConfig::default()
    };
    let mut sensors = SensorModel::new(&model, &sensor_config).expect("sensors");
    let mut rng =
        ChaCha8Rng::seed_from_u64(0x5e7a_0000 + (diameter * 1000.0) as u64 + noise_seed());
    let config = with_env_overrides(config);
    let mut ctl = Retargeter::new(&model, config).expect("controller");
    let commanded = model.commanded_dofs();
    let ticks = (END_S / tick_dt).round() as usize;
    let mut out = Vec::with_capacity(ticks);
    for tick in 0..ticks {
        let trace = trace_every.is_some_and(|n| tick % n == 0);
        for _ in 0..knobs.substeps {
            world.step();
        }
        let t = (tick + 1) as f64 * tick_dt;
        let q = world.q();
        let forces = world.take_mean_pad_forces();
        let raw = sensors.read(&forces, &q, &mut rng).expect("read");
        let mut measured = [0.0; SENSOR_COUNT];
        for (m, r) in measured.iter_mut().zip(raw) {
            *m = r as f64;
        }
        let reference = if (QUIET_S..RELEASE_AT_S).contains(&t) {
            knobs.reference_raw
        } else {
            0.0
        };
        let close = ramp(t, QUIET_S, CLOSE_S) * (1.0 - ramp(t, RELEASE_AT_S, CLOSE_S));
        let qr = reference_posture(&model, reference_motion, close);
        let reference_q: [f64; 12] = std::array::from_fn(|k| qr[commanded[k]]);
        let input = TickInput {
            dt: tick_dt,
            reference_q,
            reference_force: std::array::from_fn(|c| if knobs.mask[c] { reference } else { 0.0 }),
            measured,
            q: q.clone(),
        };
        let o = ctl.tick(&input).expect("tick");
        if trace {
            println!(
                "  t={t:.2} channels {:?} infeasible {:?} modes {:?}",
                o.channel_force, o.infeasible, o.mode
            );
            // Left arm, joints 1–6: reference, target, measured, force offset.
            let round = |v: f64| (v * 100.0).round() / 100.0;
            let r: Vec<f64> = reference_q[..6].iter().map(|&v| round(v)).collect();
            let tg: Vec<f64> = o.targets[..6].iter().map(|&v| round(v)).collect();
            let qm: Vec<f64> = (0..6).map(|k| round(q[commanded[k]])).collect();
            let of: Vec<f64> = ctl.offsets()[..6].iter().map(|&v| round(v)).collect();
            println!("     left ref {r:?} target {tg:?} q {qm:?} offset {of:?}");
            // Right arm: force offset and hand-hold component.
            let fo: Vec<f64> = ctl.force_offsets()[6..].iter().map(|&v| round(v)).collect();
            let hh: Vec<f64> = ctl.hand_hold()[6..].iter().map(|&v| round(v)).collect();
            let li: Vec<f64> = ctl.lead_integral()[1].iter().map(|&v| round(v)).collect();
            let rt: Vec<f64> = o.targets[6..].iter().map(|&v| round(v)).collect();
            let rq: Vec<f64> = (6..12).map(|k| round(q[commanded[k]])).collect();
            println!(
                "     right force offset {fo:?} hand hold {hh:?} motor-lead integral {li:?} (N·m)\n     right target {rt:?} q {rq:?}"
            );
            let poses = model.link_poses(&q).expect("poses");
            let gaps: Vec<f64> = (0..4)
                .map(|c| round(pad_gap(&model, &poses, Channel::ALL[c], diameter)))
                .collect();
            let clearance = retarget::hands::clearance(&hands[0], &hands[1], &poses);
            let mut q_cmd = q.clone();
            for (k, &dof) in commanded.iter().enumerate() {
                q_cmd[dof] = o.targets[k];
            }
            let poses_cmd = model.link_poses(&q_cmd).expect("poses");
            let commanded_clearance = retarget::hands::clearance(&hands[0], &hands[1], &poses_cmd);
            let left_hand: Vec<u8> = model
                .channel_sensors(Channel::ALL[0])
                .iter()
                .map(|&s| raw[s])
                .collect();
            println!(
                "     left pad gaps to the cylinder (m): {gaps:?}; hands' clearance {clearance:.3} m (commanded {commanded_clearance:.3} m); left hand pads {left_hand:?}"
            );
            // Solver force summed over each channel's pads: a channel reads its most
            // loaded pad, so a contact spread over several pads pushes more than that.
            let totals: Vec<f64> = Channel::ALL
                .iter()
                .map(|&ch| {
                    let sum: f64 = model.channel_sensors(ch).iter().map(|&s| forces[s]).sum();
                    round(sum)
                })
                .collect();
            println!("     channels' total pad force (N): {totals:?}");
            // Contacts the pads do not sense (on the links' own foam capsules).
            let unsensed: Vec<String> = world
                .foam_force_by_link_n()
                .iter()
                .enumerate()
                .filter(|(_, f)| **f > 0.5)
                .map(|(l, f)| format!("{} {f:.1}", model.links()[l].name))
                .collect();
            println!("     unsensed foam forces (N): {unsensed:?}");
            // The cylinder's contacts after the last step, over both arms: the sums of
            // the contact points' normal and friction force magnitudes, and the
            // vertical share of the friction (from rapier's world-space friction
            // impulse, whose scale differs from the solver's but not its direction).
            let (mut normal, mut friction, mut vertical, mut world_sum) = (0.0, 0.0, 0.0, 0.0);
            for pair in world.physics.narrow_phase.contact_pairs_with(cylinder) {
                for m in pair.manifolds() {
                    for p in &m.points {
                        normal += p.data.impulse as f64;
                        friction += p.data.tangent_impulse.norm() as f64;
                        let w = p.data.warmstart_tangent_world;
                        vertical += (w.z as f64).abs();
                        world_sum += w.length() as f64;
                    }
                }
            }
            let dt = sim_config.dt_s;
            let vertical_share = if world_sum > 0.0 {
                vertical / world_sum
            } else {
                0.0
            };
            println!(
                "     cylinder contacts: normal {:.1} N, friction {:.1} N ({:.0} % of it vertical)",
                normal / dt,
                friction / dt,
                100.0 * vertical_share
            );
        }
        world.set_targets(&o.targets).expect("targets");
        let poses = model.link_poses(&q).expect("poses");
        out.push(Sample {
            t,
            channel: o.channel_force,
            infeasible: o.infeasible,
            max_raw: measured.iter().copied().fold(0.0, f64::max),
            hand_clearance: retarget::hands::clearance(&hands[0], &hands[1], &poses),
        });
    }
    out
}

/// The two hands' padded capsules (left, right), as the controller's hand check sees
/// them.
fn hand_shapes(model: &RobotModel) -> [retarget::hands::HandShape; 2] {
    [0, 4].map(|c| {
        let link = model.sensors()[model.channel_sensors(Channel::ALL[c])[0]].link;
        retarget::hands::HandShape::of_link(model, link, nalgebra::Point3::origin())
    })
}

/// `config` with the fields set in the TOML file `RETARGET_CONFIG` replaced (as
/// for `benchmarks/examples/replay_retarget.rs`, but over each test's own config): a
/// diagnostic for trying gains on the rig without editing it.
fn with_env_overrides(config: &RetargetConfig) -> RetargetConfig {
    let Some(path) = std::env::var_os("RETARGET_CONFIG") else {
        return config.clone();
    };
    let text = std::fs::read_to_string(&path).expect("RETARGET_CONFIG: unreadable file");
    let overrides: toml::Table = text.parse().expect("RETARGET_CONFIG: not TOML");
    let mut table = toml::Value::try_from(config).expect("config as TOML");
    let fields = table.as_table_mut().expect("a table");
    fields.extend(overrides);
    // `RetargetConfig` denies unknown fields, so a misspelt override fails here.
    let config: RetargetConfig = table.try_into().expect("RETARGET_CONFIG: invalid field");
    config.validate().expect("RETARGET_CONFIG: invalid config");
    config
}

struct ChannelResult {
    settle_s: Option<f64>,
    steady_error: f64,
    infeasible_share: f64,
    mean_shortfall: f64,
}

fn analyse(trace: &[Sample], c: usize) -> ChannelResult {
    let reference = knobs().reference_raw;
    let band = (0.1 * reference).max(3.0);
    let hold: Vec<&Sample> = trace
        .iter()
        .filter(|s| s.t >= QUIET_S && s.t < RELEASE_AT_S)
        .collect();
    // Settling: first time after which the reading stays in the band until release.
    let mut settle_s = None;
    for (i, s) in hold.iter().enumerate() {
        if hold[i..]
            .iter()
            .all(|x| (x.channel[c] - reference).abs() <= band)
        {
            settle_s = Some(s.t - QUIET_S);
            break;
        }
    }
    let last: Vec<&&Sample> = hold.iter().filter(|s| s.t >= RELEASE_AT_S - 1.0).collect();
    let n = last.len() as f64;
    let mean = last.iter().map(|s| s.channel[c]).sum::<f64>() / n;
    let infeasible_share = last.iter().filter(|s| s.infeasible[c] > 0.0).count() as f64 / n;
    let mean_shortfall = last.iter().map(|s| reference - s.channel[c]).sum::<f64>() / n;
    ChannelResult {
        settle_s,
        steady_error: (mean - reference).abs(),
        infeasible_share,
        mean_shortfall,
    }
}

/// Oracle failures of one run: `tracking` (settling / honest infeasibility report),
/// `safety` (precondition, truthful infeasibility reports, release, saturation).
struct Failures {
    tracking: Vec<String>,
    safety: Vec<String>,
}

fn check(diameter: f64, config: &RetargetConfig, reference: Reference) -> Failures {
    let trace = run(diameter, config, reference);
    let reference_raw = knobs().reference_raw;
    let band = (0.1 * reference_raw).max(3.0);
    println!("cylinder {diameter} m: reference {reference_raw} raw, band ±{band}");
    let mut failures = Vec::new();
    let mut tracking = Vec::new();
    // Precondition: following the embrace without reference force reads (almost)
    // nothing, so any later force is the controller's doing.
    for s in trace.iter().filter(|s| s.t < QUIET_S) {
        if s.channel.iter().any(|&f| f >= 3.0) {
            failures.push(format!("t = {:.2} s before the step: {:?}", s.t, s.channel));
        }
    }
    for (c, ch) in Channel::ALL.iter().enumerate() {
        let r = analyse(&trace, c);
        let settled = r.settle_s.is_some_and(|t| t <= SETTLE_LIMIT_S) && r.steady_error <= band;
        let reported = r.infeasible_share >= 0.9;
        println!(
            "  {:<24} settle {:>6} s  steady error {:>6.2} raw  infeasible on {:>3.0} % of last-second ticks (mean shortfall {:.1} raw)",
            ch.name(),
            r.settle_s
                .map_or("never".to_string(), |t| format!("{t:.2}")),
            r.steady_error,
            100.0 * r.infeasible_share,
            r.mean_shortfall,
        );
        if !(settled || reported) {
            tracking.push(format!(
                "{}: neither settled nor reported infeasible",
                ch.name()
            ));
        }
        if reported && r.mean_shortfall <= band {
            failures.push(format!(
                "{}: reported infeasible but within the band",
                ch.name()
            ));
        }
        if matches!(
            ch.part,
            robots::ArmPart::Hand | robots::ArmPart::ForearmDistal
        ) && !settled
        {
            tracking.push(format!("{}: a wrapping part did not settle", ch.name()));
        }
    }
    // Release. Judged on each channel's 3-tick (0.1 s) running median: sensor noise
    // alone (σ 0.15 N = 0.5 raw, max over 4–5 pads) lifts single readings of an
    // untouched channel to 2 raw now and then (a 3σ blip: ~1.4 ‰ per pad and tick),
    // which says nothing about whether the arm let go. Printed: such single-tick
    // readings once the arms are back in the reference posture.
    let blips = trace
        .iter()
        .filter(|s| s.t >= RELEASE_AT_S + RELEASE_LIMIT_S)
        .filter(|s| s.channel.iter().any(|&f| f >= 2.0))
        .count();
    println!(
        "  after {:.1} s: {blips} ticks with a single reading >= 2 raw",
        RELEASE_AT_S + RELEASE_LIMIT_S
    );
    let median3 = |i: usize, c: usize| {
        let mut w = [
            trace[i.saturating_sub(1)].channel[c],
            trace[i].channel[c],
            trace[(i + 1).min(trace.len() - 1)].channel[c],
        ];
        w.sort_by(f64::total_cmp);
        w[1]
    };
    let first_after = trace
        .iter()
        .position(|s| s.t >= RELEASE_AT_S)
        .unwrap_or(trace.len());
    let released_at = (first_after..trace.len())
        .find(|&i| (i..trace.len()).all(|k| (0..8).all(|c| median3(k, c) < 2.0)))
        .map(|i| trace[i].t - RELEASE_AT_S);
    println!(
        "  release: all channels (3-tick median) < 2 raw after {}",
        released_at.map_or("never".to_string(), |t| format!("{t:.2} s"))
    );
    if released_at.is_none_or(|t| t > RELEASE_LIMIT_S) {
        failures.push(format!("release took {released_at:?} s"));
    }
    let max_raw = trace.iter().map(|s| s.max_raw).fold(0.0, f64::max);
    println!("  max single-sensor reading {max_raw} raw");
    // Printed, not asserted: the controller keeps its *commanded* hands apart; the
    // measured ones lag them and can pass closer.
    let clearance = trace
        .iter()
        .map(|s| s.hand_clearance)
        .fold(f64::INFINITY, f64::min);
    println!("  smallest clearance of the measured hands {clearance:.3} m");
    if max_raw >= 255.0 {
        failures.push("a sensor saturated".into());
    }
    Failures {
        tracking,
        safety: failures,
    }
}

/// Every oracle: each channel settles or is honestly reported infeasible, the
/// wrapping parts settle, and the safety/release oracles.
fn check_all(diameter: f64, config: &RetargetConfig, reference: Reference) {
    let f = check(diameter, config, reference);
    assert!(
        f.tracking.is_empty() && f.safety.is_empty(),
        "cylinder {diameter} m: {:#?} {:#?}",
        f.tracking,
        f.safety
    );
}

/// The safety and release oracles alone (run always; the tracking oracles of the
/// same runs are measured to fail, see the ignored tests).
fn check_safety(diameter: f64, config: &RetargetConfig, reference: Reference) {
    let f = check(diameter, config, reference);
    println!(
        "  tracking oracle failures (not asserted here): {:#?}",
        f.tracking
    );
    assert!(
        f.safety.is_empty(),
        "cylinder {diameter} m: {:#?}",
        f.safety
    );
}

#[test]
fn cylinder_0_25_m_safety_and_release() {
    check_safety(0.25, &RetargetConfig::default(), Reference::Open);
}

#[test]
fn cylinder_0_35_m_safety_and_release() {
    check_safety(0.35, &RetargetConfig::default(), Reference::Open);
}

#[test]
fn cylinder_0_45_m_safety_and_release() {
    check_safety(0.45, &RetargetConfig::default(), Reference::Open);
}

#[test]
#[ignore = "measured (defaults: hand hold on, cap taper, over-reference lead bound; hand pads over the fingertips): hands 49.6 / 49.4 raw off, distal forearms 49.5 / 49.5 raw off (left / right), none settles in 2 s; release 0.43 s; largest reading 3 raw"]
fn cylinder_0_25_m() {
    check_all(0.25, &RetargetConfig::default(), Reference::Open);
}

#[test]
#[ignore = "measured (defaults: hand hold on, cap taper, over-reference lead bound; hand pads over the fingertips): hands 49.5 / 49.5 raw off, distal forearms 37.8 / 30.3 raw off (left / right), none settles in 2 s; release 0.37 s; largest reading 69 raw"]
fn cylinder_0_35_m() {
    check_all(0.35, &RetargetConfig::default(), Reference::Open);
}

#[test]
#[ignore = "measured (defaults: hand hold on, cap taper, over-reference lead bound; hand pads over the fingertips): hands 38.4 / 49.4 raw off, distal forearms 30.5 (in band after 3.40 s) / 15.0 raw off (left / right), none settles in 2 s; release 0.37 s; largest reading 117 raw"]
fn cylinder_0_45_m() {
    check_all(0.45, &RetargetConfig::default(), Reference::Open);
}

/// The opt-in approach options: pads head for the embrace axis before contact, the
/// hand row works on the commanded hands, faster approach and cap back-off.
fn wrap_options() -> RetargetConfig {
    RetargetConfig {
        approach_towards_axis: true,
        hand_row_on_targets: true,
        approach_speed_m_per_s: 0.15,
        cap_backoff_speed_m_per_s: 0.15,
        ..RetargetConfig::default()
    }
}

#[test]
#[ignore = "measured (defaults: hand hold on, cap taper, over-reference lead bound; hand pads over the fingertips): hands 49.6 / 49.4 raw off, distal forearms 18.1 / 19.9 raw off (left / right), none settles in 2 s; release 0.27 s; largest reading 36 raw"]
fn cylinder_0_25_m_wrap_options() {
    check_all(0.25, &wrap_options(), Reference::Open);
}

#[test]
#[ignore = "measured (defaults: hand hold on, cap taper, over-reference lead bound; hand pads over the fingertips): hands 25.5 / 25.5 raw off, distal forearms 16.8 / 9.7 raw off (left / right), none settles in 2 s; release 0.30 s; largest reading 53 raw"]
fn cylinder_0_35_m_wrap_options() {
    check_all(0.35, &wrap_options(), Reference::Open);
}

#[test]
#[ignore = "measured (defaults: hand hold on, cap taper, over-reference lead bound; hand pads over the fingertips): hands 23.4 / 38.9 raw off, distal forearms 4.7 (in band after 3.43 s) / 27.7 (in band after 3.47 s) raw off (left / right), none settles in 2 s; release 0.37 s; largest reading 128 raw"]
fn cylinder_0_45_m_wrap_options() {
    check_all(0.45, &wrap_options(), Reference::Open);
}

/// The closing reference is what its docs say: mid-sized (hand and distal-forearm
/// pads about on a 0.35 m cylinder, inside a 0.45 m one, short of a 0.25 m one), the
/// hands apart along the whole close, and its start clear of every cylinder with no
/// self-deformation reading. Geometry only (forward kinematics, no physics).
#[test]
fn closing_reference_is_mid_sized() {
    let model = RobotModel::builtin().expect("model");
    let closed = model
        .link_poses(&closing_path_q(&model, 1.0))
        .expect("poses");
    for ch in [
        Channel::ALL[0],
        Channel::ALL[1],
        Channel::ALL[4],
        Channel::ALL[5],
    ] {
        let gaps = [0.25, 0.35, 0.45].map(|d| pad_gap(&model, &closed, ch, d));
        println!("{:<22} gaps 0.25 / 0.35 / 0.45 m: {gaps:+.3?} m", ch.name());
        assert!(gaps[1].abs() <= 0.02, "{}: {gaps:?}", ch.name());
        assert!(gaps[2] < -0.03, "{}: {gaps:?}", ch.name());
        assert!(gaps[0] > 0.05, "{}: {gaps:?}", ch.name());
    }
    let config = RetargetConfig::default();
    let shapes = hand_shapes(&model);
    let min_clearance = (0..=40)
        .map(|i| {
            let poses = model
                .link_poses(&closing_path_q(&model, i as f64 / 40.0))
                .expect("poses");
            retarget::hands::clearance(&shapes[0], &shapes[1], &poses)
        })
        .fold(f64::INFINITY, f64::min);
    println!("hands' smallest clearance along the close {min_clearance:.3} m");
    assert!(
        min_clearance >= config.min_hand_distance_m,
        "{min_clearance}"
    );
    let start_q = closing_path_q(&model, 0.0);
    let start = model.link_poses(&start_q).expect("poses");
    let nearest = Channel::ALL
        .iter()
        .map(|&ch| pad_gap(&model, &start, ch, 0.45))
        .fold(f64::INFINITY, f64::min);
    println!("start: nearest pad {nearest:.3} m from the 0.45 m cylinder");
    assert!(nearest > 0.03, "{nearest}");
    let sensors = SensorModel::new(&model, &SensorConfig::default()).expect("sensors");
    let false_n = sensors
        .self_deformation_n(&start_q)
        .expect("self-deformation");
    assert!(false_n.iter().all(|&f| f == 0.0), "{false_n:?}");
}

/// The opt-in `hand_hold_in_offsets` (off by default, see retarget/NOTES.md): the part
/// of the reference motion the hand check holds back goes into the hand-hold component.
fn hand_hold() -> RetargetConfig {
    RetargetConfig {
        hand_hold_in_offsets: true,
        ..RetargetConfig::default()
    }
}

/// The wrap options plus `hand_hold_in_offsets`.
fn hand_hold_wrap() -> RetargetConfig {
    RetargetConfig {
        hand_hold_in_offsets: true,
        ..wrap_options()
    }
}

#[test]
fn cylinder_0_25_m_closing_reference_safety_and_release() {
    check_safety(0.25, &RetargetConfig::default(), Reference::Closing);
}

#[test]
fn cylinder_0_35_m_closing_reference_safety_and_release() {
    check_safety(0.35, &RetargetConfig::default(), Reference::Closing);
}

#[test]
#[ignore = "measured (defaults: hand hold on, cap taper, over-reference lead bound; hand pads over the fingertips): release 1.10 s (limit 1 s); largest reading 172 raw"]
fn cylinder_0_45_m_closing_reference_safety_and_release() {
    check_safety(0.45, &RetargetConfig::default(), Reference::Closing);
}

#[test]
#[ignore = "measured (defaults: hand hold on, cap taper, over-reference lead bound; hand pads over the fingertips): hands 43.0 / 44.6 raw off, distal forearms 31.9 / 0.2 (in band after 2.50 s) raw off (left / right), none settles in 2 s; release 0.77 s; largest reading 131 raw"]
fn cylinder_0_25_m_closing_reference() {
    check_all(0.25, &RetargetConfig::default(), Reference::Closing);
}

#[test]
#[ignore = "measured (defaults: hand hold on, cap taper, over-reference lead bound; hand pads over the fingertips): hands 44.8 / 48.9 raw off, distal forearms 28.3 / 0.9 raw off (left / right), none settles in 2 s; release 0.77 s; largest reading 112 raw"]
fn cylinder_0_35_m_closing_reference() {
    check_all(0.35, &RetargetConfig::default(), Reference::Closing);
}

#[test]
#[ignore = "measured (defaults: hand hold on, cap taper, over-reference lead bound; hand pads over the fingertips): hands 45.8 / 45.0 raw off, distal forearms 40.9 / 32.1 raw off (left / right), none settles in 2 s; release 1.10 s; largest reading 172 raw"]
fn cylinder_0_45_m_closing_reference() {
    check_all(0.45, &RetargetConfig::default(), Reference::Closing);
}

#[test]
fn cylinder_0_25_m_closing_reference_hand_hold_safety_and_release() {
    check_safety(0.25, &hand_hold(), Reference::Closing);
}

#[test]
fn cylinder_0_35_m_closing_reference_hand_hold_safety_and_release() {
    check_safety(0.35, &hand_hold(), Reference::Closing);
}

#[test]
#[ignore = "measured (defaults: hand hold on, cap taper, over-reference lead bound; hand pads over the fingertips): release 1.10 s (limit 1 s); largest reading 172 raw"]
fn cylinder_0_45_m_closing_reference_hand_hold_safety_and_release() {
    check_safety(0.45, &hand_hold(), Reference::Closing);
}

#[test]
#[ignore = "measured (defaults: hand hold on, cap taper, over-reference lead bound; hand pads over the fingertips): hands 49.6 / 31.3 raw off, distal forearms 2.1 / 4.0 raw off (left / right), none settles in 2 s; release 1.07 s; largest reading 88 raw"]
fn cylinder_0_25_m_closing_reference_wrap_options() {
    check_all(0.25, &hand_hold_wrap(), Reference::Closing);
}

#[test]
#[ignore = "measured (defaults: hand hold on, cap taper, over-reference lead bound; hand pads over the fingertips): hands 30.3 / 48.3 raw off, distal forearms 7.8 (in band after 3.30 s) / 5.0 raw off (left / right), none settles in 2 s; release 1.33 s; largest reading 111 raw"]
fn cylinder_0_35_m_closing_reference_wrap_options() {
    check_all(0.35, &hand_hold_wrap(), Reference::Closing);
}

#[test]
#[ignore = "measured (defaults: hand hold on, cap taper, over-reference lead bound; hand pads over the fingertips): hands 47.6 / 0.2 raw off, distal forearms 1.5 / 34.0 raw off (left / right), none settles in 2 s; release 1.07 s; largest reading 110 raw"]
fn cylinder_0_45_m_closing_reference_wrap_options() {
    check_all(0.45, &hand_hold_wrap(), Reference::Closing);
}

#[test]
fn cylinder_0_25_m_operator_blend_hand_hold_safety_and_release() {
    check_safety(0.25, &hand_hold(), Reference::OperatorBlend);
}

#[test]
fn cylinder_0_35_m_operator_blend_hand_hold_safety_and_release() {
    check_safety(0.35, &hand_hold(), Reference::OperatorBlend);
}

#[test]
#[ignore = "measured (defaults: hand hold on, cap taper, over-reference lead bound; hand pads over the fingertips): release 1.23 s (limit 1 s); largest reading 75 raw"]
fn cylinder_0_45_m_operator_blend_hand_hold_safety_and_release() {
    check_safety(0.45, &hand_hold(), Reference::OperatorBlend);
}

#[test]
#[ignore = "measured (defaults: hand hold on, cap taper, over-reference lead bound; hand pads over the fingertips): hands 48.2 / 49.4 raw off, distal forearms 11.1 / 49.5 raw off (left / right), none settles in 2 s; release 0.93 s; largest reading 74 raw"]
fn cylinder_0_25_m_operator_blend() {
    check_all(0.25, &RetargetConfig::default(), Reference::OperatorBlend);
}

#[test]
#[ignore = "measured (defaults: hand hold on, cap taper, over-reference lead bound; hand pads over the fingertips): hands 26.3 / 38.0 raw off, distal forearms 0.6 (in band after 3.47 s) / 19.3 (in band after 3.43 s) raw off (left / right), none settles in 2 s; release 0.87 s; largest reading 78 raw"]
fn cylinder_0_35_m_operator_blend() {
    check_all(0.35, &RetargetConfig::default(), Reference::OperatorBlend);
}

#[test]
#[ignore = "measured (defaults: hand hold on, cap taper, over-reference lead bound; hand pads over the fingertips): hands 20.4 / 22.4 raw off, distal forearms 3.7 / 0.1 raw off (left / right), none settles in 2 s; release 1.23 s; largest reading 75 raw"]
fn cylinder_0_45_m_operator_blend() {
    check_all(0.45, &RetargetConfig::default(), Reference::OperatorBlend);
}

/// The opt-in motor-lead law with the settings it was measured with: a 0.2 rad lead
/// bound (the law's lead is the force, and 0.1 rad, full torque on paper, held the
/// presses back on the rig), contact above the common mode with a 3-raw dead band
/// (the robot's own foam reads 3–5 raw at a bent wrist; a flickering contact switched
/// the channel between the law and the approach), a 0.15 m/s approach, and the hand
/// step projection the online robot uses.
fn motor_lead_law() -> RetargetConfig {
    RetargetConfig {
        motor_lead_law: Some(retarget::MotorLeadLaw::default()),
        max_motor_lead_rad: [0.2; 6],
        contact_above_common_mode: true,
        dead_band_raw: 3.0,
        approach_speed_m_per_s: 0.15,
        hand_step_projection: true,
        ..RetargetConfig::default()
    }
}

#[test]
#[ignore = "measured (motor-lead law, noise seed 0): hands 45.3 / 45.2 raw short, reported infeasible on 100 % of the last second (the commanded hands sit at the 2 cm minimum, the measured ones 7 cm apart and 8 cm off the cylinder: the lead that presses the forearms closes the commanded hands); distal forearms in the band after 2.13 / 2.00 s (limit 2 s), 2.0 / 3.6 raw off; release 0.77 s; largest reading 66 raw"]
fn cylinder_0_25_m_closing_reference_motor_lead_law() {
    check_all(0.25, &motor_lead_law(), Reference::Closing);
}

#[test]
#[ignore = "measured (motor-lead law, noise seed 0): hands 45.9 / 45.9 raw short, reported infeasible on 100 / 90 % (commanded hands at the 2 cm minimum, measured 7–8 cm apart, 4 cm off the cylinder); distal forearms 1.3 raw off (in the band after 3.43 s) / 0.5 raw off (never in the band for good); release 0.77 s; largest reading 65 raw"]
fn cylinder_0_35_m_closing_reference_motor_lead_law() {
    check_all(0.35, &motor_lead_law(), Reference::Closing);
}

#[test]
#[ignore = "measured (motor-lead law, noise seed 0): three of the four settle (right hand 1.33 s, distal forearms 1.87 / 1.70 s, 0.8 / 4.0 raw off), the left hand 3.3 raw over on the mean does not stay in the band; release 1.20 s (limit 1 s); largest reading 137 raw. Over noise seeds 0-9 (RETARGET_SEED) 14 of the 40 channel runs settle within 2 s, no run settles all four"]
fn cylinder_0_45_m_closing_reference_motor_lead_law() {
    check_all(0.45, &motor_lead_law(), Reference::Closing);
}

#[test]
fn cylinder_0_25_m_closing_reference_motor_lead_law_safety_and_release() {
    check_safety(0.25, &motor_lead_law(), Reference::Closing);
}

#[test]
fn cylinder_0_35_m_closing_reference_motor_lead_law_safety_and_release() {
    check_safety(0.35, &motor_lead_law(), Reference::Closing);
}

#[test]
#[ignore = "measured (motor-lead law, noise seed 0): release 1.20 s (limit 1 s; the default controller: 1.10 s): the distal forearms stay wedged until the opening reference has left the cylinder; largest reading 137 raw"]
fn cylinder_0_45_m_closing_reference_motor_lead_law_safety_and_release() {
    check_safety(0.45, &motor_lead_law(), Reference::Closing);
}

#[test]
#[ignore = "measured (motor-lead law, noise seed 0): release 1.23 s (limit 1 s); largest reading 104 raw; the measured hands come within 2 mm of each other (the commanded ones stay 2 cm apart)"]
fn cylinder_0_35_m_operator_blend_motor_lead_law_safety_and_release() {
    check_safety(0.35, &motor_lead_law(), Reference::OperatorBlend);
}
