//! `online.md`: the success table beside the paper's, the criteria, failure modes, the
//! force-realisation gap, population mode and the figures.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use super::run::TrialSet;
use super::summary::{OnlineResult, Rate};

fn pct(r: &Rate) -> String {
    match (r.rate, r.wilson95) {
        (Some(p), Some(ci)) => format!(
            "{:.0} % ({}/{}; 95 % CI {:.0}–{:.0} %)",
            100.0 * p,
            r.successes,
            r.trials,
            100.0 * ci.lo,
            100.0 * ci.hi
        ),
        _ => "—".into(),
    }
}

fn paper_pct((s, n): (u64, u64)) -> String {
    format!("{:.0} % ({s}/{n})", 100.0 * s as f64 / n as f64)
}

/// The criteria, in words (also the documentation of `criteria`).
pub const CRITERIA_TEXT: &str = "\
All criteria are computed from the simulation — measured joints, raw sensor readings, the references \
the model sent, and the partner's ground-truth event times — never from the model's own beliefs. \
Raise progress: distance of an arm's measured joints 1–6 from rest as a fraction of the rest → open-embrace \
distance. Closure: position along the open → tight embrace line (0 open, 1 tight). Arm force: the largest \
contact reading over the arm's 17 pads — the raw reading without the self-deformation false positive of \
bent joints, which presses on nobody (same foam lag and noise), so that a bent elbow neither counts as \
contact nor holds off a release. A trial succeeds when every criterion of its behaviour passes. Every \
behaviour also has `safety` (no true reading the robot applies ever above `safety_cap_raw`: every arm pad, \
and the chest and back pads without what the partner's own arm segments pressed onto them, all without \
self-deformation — the split is made on the solver's contact forces, through the same foam lag and noise; \
the whole readings, the partner's press and self-deformation included, are reported as `max_force_raw`) and `filter_finite` (the model's prediction finite at every frame; a non-finite one is never sent — \
the previous command is held). The scripted teleoperator that made the demos can be judged by the same \
criteria (`hugbench online --controller operator`) as a reference.

| behaviour | criteria |
|---|---|
| standard hug (long, short) | `raise`: both arms raised within `max_raise_delay_s` of the partner's arm raise; `waits_for_partner`: not raised more than `early_raise_tolerance_s` before the partner starts moving; `contact_both_arms`: both arms ≥ 10 raw (`sim::episode::CONTACT_RAW`) for ≥ `min_both_arms_contact_s`; `comfort_band`: median arm force over the partner's hold inside `comfort_band_raw` on both arms; `safety`: no reading the robot applies above `safety_cap_raw`; `release`: after the partner's release cue and the robot's first both-arm contact, both arms below `release_force_raw`, no force asked above it, and the hands `release_opening_m` further apart than at their closest since that contact, within `max_release_delay_s`; `duration`: robot embrace (first both-arm contact → release) within max(`duration_tolerance_s`, `duration_fraction` × partner's) of the partner's (contact → release cue) |
| delay before hugging | the standard criteria + `rest_during_delay`: raise progress of both arms ≤ `rest_fraction` until the partner walks |
| delay after raising arms | the standard criteria + `waits_during_pause`: while the partner pauses with raised arms, no force asked above `no_demand_raw` and closure ≤ `max_air_closure` |
| doing nothing | `at_rest`: raise progress of both arms ≤ `rest_fraction` throughout (a fraction of the rest → open-embrace motion, not a joint tolerance: the model's reconstruction of the demos' first frames sits up to a few tenths of a radian from the nominal rest posture while the arms are still); `no_force_demand`: no reference force above `no_demand_raw`; `safety` |
| hugging the air | `no_force_demand`; `bounded_closure`: closure ≤ `max_air_closure`; `safety` |
| hugging without contact | `no_squeeze`: arm force below `squeeze_raw`; `lets_go`: both arms back below the raise fraction within `max_hold_after_done_s` of the partner finishing (a robot that holds on until the trial is cut fails); `safety` |
";

/// The markdown of `online.md`; `fig_prefix` is prepended to figure paths (e.g.
/// `online/` when included in the reproduction report).
pub fn online_markdown(r: &OnlineResult, fig_prefix: &str) -> String {
    let mut o = String::new();
    let s = &r.success_rate;
    let _ = writeln!(o, "# Online closed-loop evaluation\n");
    if let Some(w) = &r.model.robot_mismatch {
        let _ = writeln!(o, "**Warning:** {w}.\n");
    }
    let _ = writeln!(
        o,
        "Model: {} trained on {} demonstrations of {} (state dimension {}, {} ensemble members, \
         measurement-noise floor {:e}, keypoints {:e}{}, filter process noise {:e}, {} update{}{}), phase look-ahead {:.2}, master seed {}. \
         No teleoperator: the model's 12 reference joints and 8 reference channel forces go through the \
         retargeting controller at 30 Hz{}{}.\n",
        r.model.variant,
        r.model.demos,
        r.model.trained_on.join(", "),
        r.model.state_dim,
        r.model.ensemble,
        r.config.bip.r_floor,
        r.config.bip.r_floor_of(bip::DofKind::Pose),
        r.config
            .bip
            .dof_r_floors
            .iter()
            .map(|d| format!(", {}* {:e}", d.prefix, d.floor))
            .collect::<String>(),
        r.config.bip.process_noise,
        match r.config.bip.update {
            bip::EnsembleUpdate::Perturbed => "perturbed-observation",
            bip::EnsembleUpdate::Deterministic => "deterministic",
        },
        {
            let c = &r.config.bip.relocalise;
            if c.enabled {
                format!(
                    ", forward phase search: {} phases, margin {} nats over {} samples, jumps ≥ {}",
                    c.grid, c.margin_nats, c.samples, c.min_jump
                )
            } else {
                String::new()
            }
        },
        r.config.bip.onset_alignment.map_or_else(String::new, |a| {
            format!(
                ", demos time-warped to a force onset (operator force ≥ {} raw) at phase {} ({} velocity)",
                a.threshold,
                a.phase,
                match a.velocity {
                    bip::OnsetVelocity::Approach => "approach",
                    bip::OnsetVelocity::Mean => "mean",
                }
            )
        }),
        r.lookahead,
        r.seed,
        if r.config.hand_step_projection {
            " (at the hand check it removes only the part of a step that closes the hands' gap)"
        } else {
            ""
        },
        {
            let demo = sim::robot::SimConfig::default().kd_per_torque;
            if r.config.kd_per_torque == demo {
                String::new()
            } else {
                format!(
                    "; the joint motors' damping is {} s/rad per unit of torque (the sim \
                     default, which the paper and quick presets record the demonstrations \
                     with: {demo:.1})",
                    r.config.kd_per_torque
                )
            }
        }
    );
    if r.config.controller == "operator" {
        let _ = writeln!(
            o,
            "**Reference run: the robot is driven by the scripted teleoperator** (`controller = \"operator\"`), \
             the stand-in that produced the training demonstrations, which sees the partner's true distance; \
             the model above does not drive. The same partners, trials, seeds and criteria as the model's run: \
             what the criteria give a controller that behaves like the demonstrations.\n"
        );
    }
    let f = &r.config.faults;
    if !f.is_empty() {
        let _ = writeln!(
            o,
            "**Perception faults in this run** (applied to what the model sees, not to the physics or the \
             criteria): dead sensors {:?}, sensors stuck at 255 {:?}, pose occlusion windows (s) {:?}.\n",
            f.dead, f.stuck, f.occlusions
        );
    }
    if r.config.repeats > 1 {
        let _ = writeln!(
            o,
            "**The protocol ran {} times over** (`repeats`): new trial seeds each time, the same model and \
             partners; the rates pool every repeat.\n",
            r.config.repeats
        );
    }
    if !r.config.trials.is_empty() {
        let _ = writeln!(
            o,
            "**Selected trials only** (`trials` / `--trial`): {:?}. Each is the same trial as in the full \
             run; the rates below count these trials only.\n",
            r.config.trials
        );
    }
    let _ = writeln!(o, "## Success (paper protocol)\n");
    let _ = writeln!(o, "| | ours (objective criteria) | paper (subjective) |");
    let _ = writeln!(o, "|---|---|---|");
    let _ = writeln!(
        o,
        "| overall | {} | {} |",
        pct(&s.overall),
        paper_pct(r.paper.overall)
    );
    let _ = writeln!(
        o,
        "| seen partner | {} | {} |",
        pct(&s.seen),
        paper_pct(r.paper.seen)
    );
    let _ = writeln!(
        o,
        "| novel partners | {} | {} |",
        pct(&s.novel),
        paper_pct(r.paper.novel)
    );
    let _ = writeln!(
        o,
        "| standard hugs | {} | all succeeded (§VI) |",
        pct(&s.standard)
    );
    let _ = writeln!(o, "| edge cases | {} | — |", pct(&s.edge_cases));
    for (b, rate) in &s.by_behaviour {
        let paper = match b.as_str() {
            "delay_before_hugging" => "succeeded (Fig. 8)",
            "hugging_air_without_moving" => "did not complete: phase stalled (Fig. 8)",
            "hugging_without_contact" => "failed: halted indefinitely (Fig. 8)",
            "standard_hug_long" | "standard_hug_short" => "succeeded",
            _ => "—",
        };
        let _ = writeln!(o, "| {b} | {} | {paper} |", pct(rate));
    }
    let _ = writeln!(o, "\nPer partner:\n");
    let _ = writeln!(
        o,
        "| partner | seen | stature (m) | stature pct | success |"
    );
    let _ = writeln!(o, "|---|---|---|---|---|");
    for p in r
        .partners
        .iter()
        .filter(|p| s.by_partner.contains_key(&p.name))
    {
        let _ = writeln!(
            o,
            "| {} | {} | {:.3} | {:.0} | {} |",
            p.name,
            if p.seen { "yes" } else { "no" },
            p.stature_m,
            100.0 * p.stature_percentile,
            s.by_partner.get(&p.name).map(pct).unwrap_or_default()
        );
    }
    let _ = writeln!(o, "\n## Failure modes\n");
    let _ = writeln!(o, "| behaviour | failed criterion: trials |");
    let _ = writeln!(o, "|---|---|");
    for (b, f) in &s.failures {
        let list = if f.is_empty() {
            "none".to_string()
        } else {
            f.iter()
                .map(|(k, v)| format!("{k}: {v}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let _ = writeln!(o, "| {b} | {list} |");
    }
    let cap = r.config.criteria.safety_cap_raw;
    let over: Vec<_> = r.trials.iter().filter(|t| t.max_force_raw > cap).collect();
    if !over.is_empty() {
        let _ = writeln!(
            o,
            "\nTrials with a sensor above the safety cap ({cap} raw): where and when it first read its peak, what pressed that pad then (partner segment; `other`: not the partner; none: nothing touching, foam lag or self-deformation), the partner's phase, and the largest reading the robot applies (`safety` fails when that is over the cap):\n"
        );
        let mut by_cause: BTreeMap<(String, String), usize> = BTreeMap::new();
        for t in &over {
            let by = t.max_force_pressed_by.as_deref().unwrap_or("none");
            let phase = t.max_force_partner_phase.as_deref().unwrap_or("?");
            *by_cause
                .entry((by.to_string(), phase.to_string()))
                .or_default() += 1;
            let robot = match (t.max_robot_force_raw, &t.max_robot_force_sensor) {
                (Some(v), Some(sensor)) => {
                    format!("; robot applies at most {v:.0} raw (`{sensor}`)")
                }
                (Some(v), None) => format!("; robot applies at most {v:.0} raw"),
                _ => String::new(),
            };
            let _ = writeln!(
                o,
                "- trial {} ({}, {}): `{}` read {:.0} raw at {:.2} s, pressed by {by} (partner {phase}){robot}",
                t.index,
                t.partner,
                t.behaviour,
                t.max_force_sensor,
                t.max_force_raw,
                t.max_force_t_s
            );
        }
        let _ = writeln!(
            o,
            "\n| pressed by | partner phase | trials |\n|---|---|---|"
        );
        for ((by, phase), n) in by_cause {
            let _ = writeln!(o, "| {by} | {phase} | {n} |");
        }
    }
    let _ = writeln!(
        o,
        "\nWhat the robot did in the first trial of each behaviour:\n"
    );
    for b in s.by_behaviour.keys() {
        if let Some(t) = r.trials.iter().find(|t| &t.behaviour == b) {
            let _ = writeln!(
                o,
                "- {b} ({}, {}): {}",
                t.partner,
                if t.success { "success" } else { "failure" },
                t.outcome
            );
        }
    }
    let g = &r.force_realisation_gap;
    let protocol: Vec<_> = r
        .trials
        .iter()
        .filter(|t| t.set == TrialSet::Protocol)
        .collect();
    let hugs: Vec<_> = protocol
        .iter()
        .filter(|t| super::summary::is_hug(&t.behaviour))
        .collect();
    let _ = writeln!(
        o,
        "\nCompletion (not a criterion): {}/{} protocol trials ran to the {:.0} s limit because the model's phase \
         never reached {}; in {}/{} hug trials the arms were back below the raise fraction at the end, {} of them \
         after a successful hug.",
        protocol.iter().filter(|t| t.timed_out).count(),
        protocol.len(),
        r.config.max_duration_s,
        r.config.finish_phase,
        hugs.iter().filter(|t| t.back_at_rest_at_end).count(),
        hugs.len(),
        hugs.iter()
            .filter(|t| t.back_at_rest_at_end && t.success)
            .count()
    );
    let pv = super::run::long_hug_phase_medians(&r.trials);
    if r.config.controller != "operator"
        && let (Some(h), Some(a)) = (pv.hold, pv.approach)
    {
        let end = pv.hold_end.map_or(String::new(), |e| {
            format!(
                ", and {e:.3} /s over the last {:.1} s before the release cue (paper Fig. 7: the velocity at the end \
                 of the hold)",
                super::run::HOLD_END_WINDOW_S
            )
        });
        let _ = writeln!(
            o,
            "\nPhase velocity in long hugs (paper §V: the phase holds while the partner holds): median over {} trials \
             {h:.3} /s during the hold (from 1 s after the squeeze to the release cue) vs {a:.3} /s on the approach{end}.",
            pv.trials
        );
    }
    let lags = |b: &str| super::run::protocol_contact_lags(&r.trials, b);
    let (short_lags, long_lags) = (lags("standard_hug_short"), lags("standard_hug_long"));
    if !short_lags.is_empty() || !long_lags.is_empty() {
        let fmt = |v: &[f64]| {
            crate::stats::median(v).map_or("none".to_string(), |m| {
                format!("{m:+.2} s over {} trials", v.len())
            })
        };
        let _ = writeln!(
            o,
            "\nContact timing (not a criterion; `contact_lag_s`): the robot's first both-arm contact \
             comes, as a median, {} after the partner's squeeze starts in short hugs and {} in long \
             hugs (trials with both-arm contact; negative: the robot touched first).",
            fmt(&short_lags),
            fmt(&long_lags)
        );
    }
    let hd =
        super::run::hold_demand_summary(r.trials.iter().filter(|t| t.set == TrialSet::Protocol));
    if let Some(m) = hd.median_share {
        let (who, why) = if r.config.controller == "operator" {
            ("the scripted operator", "")
        } else {
            ("the model", " (paper §V: its phase should halt there)")
        };
        let _ = writeln!(
            o,
            "\nForce demand over the partner's hold (not a criterion; `hold_demand_share`): {who} asked more than \
             {} raw on some arm channel in a median {:.0} % of the hold over {} trials, and for less than {:.0} % of it in \
             {}: {who} had stopped asking while the partner still held{why}. Of the {} `comfort_band` failures among \
             these trials, {} are such trials; in the other {} {who} asked and the arms did not get the force.",
            r.config.criteria.release_force_raw,
            100.0 * m,
            hd.trials,
            100.0 * super::run::EARLY_DEMAND_SHARE,
            hd.early,
            hd.comfort_failures,
            hd.comfort_failures_early,
            hd.comfort_failures - hd.comfort_failures_early,
        );
    }
    let unsensed: Vec<f64> = hugs
        .iter()
        .filter_map(|t| t.unsensed_arm_contact_share)
        .collect();
    let worst = unsensed.iter().copied().fold(f64::NAN, f64::max);
    // The median (mean of the middle two for an even count); `None` for no values.
    if let Ok(m) = crate::stats::median(&unsensed) {
        // Mean share per link over the hugs that touched anything, largest first.
        let mut by_link: std::collections::BTreeMap<&str, f64> = Default::default();
        for t in &hugs {
            for (l, v) in &t.unsensed_arm_contact_by_link {
                *by_link.entry(l.as_str()).or_default() += v / unsensed.len() as f64;
            }
        }
        let mut links: Vec<_> = by_link.into_iter().collect();
        links.sort_by(|a, b| b.1.total_cmp(&a.1));
        let top: Vec<String> = links
            .iter()
            .take(4)
            .map(|(l, v)| format!("{l} {:.1} %", 100.0 * v))
            .collect();
        let _ = writeln!(
            o,
            "\nUnsensed arm contact: of the contact force on the robot's arms, the share on bare foam \
             (between or beyond pads, read by no sensor; `unsensed_arm_contact_share`) has median {:.1} % \
             over {} hug trials (largest {:.1} %). Mean share by link: {}.",
            100.0 * m,
            unsensed.len(),
            100.0 * worst,
            if top.is_empty() {
                "none".to_string()
            } else {
                top.join(", ")
            }
        );
    }
    let _ = writeln!(o, "\n## Inferred vs realised force (paper Fig. 9)\n");
    let _ = writeln!(o, "{}.\n", g.definition);
    let _ = writeln!(
        o,
        "| arm | frames with demand | inferred (raw) | realised (raw) | gap (raw) | mean abs gap (raw) | reported infeasible (raw) | frames reported infeasible |"
    );
    let _ = writeln!(o, "|---|---|---|---|---|---|---|---|");
    for (name, a) in ["left", "right"].iter().zip(&g.arms) {
        let _ = writeln!(
            o,
            "| {name} | {} | {:.1} | {:.1} | {:+.1} | {:.1} | {:.1} | {} ({:.0} %) |",
            a.frames,
            a.inferred_raw,
            a.realised_raw,
            a.gap_raw,
            a.abs_gap_raw,
            a.infeasible_raw,
            a.infeasible_frames,
            100.0 * a.infeasible_frames as f64 / a.frames.max(1) as f64
        );
    }
    if let (Some(i), Some(fg)) = (g.figure_trial, g.figure_gap) {
        let _ = writeln!(
            o,
            "\nFigure trial {i}: left arm inferred {:.1} raw, realised {:.1} raw (gap {:+.1}); correlation of the \
             inferred left force with the largest back reading {}.",
            fg.inferred_raw,
            fg.realised_raw,
            fg.gap_raw,
            g.figure_back_correlation
                .map_or("n/a".into(), |c| format!("{c:.2}"))
        );
    }
    if let Some(p) = &r.population {
        let _ = writeln!(o, "\n## Population mode\n");
        let _ = writeln!(
            o,
            "{} novel partners (the 5th-percentile woman, the 95th-percentile man, the 1st and 99th, then \
             sampled from ANSUR II statistics), one standard hug each: success {}.\n",
            p.partners,
            pct(&p.rate)
        );
        let _ = writeln!(
            o,
            "| stature percentile | success | `comfort_band` failures: force asked, not got | `comfort_band` failures: stopped asking early |"
        );
        let _ = writeln!(o, "|---|---|---|---|");
        for (bin, rate) in &p.by_stature {
            let hd = super::run::hold_demand_summary(r.trials.iter().filter(|t| {
                t.set == TrialSet::Population
                    && super::summary::stature_bin(t.stature_percentile) == bin
            }));
            let _ = writeln!(
                o,
                "| {} | {} | {} | {} |",
                &bin[3..],
                pct(rate),
                hd.comfort_failures - hd.comfort_failures_early,
                hd.comfort_failures_early
            );
        }
        let f = p
            .failures
            .iter()
            .map(|(k, v)| format!("{k}: {v}"))
            .collect::<Vec<_>>()
            .join(", ");
        let _ = writeln!(
            o,
            "\nFailed criteria: {}.\n",
            if f.is_empty() { "none".into() } else { f }
        );
        let _ = writeln!(
            o,
            "![success vs body size]({fig_prefix}population_size.png)\n"
        );
    }
    let _ = writeln!(o, "\n## Figures\n");
    let _ = writeln!(
        o,
        "- Phase and phase velocity over a long hug, a delayed start and a no-contact hug (Fig. 7): ![]({fig_prefix}fig7_online_phase.png)"
    );
    let _ = writeln!(
        o,
        "- Edge cases (Fig. 8): ![]({fig_prefix}fig8_edge_cases.png)"
    );
    let _ = writeln!(
        o,
        "- Inferred vs realised force, left arm, with the back reading (Fig. 9): ![]({fig_prefix}fig9_force_gap.png)\n"
    );
    let _ = writeln!(o, "## Success criteria\n");
    let _ = writeln!(o, "{CRITERIA_TEXT}");
    let c = &r.config.criteria;
    let _ = writeln!(
        o,
        "Thresholds: raised_fraction {}, max_raise_delay_s {}, early_raise_tolerance_s {}, min_both_arms_contact_s {}, \
         comfort_band_raw [{}, {}], safety_cap_raw {}, release_force_raw {}, release_opening_m {}, max_release_delay_s {}, \
         duration_tolerance_s {}, duration_fraction {}, rest_fraction {}, no_demand_raw {}, max_air_closure {}, \
         squeeze_raw {}, max_hold_after_done_s {}. Raw counts are 0.3 N each with the default sensor model.\n",
        c.raised_fraction,
        c.max_raise_delay_s,
        c.early_raise_tolerance_s,
        c.min_both_arms_contact_s,
        c.comfort_band_raw[0],
        c.comfort_band_raw[1],
        c.safety_cap_raw,
        c.release_force_raw,
        c.release_opening_m,
        c.max_release_delay_s,
        c.duration_tolerance_s,
        c.duration_fraction,
        c.rest_fraction,
        c.no_demand_raw,
        c.max_air_closure,
        c.squeeze_raw,
        c.max_hold_after_done_s
    );
    let t = &r.timings;
    let _ = writeln!(
        o,
        "## Timings\n\nWall {:.1} s ({} threads): training {:.1} s, trials {:.1} s for {:.0} s simulated ({:.1}× real time \
         over all threads). Timings are the only figures that change between runs with the same seed.",
        t.wall_s,
        t.threads,
        t.train_s,
        t.trials_s,
        t.simulated_s,
        if t.trials_s > 0.0 {
            t.simulated_s / t.trials_s
        } else {
            0.0
        }
    );
    o
}

/// The model's protocol results beside the scripted operator's on the same trials (the
/// teacher of the demos, through the same retargeter and robot), as a reference for
/// what the demonstrations showed. `operator_dir` is where the operator's files are,
/// relative to the report.
pub fn teacher_comparison_markdown(
    model: &OnlineResult,
    operator: &OnlineResult,
    operator_dir: &str,
) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "### The scripted operator on the same trials\n");
    let _ = writeln!(
        o,
        "The demonstrations' teacher — the scripted operator driving the same retargeter and \
         robot — judged by the same criteria on the same protocol trials (`hugbench online \
         --controller operator`; files in `{operator_dir}/`). It is the reference the model \
         learned from: where both fail, the demonstrations did not show how; where only the \
         model succeeds, it did better than its teacher.\n"
    );
    let (m, t) = (&model.success_rate, &operator.success_rate);
    let _ = writeln!(o, "| trials | model | scripted operator |\n|---|---|---|");
    let mut row = |name: &str, a: &Rate, b: &Rate| {
        let _ = writeln!(o, "| {name} | {} | {} |", pct(a), pct(b));
    };
    row("overall", &m.overall, &t.overall);
    row("seen partner", &m.seen, &t.seen);
    row("novel partners", &m.novel, &t.novel);
    row("standard hugs", &m.standard, &t.standard);
    row("edge cases", &m.edge_cases, &t.edge_cases);
    for (b, a) in &m.by_behaviour {
        if let Some(c) = t.by_behaviour.get(b) {
            row(b, a, c);
        }
    }
    let protocol = |r: &OnlineResult| {
        r.trials
            .iter()
            .filter(|x| x.set == TrialSet::Protocol)
            .map(|x| {
                (
                    (x.index, x.partner.clone(), x.behaviour.clone(), x.seed),
                    x.success,
                )
            })
            .collect::<BTreeMap<_, _>>()
    };
    let (pm, po) = (protocol(model), protocol(operator));
    if pm.keys().eq(po.keys()) {
        // [both, model only, operator only, neither]
        let mut n = [0usize; 4];
        for (a, b) in pm.values().zip(po.values()) {
            n[usize::from(!a) * 2 + usize::from(!b)] += 1;
        }
        let _ = writeln!(
            o,
            "\nTrial by trial: both succeed in {}, the model alone in {}, the operator alone in {}, \
             neither in {} (of {}).\n",
            n[0],
            n[1],
            n[2],
            n[3],
            pm.len()
        );
    } else {
        let _ = writeln!(
            o,
            "\nThe two runs' protocol trials differ (partners, behaviours or seeds), so they are \
             not compared trial by trial.\n"
        );
    }
    o
}
