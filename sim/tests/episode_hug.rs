//! Episodes in the physics world: a standard hug end to end, partner size changing
//! where and when contact happens, the signatures of all five edge cases (doing nothing,
//! the two delays, hugging the air, hugging without contact), determinism.

use robots::{Channel, RobotModel};
use sim::episode::{CONTACT_RAW, EpisodeConfig, EpisodeOutput, run_episode};
use sim::partner::{Behaviour, BodySpec, PartnerSpec, Sex, StartPose};

fn model() -> RobotModel {
    RobotModel::builtin().expect("builtin model")
}

/// Episodes start 1.4 m away (instead of 2 m) to keep the tests short.
fn cfg() -> EpisodeConfig {
    EpisodeConfig {
        start: StartPose::facing_robot(1.4),
        record_frames: true,
        ..EpisodeConfig::default()
    }
}

fn arm_max(model: &RobotModel, out: &EpisodeOutput, frame: usize, arm: usize) -> u8 {
    Channel::ALL[4 * arm..4 * arm + 4]
        .iter()
        .flat_map(|c| model.channel_sensors(*c))
        .map(|i| out.sensors[frame][i])
        .max()
        .unwrap_or(0)
}

fn hip_x(out: &EpisodeOutput, frame: usize) -> f64 {
    out.records
        .as_ref()
        .map_or(f64::NAN, |r| r[frame].keypoints_3d[7][0])
}

#[test]
fn standard_hug_end_to_end() {
    let m = model();
    let out = run_episode(
        &m,
        &PartnerSpec::default(),
        Behaviour::StandardHugShort,
        &cfg(),
        1,
    )
    .expect("episode");
    let s = &out.summary;
    let ev = out.events;
    let op = ev.operator.expect("operator events");
    assert!(!s.timed_out, "did not finish in time");
    // Walks in: the mid-hip comes at least 0.6 m closer.
    let start = hip_x(&out, 0);
    let closest = (0..out.frames())
        .map(|k| hip_x(&out, k))
        .fold(f64::INFINITY, f64::min);
    assert!(start - closest > 0.6, "walked only {} m", start - closest);
    // Both arms reach contact, in the same frames, for a while; arm pads register.
    assert!(
        s.both_arms_contact_frames >= 15,
        "both arms in contact {} frames",
        s.both_arms_contact_frames
    );
    for arm in 0..2 {
        let peak = s.peak_channel_raw[4 * arm..4 * arm + 4]
            .iter()
            .cloned()
            .fold(0.0, f64::max);
        assert!(peak >= 25.0, "arm {arm} peak {peak} raw");
    }
    // The operator squeezes only after the partner arrived and releases after the
    // partner starts releasing, within 2 s.
    let p_release = ev.partner.release_start_s.expect("partner releases");
    let o_release = op.release_s.expect("operator releases");
    assert!(op.squeeze_s.expect("squeezes") > ev.partner.walk_start_s.expect("walks"));
    assert!(
        o_release >= p_release && o_release <= p_release + 2.0,
        "operator {o_release} vs partner {p_release}"
    );
    // Forces off and no contact at the end; the partner stepped back by ≥ 0.5 m.
    let last = out.frames() - 1;
    assert!(out.operator[last].iter().all(|&f| f == 0.0));
    assert!((0..2).all(|a| arm_max(&m, &out, last, a) < CONTACT_RAW));
    assert!(
        hip_x(&out, last) - closest > 0.5,
        "stepped back {} m",
        hip_x(&out, last) - closest
    );
    assert!(ev.partner.done_s.is_some() && op.done_s.is_some());
    // Contact only between the partner's arrival and its departure.
    let first = ev.first_contact_s.expect("contact");
    assert!(first >= ev.partner.walk_start_s.unwrap_or(0.0));
    check_peak(&m, &out);
    check_infeasible(&m, &out);
    check_robot_pressed(&m, &out);
    check_unsensed(&m, &out);
    let peak = s.peak.as_ref().expect("a peak");
    let by = peak
        .pressed_by
        .as_deref()
        .expect("something pressed the peak pad");
    assert!(SEGMENTS.contains(&by), "pressed by {by}");
}

const SEGMENTS: [&str; 8] = [
    "Torso",
    "Head",
    "RightUpperArm",
    "RightForearm",
    "RightHand",
    "LeftUpperArm",
    "LeftForearm",
    "LeftHand",
];

/// The recorded infeasible force is, per frame and channel, either 0 or the whole
/// shortfall of the channel's largest pad reading below its reference (as the
/// retargeter reports it), and never set without a shortfall beyond the dead band.
fn check_infeasible(m: &RobotModel, out: &EpisodeOutput) {
    assert_eq!(out.infeasible.len(), out.frames());
    let db = cfg().retarget.dead_band_raw;
    let mut reported = 0;
    for (k, inf) in out.infeasible.iter().enumerate() {
        for (c, ch) in Channel::ALL.iter().enumerate() {
            let measured = m
                .channel_sensors(*ch)
                .iter()
                .map(|&i| f64::from(out.sensors[k][i]))
                .fold(0.0, f64::max);
            let shortfall = out.operator[k][c] - measured;
            if inf[c] != 0.0 {
                reported += 1;
                assert!(
                    shortfall > db,
                    "frame {k} channel {c}: {} with shortfall {shortfall}",
                    inf[c]
                );
                assert!((inf[c] - shortfall).abs() < 1e-9, "frame {k} channel {c}");
            }
        }
    }
    println!(
        "infeasible reported on {reported} frame-channels of {}",
        8 * out.frames()
    );
}

/// The readings the robot is answerable for keep every arm pad whole and never exceed
/// the whole readings on the chest and back; the summary's robot peak is their largest.
fn check_robot_pressed(m: &RobotModel, out: &EpisodeOutput) {
    assert_eq!(out.robot_pressed.len(), out.frames());
    // Chest/back pads are lowered by the partner's own arms, arm pads by the
    // self-deformation they read at bent joints; never raised.
    let mut lowered = [0; 2];
    let mut top = 0;
    for (whole, robot) in out.sensors.iter().zip(&out.robot_pressed) {
        for (i, s) in m.sensors().iter().enumerate() {
            assert!(robot[i] <= whole[i], "{}", s.name);
            lowered[usize::from(s.channel.is_some())] += usize::from(robot[i] < whole[i]);
            top = top.max(robot[i]);
        }
    }
    // The embrace creases elbows and shoulders, so some arm pad reads less.
    assert!(lowered[1] > 0, "{lowered:?}");
    assert_eq!(out.summary.robot_peak.as_ref().map_or(0, |p| p.raw), top);
    println!(
        "lowered {} chest/back and {} arm frame-pads; robot peak {top} raw",
        lowered[0], lowered[1]
    );
}

/// The foam sums add up, and the embracing part of each arm (upper arm to hand,
/// links 3–7) meets the partner with its pads: at most 5 % of the arms' contact lands
/// on their bare foam (the pads tile those stretches and cover the hand's tip).
fn check_unsensed(m: &RobotModel, out: &EpisodeOutput) {
    let s = &out.summary;
    assert_eq!(s.foam_force_sum_by_link_n.len(), m.links().len());
    let arms: f64 = (0..m.links().len())
        .filter(|&l| l != m.root())
        .map(|l| s.foam_force_sum_by_link_n[l])
        .sum();
    assert!((arms - s.arm_foam_force_sum_n).abs() <= 1e-9 * arms.max(1.0));
    assert!(s.arm_pad_force_sum_n > 0.0, "the arm pads carried nothing");
    let share = s.unsensed_arm_share().expect("the arms touched");
    assert!((0.0..=1.0).contains(&share));
    let all = s.arm_foam_force_sum_n + s.arm_pad_force_sum_n;
    let embrace: f64 = m
        .links()
        .iter()
        .enumerate()
        .filter(|(_, l)| (3..=7).any(|k| l.name.ends_with(&format!("_link{k}"))))
        .map(|(i, _)| s.foam_force_sum_by_link_n[i])
        .sum();
    println!(
        "unsensed arm share {share:.3}; on links 3–7 {:.3}",
        embrace / all
    );
    assert!(
        embrace / all <= 0.05,
        "links 3–7 foam took {:.3}",
        embrace / all
    );
}

/// The summary's peak is the first frame at which the episode's largest reading was
/// reached, on the sensor it names, with the partner phase recorded at that frame.
fn check_peak(m: &RobotModel, out: &EpisodeOutput) {
    let s = &out.summary;
    let top = s.peak_sensor_raw.iter().copied().max().unwrap_or(0);
    let Some(peak) = s.peak.as_ref() else {
        assert_eq!(top, 0, "no peak recorded but a reading of {top}");
        return;
    };
    assert_eq!(peak.raw, top);
    let i = m
        .sensors()
        .iter()
        .position(|x| x.name == peak.sensor)
        .expect("peak sensor name");
    let recs = out.records.as_ref().expect("records");
    let k = recs
        .iter()
        .position(|r| (r.t_s - peak.t_s).abs() < 1e-9)
        .expect("peak frame");
    assert_eq!(out.sensors[k][i], top);
    assert!(out.sensors[..k].iter().all(|f| f.iter().all(|&r| r < top)));
    assert_eq!(recs[k].partner_phase, peak.partner_phase);
}

fn touched(out: &EpisodeOutput) -> Vec<usize> {
    (0..61)
        .filter(|&i| out.summary.contact_frames[i] > 0)
        .collect()
}

#[test]
fn larger_partners_touch_earlier_and_elsewhere() {
    let m = model();
    let big = PartnerSpec {
        name: "big".into(),
        body: BodySpec::at_percentile(Sex::Male, 0.95).expect("body"),
        ..PartnerSpec::default()
    };
    let small = PartnerSpec {
        name: "small".into(),
        body: BodySpec::at_percentile(Sex::Female, 0.05).expect("body"),
        ..PartnerSpec::default()
    };
    let c = cfg();
    let b = run_episode(&m, &big, Behaviour::StandardHugShort, &c, 3).expect("big");
    let s = run_episode(&m, &small, Behaviour::StandardHugShort, &c, 3).expect("small");
    let wb = b.summary.walked_at_first_contact_m.expect("big touches");
    let ws = s.summary.walked_at_first_contact_m.expect("small touches");
    // The bigger body (deeper chest, longer arms) meets the robot after a shorter walk.
    assert!(wb < ws - 0.02, "walked {wb} m (big) vs {ws} m (small)");
    assert_ne!(touched(&b), touched(&s), "same sensors touched");
}

#[test]
fn hugging_the_air_moves_arms_but_touches_nothing() {
    let m = model();
    let out = run_episode(
        &m,
        &PartnerSpec::default(),
        Behaviour::HuggingAirWithoutMoving,
        &cfg(),
        2,
    )
    .expect("episode");
    let recs = out.records.as_ref().expect("records");
    // The wrists travel in the world and in the image; nothing is touched.
    let wrist = |k: usize| recs[k].keypoints_3d[3];
    let travel = (0..recs.len())
        .map(|k| {
            (0..3)
                .map(|i| (wrist(k)[i] - wrist(0)[i]).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .fold(0.0, f64::max);
    assert!(travel > 0.3, "wrist moved {travel} m");
    assert!(
        out.summary.peak_sensor_raw.iter().all(|&r| r < CONTACT_RAW),
        "a sensor read contact"
    );
    // The partner stays put, so the operator never engages: the robot does not move
    // (commands stay within the ~1 mrad the motors sag from their first target).
    assert!(
        out.summary.joint_travel_rad < 0.01,
        "robot moved {} rad",
        out.summary.joint_travel_rad
    );
    assert!(out.operator.iter().all(|f| f.iter().all(|&x| x == 0.0)));
}

#[test]
fn doing_nothing_produces_no_motion() {
    let m = model();
    let c = EpisodeConfig {
        idle_duration_s: 3.0,
        ..cfg()
    };
    let out =
        run_episode(&m, &PartnerSpec::default(), Behaviour::DoingNothing, &c, 2).expect("episode");
    let recs = out.records.as_ref().expect("records");
    let moved = recs
        .iter()
        .flat_map(|r| {
            r.keypoints_3d
                .iter()
                .zip(&recs[0].keypoints_3d)
                .map(|(a, b)| (0..3).map(|i| (a[i] - b[i]).abs()).fold(0.0, f64::max))
        })
        .fold(0.0, f64::max);
    assert!(moved < 0.01, "keypoints moved {moved} m");
    assert!(out.summary.peak_sensor_raw.iter().all(|&r| r < CONTACT_RAW));
    // Nothing touches the robot: its largest (noise) reading was pressed by nothing.
    check_peak(&m, &out);
    if let Some(p) = &out.summary.peak {
        assert_eq!(p.pressed_by, None, "{p:?}");
    }
    assert!(
        out.summary.joint_travel_rad < 0.01,
        "robot moved {} rad",
        out.summary.joint_travel_rad
    );
    assert!(
        (out.summary.duration_s - 3.5).abs() < 0.05,
        "length {}",
        out.summary.duration_s
    );
}

#[test]
fn same_seed_same_episode_other_seed_other_episode() {
    let m = model();
    let c = EpisodeConfig {
        record_frames: false,
        ..cfg()
    };
    let spec = PartnerSpec::default();
    let a = run_episode(&m, &spec, Behaviour::StandardHugShort, &c, 11).expect("a");
    let b = run_episode(&m, &spec, Behaviour::StandardHugShort, &c, 11).expect("b");
    assert_eq!(a, b);
    let d = run_episode(&m, &spec, Behaviour::StandardHugShort, &c, 12).expect("d");
    assert_ne!(a.sensors, d.sensors);
    assert_ne!(a.pose, d.pose);
}

fn group_max(m: &RobotModel, out: &EpisodeOutput, prefix: &str) -> u8 {
    let g = m.groups();
    (0..61)
        .filter(|&i| g[m.sensors()[i].group].starts_with(prefix))
        .map(|i| out.summary.peak_sensor_raw[i])
        .max()
        .unwrap_or(0)
}

/// From `start`; 2 m works, while from the quick preset's 1.4 m the partner's arms
/// meet the robot's open arms as they come up, so no pause "after raising the arms"
/// happens before contact (a known limitation of that start distance).
fn delays_postpone_the_hug(start: StartPose) {
    let m = model();
    let spec = PartnerSpec::default();
    let delay = spec.habits.edge_delay_s;
    let c = EpisodeConfig {
        record_frames: false,
        start,
        ..cfg()
    };
    let base = run_episode(&m, &spec, Behaviour::StandardHugShort, &c, 4).expect("standard");
    let before =
        run_episode(&m, &spec, Behaviour::DelayBeforeHugging, &c, 4).expect("delay before");
    let after =
        run_episode(&m, &spec, Behaviour::DelayAfterRaisingArms, &c, 4).expect("delay after");
    let contact = |o: &EpisodeOutput| o.events.first_contact_s.expect("sensor contact");
    let raise = |o: &EpisodeOutput| {
        o.events
            .operator
            .and_then(|e| e.raise_s)
            .expect("operator raises")
    };
    for (n, o) in [
        ("standard", &base),
        ("delay before", &before),
        ("delay after raising", &after),
    ] {
        println!(
            "{n}: walk {:?}, arms up {:?}, partner contact {:?}, first sensor contact {:.2} s, operator raise {:.2} s, both arms {} frames",
            o.events.partner.walk_start_s,
            o.events.partner.arm_raise_end_s,
            o.events.partner.contact_s,
            contact(o),
            raise(o),
            o.summary.both_arms_contact_frames
        );
    }
    // Delay before hugging: the walk starts about one edge delay late (trial noise
    // scales it), and the operator's raise and the contact shift with it.
    let w0 = base.events.partner.walk_start_s.expect("walks");
    let shift = before.events.partner.walk_start_s.expect("walks") - w0;
    assert!(
        shift > 0.7 * delay && shift < 1.5 * delay,
        "walk start shifted {shift} s"
    );
    assert!((contact(&before) - contact(&base) - shift).abs() < 0.5);
    assert!((raise(&before) - raise(&base) - shift).abs() < 0.5);
    // Delay after raising the arms: the walk starts on time, the contact comes at
    // least ~one edge delay after the arms are up.
    let a = after.events.partner;
    assert!((a.walk_start_s.expect("walks") - w0).abs() < 0.3);
    let up = a.arm_raise_end_s.expect("arms up");
    let touch = a.contact_s.expect("partner contact");
    assert!(
        touch > up + 0.7 * delay,
        "arms up at {up} s, contact at {touch} s"
    );
    assert!(contact(&after) > contact(&base) + 0.7 * delay);
    // Both still end in a hug that reaches both arms (its length is not the point).
    for o in [&before, &after] {
        assert!(
            o.summary.both_arms_contact_frames >= 5,
            "both arms {} frames",
            o.summary.both_arms_contact_frames
        );
        assert!(!o.summary.timed_out);
    }
}

#[test]
fn delays_postpone_the_hug_by_the_edge_delay_from_2_m() {
    delays_postpone_the_hug(StartPose::standard());
}

#[test]
fn hugging_without_contact_leaves_the_robots_back_untouched() {
    let m = model();
    let out = run_episode(
        &m,
        &PartnerSpec::default(),
        Behaviour::HuggingWithoutContact,
        &cfg(),
        2,
    )
    .expect("episode");
    let recs = out.records.as_ref().expect("records");
    let start = hip_x(&out, 0);
    let closest = (0..out.frames())
        .map(|k| hip_x(&out, k))
        .fold(f64::INFINITY, f64::min);
    // Wrists: how far behind the robot's front (x of the mid-hip at its closest) they reach.
    let wrist_x = recs
        .iter()
        .map(|r| r.keypoints_3d[3][0].min(r.keypoints_3d[6][0]))
        .fold(f64::INFINITY, f64::min);
    let (back, chest) = (group_max(&m, &out, "back"), group_max(&m, &out, "chest"));
    println!(
        "walked {:.2} m, closest hip {closest:.2} m, wrists down to x = {wrist_x:.2} m, peak back {back} raw, chest {chest} raw, partner contact {:?}, operator {:?}",
        start - closest,
        out.events.partner.contact_s,
        out.events.operator
    );
    assert!(start - closest > 0.4, "walked only {} m", start - closest);
    assert!(out.events.partner.contact_s.is_none());
    // The partner's arms never press the robot's back.
    assert!(back < CONTACT_RAW, "back read {back} raw");
}
