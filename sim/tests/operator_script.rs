//! The scripted operator without physics: scripted observations in, decisions out.
//! Oracles: the reaction delay between cue and action, forces only while squeezing,
//! release on a pressure drop, seeded style and noise.

use robots::{Channel, RobotModel};
use sim::camera::Keypoint;
use sim::conventions::SAMPLE_DT;
use sim::episode::{Controller, FrameObs};
use sim::operator::{OPEN_LEFT, OperatorConfig, OperatorPhase, ScriptedOperator};

fn obs(model: &RobotModel, frame: usize, distance: f64, sensors: [u8; 61]) -> FrameObs {
    FrameObs {
        frame,
        t_s: (frame + 1) as f64 * SAMPLE_DT,
        dt_s: SAMPLE_DT,
        keypoints: [Keypoint::MISSING; 8],
        pose: [0.0; 16],
        sensors,
        q: model.rest_q(),
        partner_distance_m: Some(distance),
    }
}

fn indices(model: &RobotModel, prefix: &str) -> Vec<usize> {
    let g = model.groups();
    (0..61)
        .filter(|&i| g[model.sensors()[i].group].starts_with(prefix))
        .collect()
}

/// A scripted partner: approaches from 2.0 m at 0.5 m/s to 0.3 m, presses the chest and
/// back with `press` raw from 4 s to 7 s, then backs away. Arm pads read 40 once the
/// operator is squeezing or closing.
fn script(
    model: &RobotModel,
    op: &mut ScriptedOperator,
    seconds: f64,
    press: u8,
) -> Vec<(f64, OperatorPhase, [f64; 8], [f64; 12])> {
    scripted(model, op, seconds, (4.0..7.0, press), 7.0)
}

/// A partner who walks in from 2.0 m at 0.5 m/s to 0.3 m and stays until `leave_s`,
/// then backs away at 0.5 m/s; its chest and back read `press.1` raw over `press.0`.
/// Arm pads read 40 while the operator closes or squeezes, until 0.2 s after `leave_s`.
fn scripted(
    model: &RobotModel,
    op: &mut ScriptedOperator,
    seconds: f64,
    press: (std::ops::Range<f64>, u8),
    leave_s: f64,
) -> Vec<(f64, OperatorPhase, [f64; 8], [f64; 12])> {
    let chest = indices(model, "chest");
    let back = indices(model, "back");
    let arms: Vec<usize> = Channel::ALL
        .iter()
        .flat_map(|c| model.channel_sensors(*c))
        .collect();
    let mut out = Vec::new();
    let frames = (seconds / SAMPLE_DT) as usize;
    for k in 0..frames {
        let t = (k + 1) as f64 * SAMPLE_DT;
        let d = if t < leave_s {
            (2.0 - 0.5 * t).max(0.3)
        } else {
            0.3 + 0.5 * (t - leave_s)
        };
        let mut s = [0u8; 61];
        if press.0.contains(&t) {
            for &i in chest.iter().chain(&back) {
                s[i] = press.1;
            }
        }
        if matches!(
            op.phase(),
            OperatorPhase::Closing | OperatorPhase::Squeezing
        ) && t < leave_s + 0.2
        {
            for &i in &arms {
                s[i] = 40;
            }
        }
        let cmd = op.tick(&obs(model, k, d, s)).expect("tick");
        out.push((t, op.phase(), cmd.reference_force, cmd.reference_q));
    }
    out
}

#[test]
fn cues_are_answered_after_the_reaction_delay() {
    let model = RobotModel::builtin().expect("model");
    let cfg = OperatorConfig {
        style_spread: 0.0,
        ..OperatorConfig::default()
    };
    let mut op = ScriptedOperator::new(&model, &cfg, 5).expect("operator");
    let trace = script(&model, &mut op, 10.0, 60);
    let ev = *op.events();
    // At 0.5 m/s the partner has come 5 cm closer (APPROACH_M) after 0.1 s, and is
    // below 1.9 m from t = 0.2 s: the raise follows one reaction delay later.
    let raise = ev.raise_s.expect("raises");
    assert!(
        (raise - (0.2 + cfg.reaction_delay_s)).abs() <= 2.0 * SAMPLE_DT,
        "raise at {raise}"
    );
    // The partner stops at 0.3 m at t = 3.4 s (inside close_distance_m): after 0.2 s
    // standing still plus one reaction delay the operator closes (before the body
    // contact at 4 s would have cued it).
    let close = ev.close_s.expect("closes");
    let want = 3.4 + 0.2 + cfg.reaction_delay_s;
    assert!(
        (close - want).abs() <= 2.0 * SAMPLE_DT,
        "close at {close}, want {want}"
    );
    let squeeze = ev.squeeze_s.expect("squeezes");
    // Pressure drops at 7 s → release after the smoothing and the delay, within 1 s.
    let release = ev.release_s.expect("releases");
    assert!(release > 7.0 && release < 8.0, "release at {release}");
    assert!(ev.done_s.is_some_and(|d| d > release));
    // No force before squeezing; forces during the hold; none after release + 1 s.
    for (t, _, f, _) in &trace {
        let max = f.iter().cloned().fold(0.0, f64::max);
        if *t < squeeze {
            assert_eq!(max, 0.0, "force {max} at {t} before squeezing");
        }
        if *t > release + 1.0 {
            assert!(max < 0.5, "force {max} at {t} after release");
        }
        assert!(max <= cfg.max_force_raw);
    }
    let hold: Vec<f64> = trace
        .iter()
        .filter(|x| x.0 > squeeze + 1.0 && x.0 < 7.0)
        .map(|x| x.2[0])
        .collect();
    assert!(
        !hold.is_empty() && hold.iter().all(|&f| f > 0.5 * cfg.base_force_raw),
        "hold forces {hold:?}"
    );
    // Arms open (the open posture) before contact, back at rest at the end.
    let before = trace.iter().find(|x| x.0 > 3.5).expect("frame");
    assert!(
        (before.3[0] - OPEN_LEFT[0]).abs() < 1e-9,
        "left j1 {} before contact",
        before.3[0]
    );
    let rest = model.rest_q();
    let last = trace.last().expect("frames").3;
    let l1 = model.arm_dofs(robots::Side::Left)[0];
    assert!((last[0] - rest[l1]).abs() < 1e-9);
}

#[test]
fn harder_partner_pressure_gets_a_harder_squeeze() {
    let model = RobotModel::builtin().expect("model");
    let cfg = OperatorConfig {
        style_spread: 0.0,
        force_noise_raw: 0.0,
        ..OperatorConfig::default()
    };
    let mean_hold = |press: u8| {
        let mut op = ScriptedOperator::new(&model, &cfg, 5).expect("operator");
        let trace = script(&model, &mut op, 7.0, press);
        let v: Vec<f64> = trace
            .iter()
            .filter(|x| x.0 > 6.0 && x.0 < 7.0)
            .map(|x| x.2[1])
            .collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    let (soft, hard) = (mean_hold(20), mean_hold(100));
    // Oracle: the steady reference is style · (base + gain · P); with unit style the
    // difference is gain · ΔP · weight (forearm distal weight 1.0), after smoothing.
    let want = cfg.match_gain * 80.0 * cfg.channel_weights[1];
    assert!(
        (hard - soft - want).abs() < 0.1 * want,
        "soft {soft}, hard {hard}, want Δ {want}"
    );
}

#[test]
fn style_and_noise_follow_the_seed() {
    let model = RobotModel::builtin().expect("model");
    let cfg = OperatorConfig::default();
    let run = |seed| {
        let mut op = ScriptedOperator::new(&model, &cfg, seed).expect("operator");
        script(&model, &mut op, 8.0, 60)
            .into_iter()
            .map(|x| x.2)
            .collect::<Vec<_>>()
    };
    assert_eq!(run(1), run(1));
    assert_ne!(run(1), run(2));
    assert!(
        OperatorConfig {
            reaction_delay_s: -1.0,
            ..cfg.clone()
        }
        .validate()
        .is_err()
    );
    let e = OperatorConfig {
        max_force_raw: 900.0,
        ..cfg
    }
    .validate()
    .unwrap_err()
    .to_string();
    assert!(e.contains("max_force_raw"), "{e}");
}

/// Runs the operator on a distance script with no sensor contact at all.
fn distance_only(
    model: &RobotModel,
    op: &mut ScriptedOperator,
    seconds: f64,
    d: impl Fn(f64) -> f64,
) {
    for k in 0..(seconds / SAMPLE_DT) as usize {
        let t = (k + 1) as f64 * SAMPLE_DT;
        op.tick(&obs(model, k, d(t), [0u8; 61])).expect("tick");
    }
}

#[test]
fn swaying_partner_is_seen_standing_but_not_approaching() {
    let model = RobotModel::builtin().expect("model");
    let cfg = OperatorConfig {
        style_spread: 0.0,
        ..OperatorConfig::default()
    };
    let sway = |t: f64| 0.004 * (2.0 * std::f64::consts::PI * 1.2 * t).sin();
    // Standing 1.5 m away (inside raise_distance_m), swaying ±4 mm: never approaching.
    let mut op = ScriptedOperator::new(&model, &cfg, 5).expect("operator");
    distance_only(&model, &mut op, 5.0, |t| 1.5 + sway(t));
    println!("standing at 1.5 m: events {:?}", op.events());
    assert_eq!(op.events().raise_s, None);
    assert_eq!(op.phase(), OperatorPhase::Idle);
    // Walks in at 0.5 m/s from 1.5 m, stops at 0.5 m at t = 2 s and sways: seen
    // standing still 0.2 s later (minus the STILL_TOL_M slack), closes one reaction
    // delay after that, without any contact.
    let mut op = ScriptedOperator::new(&model, &cfg, 5).expect("operator");
    distance_only(&model, &mut op, 4.0, |t| (1.5 - 0.5 * t).max(0.5) + sway(t));
    let close = op.events().close_s.expect("closes on a standing partner");
    let want = 2.0 + 0.2 + cfg.reaction_delay_s;
    println!("walk in and sway: close at {close:.3} s, want {want:.3} s");
    assert!(
        (close - want).abs() <= 3.0 * SAMPLE_DT,
        "close at {close}, want {want}"
    );
}

#[test]
fn partner_stopped_by_the_open_arms_is_embraced_and_one_walking_off_is_let_go() {
    let model = RobotModel::builtin().expect("model");
    let cfg = OperatorConfig {
        style_spread: 0.0,
        ..OperatorConfig::default()
    };
    let hand = model.channel_sensors(Channel::ALL[0])[0];
    // Walks in from 2 m at 0.5 m/s and stops at 0.9 m (t = 2.2 s), beyond
    // close_distance_m, after brushing the left hand pads (2.1–2.2 s).
    let run = |touch: bool, leave: bool| {
        let mut op = ScriptedOperator::new(&model, &cfg, 5).expect("operator");
        for k in 0..(8.0 / SAMPLE_DT) as usize {
            let t = (k + 1) as f64 * SAMPLE_DT;
            let mut d = (2.0 - 0.5 * t).max(0.9);
            if leave && t > 4.0 {
                d += 0.5 * (t - 4.0);
            }
            let mut s = [0u8; 61];
            if touch && (2.1..2.2).contains(&t) {
                s[hand] = 30;
            }
            op.tick(&obs(&model, k, d, s)).expect("tick");
        }
        op
    };
    let touched = run(true, false);
    let close = touched
        .events()
        .close_s
        .expect("closes on a partner stopped by its arms");
    println!("stopped by the arms at 0.9 m: close at {close:.3} s");
    assert!(
        (close - (2.2 + 0.2 + cfg.reaction_delay_s)).abs() <= 3.0 * SAMPLE_DT,
        "close at {close}"
    );
    // Without the touch, standing at 0.9 m is not an arrival: the operator waits open.
    let waiting = run(false, false);
    assert_eq!(waiting.events().close_s, None);
    assert_eq!(waiting.phase(), OperatorPhase::Open);
    // Walking off from there: the operator lowers the arms and is done.
    let left = run(false, true);
    let ev = left.events();
    println!("walked off: {ev:?}");
    assert_eq!(ev.close_s, None);
    let release = ev.release_s.expect("lets go");
    // 0.3 m back at 0.5 m/s is 0.6 s after 4 s, plus the reaction delay.
    assert!(
        (release - (4.6 + cfg.reaction_delay_s)).abs() <= 3.0 * SAMPLE_DT,
        "release at {release}"
    );
    assert_eq!(left.phase(), OperatorPhase::Done);
}

/// 14 s of [`scripted`] with a 120-raw press over `press_s`; the operator afterwards.
fn hold_script(
    model: &RobotModel,
    cfg: &OperatorConfig,
    press_s: std::ops::Range<f64>,
    leave_s: f64,
) -> ScriptedOperator {
    let mut op = ScriptedOperator::new(model, cfg, 5).expect("operator");
    scripted(model, &mut op, 14.0, (press_s, 120), leave_s);
    op
}

/// A bump on the torso pads while the arms settle (0.7 s) is no embrace: its end does
/// not cue the release, the partner walking away does. A steady press that stops
/// while the partner stays cues it as before.
#[test]
fn only_the_end_of_a_steady_press_cues_the_release() {
    let model = RobotModel::builtin().expect("model");
    let cfg = OperatorConfig {
        style_spread: 0.0,
        ..OperatorConfig::default()
    };
    let bump = hold_script(&model, &cfg, 4.0..4.7, 10.0);
    let ev = bump.events();
    let release = ev.release_s.expect("releases");
    println!(
        "bump 4.0-4.7 s, partner leaves at 10 s: squeeze {:?}, release {release:.2} s",
        ev.squeeze_s
    );
    assert!(ev.squeeze_s.is_some_and(|s| s < 4.7));
    // 8 cm back at 0.5 m/s is 0.16 s after 10 s, plus the reaction delay.
    assert!(
        (release - (10.16 + cfg.reaction_delay_s)).abs() <= 3.0 * SAMPLE_DT,
        "release at {release}"
    );
    // The old rule (any pressure peak) let go during the hold.
    let eager = OperatorConfig {
        steady_pressure_s: 0.0,
        ..cfg.clone()
    };
    let old = hold_script(&model, &eager, 4.0..4.7, 10.0);
    let early = old.events().release_s.expect("releases");
    println!("same bump without the steady-press rule: release {early:.2} s");
    assert!(early < 6.0, "release at {early}");
    // A steady press from 4 to 8 s ending while the partner stays: released within 1 s.
    let steady = hold_script(&model, &cfg, 4.0..8.0, 12.0);
    let release = steady.events().release_s.expect("releases");
    println!("steady press 4-8 s: release {release:.2} s");
    assert!(release > 8.0 && release < 9.0, "release at {release}");
}

/// A partner who stops at 0.55 m (the close cue), settles back to 0.70 m before the
/// arms touch, holds (no torso press) and backs away at 0.5 m/s from `leave_s`. Arm
/// pads read 40 once the operator closes and the partner has settled, until 0.2 s
/// after `leave_s`. Returns the operator's events.
fn settling_partner(
    model: &RobotModel,
    cfg: &OperatorConfig,
    leave_s: f64,
) -> sim::operator::OperatorEvents {
    let arms: Vec<usize> = Channel::ALL
        .iter()
        .flat_map(|c| model.channel_sensors(*c))
        .collect();
    let mut op = ScriptedOperator::new(model, cfg, 5).expect("operator");
    let mut closed_at = None;
    for k in 0..(12.0 / SAMPLE_DT) as usize {
        let t = (k + 1) as f64 * SAMPLE_DT;
        if closed_at.is_none() && op.phase() == OperatorPhase::Closing {
            closed_at = Some(t);
        }
        // Settling back over 0.3 s once the arms start to close.
        let settle = closed_at.map_or(0.0, |c| ((t - c) / 0.3).min(1.0));
        let d = if t >= leave_s {
            0.70 + 0.5 * (t - leave_s)
        } else {
            (2.0 - 0.5 * t).max(0.55) + 0.15 * settle
        };
        let mut s = [0u8; 61];
        if settle >= 1.0 && t < leave_s + 0.2 {
            for &i in &arms {
                s[i] = 40;
            }
        }
        op.tick(&obs(model, k, d, s)).expect("tick");
    }
    *op.events()
}

/// The retreat cue measured from the squeeze's start: a partner who settles back
/// into the embrace before the arms touch is held until it really walks away.
#[test]
fn a_partner_settling_back_before_the_squeeze_has_not_retreated() {
    let model = RobotModel::builtin().expect("model");
    let cfg = OperatorConfig {
        style_spread: 0.0,
        retreat_from_squeeze: true,
        ..OperatorConfig::default()
    };
    let ev = settling_partner(&model, &cfg, 8.0);
    let (squeeze, release) = (
        ev.squeeze_s.expect("squeezes"),
        ev.release_s.expect("releases"),
    );
    println!("from the squeeze: squeeze {squeeze:.2} s, release {release:.2} s");
    // 8 cm back at 0.5 m/s is 0.16 s after 8 s, plus the reaction delay.
    assert!(
        (release - (8.16 + cfg.reaction_delay_s)).abs() <= 3.0 * SAMPLE_DT,
        "release at {release}"
    );
    // Measured from the close cue alone, the settled partner is 15 cm "away": the
    // operator lets go as soon as the shortest hold is over.
    let old = OperatorConfig {
        retreat_from_squeeze: false,
        ..cfg.clone()
    };
    let ev = settling_partner(&model, &old, 8.0);
    let (squeeze, release) = (
        ev.squeeze_s.expect("squeezes"),
        ev.release_s.expect("releases"),
    );
    println!("from the close cue: squeeze {squeeze:.2} s, release {release:.2} s");
    assert!(
        release < squeeze + cfg.min_hold_s + cfg.reaction_delay_s + 3.0 * SAMPLE_DT,
        "release at {release}, squeeze at {squeeze}"
    );
}

/// `embrace_lower_rad` turns joint 1 of the open and tight embraces back towards rest
/// on both arms and leaves every other joint as it was.
#[test]
fn a_lowered_embrace_differs_only_in_the_shoulder_raise() {
    let model = RobotModel::builtin().expect("model");
    let base = OperatorConfig {
        style_spread: 0.0,
        embrace_lower_rad: 0.0,
        ..OperatorConfig::default()
    };
    let lower = OperatorConfig {
        embrace_lower_rad: 0.2,
        ..base.clone()
    };
    // The reference posture once the arms are open (the partner is still walking in:
    // at 2.5 s it is 0.75 m away, before the close cue).
    let open_q = |cfg: &OperatorConfig| {
        let mut op = ScriptedOperator::new(&model, cfg, 5).expect("operator");
        let trace = script(&model, &mut op, 2.5, 0);
        let (t, phase, _, q) = *trace.last().expect("frames");
        assert_eq!(phase, OperatorPhase::Open, "at {t} s");
        q
    };
    let (a, b) = (open_q(&base), open_q(&lower));
    let rest = robots::REST_LEFT[0];
    for arm in 0..2 {
        let j1 = 6 * arm;
        // Both arms raise j1 away from rest (the right arm mirrored): lowering brings
        // it 0.2 rad nearer.
        assert!(
            ((a[j1] - b[j1]).abs() - 0.2).abs() < 1e-9,
            "arm {arm}: {} vs {}",
            a[j1],
            b[j1]
        );
        let mirrored_rest = if arm == 0 { rest } else { -rest };
        assert!((b[j1] - mirrored_rest).abs() < (a[j1] - mirrored_rest).abs());
        for k in 1..6 {
            assert_eq!(a[j1 + k], b[j1 + k], "arm {arm} joint {}", k + 1);
        }
    }
    let e = OperatorConfig {
        embrace_lower_rad: 0.7,
        ..base
    }
    .validate()
    .unwrap_err()
    .to_string();
    assert!(e.contains("embrace_lower_rad"), "{e}");
}
