//! A hug that never ends: the episode loop of `sim::episode::run_with_controller`
//! (partner acting every physics step, sensors/camera/controller at 30 Hz, retargeter
//! to the motors), with the partner's clock held inside its hold so it never lets go.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use retarget::{Retargeter, TickInput};
use robots::{Channel, RobotModel, SENSOR_COUNT};
use sim::camera::{Camera, to_dofs};
use sim::conventions::SUBSTEPS;
use sim::episode::{CONTACT_RAW, Controller, EpisodeConfig, FrameObs};
use sim::operator::ScriptedOperator;
use sim::partner::{Behaviour, KEYPOINT_COUNT, Partner, PartnerSpec, Phase, StartPose, Trial};
use sim::robot::RobotWorld;
use sim::sensor::SensorModel;

/// What the robot's arms are asked to do once the partner holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Squeeze {
    /// The scripted operator's pressure-matched forces.
    Operator,
    /// Every channel asks for the retargeter's force cap once both arms touch.
    AtCap,
}

/// Figures of one endless hug.
#[derive(Debug, Clone)]
pub struct HugStats {
    pub frames: usize,
    pub simulated_s: f64,
    pub wall_s: f64,
    /// Smallest distance of any joint to its nearer limit (rad; negative = outside).
    pub min_limit_margin_rad: f64,
    /// Largest |q̇| / velocity limit over every joint and frame, with its time and dof.
    pub max_velocity_ratio: f64,
    pub max_velocity_at: (f64, usize),
    /// Per frame: largest |q̇| / velocity limit over the joints.
    pub velocity_ratio: Vec<f64>,
    /// Largest raw sensor reading, and the largest mean pad force (N).
    pub max_raw: u8,
    pub max_pad_n: f64,
    /// Where and when (s) `max_raw` was first read.
    pub max_raw_at: (String, f64),
    /// Frames with any raw reading at full scale (255).
    pub saturated_frames: usize,
    /// Kinetic energy of every dynamic body (J), per frame.
    pub kinetic_j: Vec<f64>,
    /// Frames with both arms in contact; whether the last frame has both.
    pub both_arms_frames: usize,
    /// Per frame: both arms in contact.
    pub both_arms: Vec<bool>,
    /// Per frame: largest raw reading.
    pub max_raw_per_frame: Vec<u8>,
    /// Per frame: the partner's mid-hip (m).
    pub hip: Vec<[f64; 3]>,
    /// The scripted operator's events at the end (its release, if it released).
    pub operator_events: String,
    pub both_arms_at_end: bool,
    /// Partner phase at the end.
    pub final_phase: Phase,
    /// Time the partner started holding (s).
    pub hold_start_s: Option<f64>,
    /// Every number finite throughout.
    pub all_finite: bool,
}

fn kinetic_energy(world: &RobotWorld) -> f64 {
    world
        .physics
        .bodies
        .iter()
        .filter(|(_, b)| b.is_dynamic())
        .map(|(_, b)| b.kinetic_energy() as f64)
        .sum()
}

/// Runs a hug for `seconds` simulated seconds with a partner who, once holding,
/// never releases (its clock loops inside the hold).
pub fn endless_hug(seconds: f64, squeeze: Squeeze, seed: u64) -> HugStats {
    let t0 = std::time::Instant::now();
    let model = RobotModel::builtin().expect("model");
    let mut cfg = EpisodeConfig {
        start: StartPose::facing_robot(1.4),
        ..EpisodeConfig::default()
    };
    if squeeze == Squeeze::AtCap {
        // Full Panda torques: at the default quarter torques the arms cannot press
        // a partner up to the force cap at all.
        cfg.sim.torque_scale = 1.0;
    }
    let mut spec = PartnerSpec::default();
    spec.habits.long_hold_s = 20.0;
    spec.habits.trial_noise = 0.0;
    spec.validate().expect("spec");
    let mut world = RobotWorld::new(&model, &cfg.sim).expect("world");
    let trial = Trial {
        behaviour: Behaviour::StandardHugLong,
        seed,
    };
    let mut partner =
        Partner::spawn(&mut world.physics, &spec, cfg.start, &trial).expect("partner");
    let hold_s = partner.plan().hold_s;
    assert!(hold_s > 8.0, "hold of {hold_s} s too short to loop inside");
    let camera = Camera::new(&cfg.camera).expect("camera");
    let mut cam_rng = ChaCha8Rng::seed_from_u64(seed ^ 1);
    let mut sensor_rng = ChaCha8Rng::seed_from_u64(seed ^ 2);
    let mut sensors = SensorModel::new(&model, &cfg.sensor).expect("sensors");
    let mut retargeter = Retargeter::new(&model, cfg.retarget.clone()).expect("retargeter");
    let mut op = ScriptedOperator::new(&model, &cfg.operator, seed ^ 3).expect("operator");
    let channels: [Vec<usize>; 8] = std::array::from_fn(|c| model.channel_sensors(Channel::ALL[c]));
    let dt = cfg.sim.dt_s;
    let frame_dt = dt * SUBSTEPS as f64;
    let frames = (seconds / frame_dt).round() as usize;
    let ndof = world.q().len();

    let mut st = HugStats {
        frames,
        simulated_s: 0.0,
        wall_s: 0.0,
        min_limit_margin_rad: f64::INFINITY,
        max_velocity_ratio: 0.0,
        max_velocity_at: (0.0, 0),
        velocity_ratio: Vec::with_capacity(frames),
        max_raw: 0,
        max_raw_at: (String::new(), 0.0),
        max_pad_n: 0.0,
        saturated_frames: 0,
        kinetic_j: Vec::with_capacity(frames),
        both_arms_frames: 0,
        both_arms: Vec::with_capacity(frames),
        max_raw_per_frame: Vec::with_capacity(frames),
        hip: Vec::with_capacity(frames),
        operator_events: String::new(),
        both_arms_at_end: false,
        final_phase: Phase::Waiting,
        hold_start_s: None,
        all_finite: true,
    };
    let mut step = 0u64;
    let mut touched_both = false;
    for frame in 0..frames {
        for _ in 0..SUBSTEPS {
            let t = step as f64 * dt;
            if st.hold_start_s.is_none() && partner.phase() == Phase::Holding {
                st.hold_start_s = Some(t);
            }
            // The partner's clock: real time until 2 s into the hold, then looping
            // over [2 s, hold − 2 s) of the hold, so the release never comes.
            let tp = match st.hold_start_s {
                Some(h) if t > h + 2.0 => h + 2.0 + (t - h - 2.0).rem_euclid(hold_s - 4.0),
                _ => t,
            };
            let obs = partner.observe(&world.physics);
            partner.act(&mut world.physics, tp, &obs);
            world.step();
            step += 1;
        }
        let t = step as f64 * dt;
        let q = world.q();
        let qd = world.qd();
        let mean = world.take_mean_pad_forces();
        let raw = sensors
            .read(&mean, &q, &mut sensor_rng)
            .expect("sensor read");
        let kp3 = partner.keypoints_3d(&world.physics);
        let keypoints = camera.observe(&kp3, &mut cam_rng);
        let hip = kp3[KEYPOINT_COUNT - 1];
        let distance = (hip.x * hip.x + hip.y * hip.y).sqrt();
        let obs = FrameObs {
            frame,
            t_s: t,
            dt_s: frame_dt,
            keypoints,
            pose: to_dofs(&keypoints),
            sensors: raw,
            q: q.clone(),
            partner_distance_m: distance.is_finite().then_some(distance),
        };
        let mut cmd = op.tick(&obs).expect("operator tick");
        let arm: [bool; 2] = std::array::from_fn(|a| {
            (4 * a..4 * a + 4).any(|c| channels[c].iter().any(|&i| raw[i] >= CONTACT_RAW))
        });
        touched_both |= arm[0] && arm[1];
        if squeeze == Squeeze::AtCap && touched_both {
            cmd.reference_force = [cfg.retarget.force_cap_raw; 8];
        }
        let measured: [f64; SENSOR_COUNT] = std::array::from_fn(|i| f64::from(raw[i]));
        let tick = retargeter
            .tick(&TickInput {
                dt: frame_dt,
                reference_q: cmd.reference_q,
                reference_force: cmd.reference_force,
                measured,
                q: q.clone(),
            })
            .expect("retarget tick");
        world.set_targets(&tick.targets).expect("targets");

        let mut ratio = 0.0f64;
        for d in 0..ndof {
            let l = model.limits(d);
            st.min_limit_margin_rad = st
                .min_limit_margin_rad
                .min((q[d] - l.lower).min(l.upper - q[d]));
            let r = qd[d].abs() / l.velocity;
            if r > st.max_velocity_ratio {
                st.max_velocity_ratio = r;
                st.max_velocity_at = (t, d);
            }
            ratio = ratio.max(r);
        }
        st.velocity_ratio.push(ratio);
        let ke = kinetic_energy(&world);
        st.all_finite &= q.iter().chain(&qd).chain(&mean).all(|v| v.is_finite())
            && ke.is_finite()
            && tick.targets.iter().all(|v| v.is_finite());
        if let Some((i, &r)) = raw
            .iter()
            .enumerate()
            .max_by_key(|&(i, r)| (*r, std::cmp::Reverse(i)))
            && r > st.max_raw
        {
            st.max_raw = r;
            st.max_raw_at = (model.sensors()[i].name.clone(), t);
        }
        st.saturated_frames += usize::from(raw.contains(&255));
        st.max_pad_n = mean.iter().copied().fold(st.max_pad_n, f64::max);
        st.kinetic_j.push(ke);
        st.both_arms_frames += usize::from(arm[0] && arm[1]);
        st.both_arms_at_end = arm[0] && arm[1];
        st.both_arms.push(arm[0] && arm[1]);
        st.max_raw_per_frame
            .push(raw.iter().copied().max().unwrap_or(0));
        st.hip.push([hip.x, hip.y, hip.z]);
    }
    st.final_phase = partner.phase();
    st.operator_events = format!("{:?}", op.events());
    st.simulated_s = step as f64 * dt;
    st.wall_s = t0.elapsed().as_secs_f64();
    st
}

impl HugStats {
    /// Largest kinetic energy over frames `from..` (J).
    pub fn max_kinetic_from(&self, from_s: f64) -> f64 {
        let k0 = ((from_s / self.simulated_s) * self.kinetic_j.len() as f64) as usize;
        self.kinetic_j[k0.min(self.kinetic_j.len())..]
            .iter()
            .copied()
            .fold(0.0, f64::max)
    }

    /// Largest per-frame |q̇| / velocity limit over frames from `from_s` on.
    pub fn max_velocity_ratio_from(&self, from_s: f64) -> f64 {
        let k0 = ((from_s / self.simulated_s) * self.velocity_ratio.len() as f64) as usize;
        self.velocity_ratio[k0.min(self.velocity_ratio.len())..]
            .iter()
            .copied()
            .fold(0.0, f64::max)
    }

    /// One line per `window_s` window: both-arm contact fraction, largest reading,
    /// kinetic energy and joint speed.
    pub fn print_timeline(&self, window_s: f64) {
        let per = (window_s / (self.simulated_s / self.frames as f64)).round() as usize;
        for (w, k0) in (0..self.frames).step_by(per.max(1)).enumerate() {
            let k1 = (k0 + per).min(self.frames);
            let both =
                self.both_arms[k0..k1].iter().filter(|b| **b).count() as f64 / (k1 - k0) as f64;
            let raw = self.max_raw_per_frame[k0..k1]
                .iter()
                .copied()
                .max()
                .unwrap_or(0);
            let ke = self.kinetic_j[k0..k1].iter().copied().fold(0.0, f64::max);
            let v = self.velocity_ratio[k0..k1]
                .iter()
                .copied()
                .fold(0.0, f64::max);
            let h = self.hip[k1 - 1];
            println!(
                "  t {:6.1} s: both arms {:5.1} %, max raw {raw:3}, max KE {ke:8.4} J, max |qd|/limit {v:.3}, hip ({:.3}, {:.3}, {:.3}) m",
                w as f64 * window_s,
                100.0 * both,
                h[0],
                h[1],
                h[2]
            );
        }
    }

    pub fn print(&self, label: &str) {
        println!("{label}: operator events {}", self.operator_events);
        println!(
            "{label}: {:.0} s simulated in {:.1} s wall; hold from {:?} s, final phase {:?}; both arms in contact {} of {} frames (at end: {}); \
             joint limit margin min {:.4} rad; |qd|/limit max {:.3} (at {:.2} s, dof {}; after hold start + 5 s: {:.3}); sensors max raw {} ({} at {:.2} s; saturated frames {}), max pad {:.1} N; \
             kinetic energy max {:.3} J (after hold start + 5 s: {:.3} J); all finite {}",
            self.simulated_s,
            self.wall_s,
            self.hold_start_s,
            self.final_phase,
            self.both_arms_frames,
            self.frames,
            self.both_arms_at_end,
            self.min_limit_margin_rad,
            self.max_velocity_ratio,
            self.max_velocity_at.0,
            self.max_velocity_at.1,
            self.max_velocity_ratio_from(self.hold_start_s.unwrap_or(0.0) + 5.0),
            self.max_raw,
            self.max_raw_at.0,
            self.max_raw_at.1,
            self.saturated_frames,
            self.max_pad_n,
            self.kinetic_j.iter().copied().fold(0.0, f64::max),
            self.max_kinetic_from(self.hold_start_s.unwrap_or(0.0) + 5.0),
            self.all_finite
        );
    }
}
