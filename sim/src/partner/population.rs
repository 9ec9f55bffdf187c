//! The partner population: ANSUR II (US Army 2012) body measurements per sex, sampled
//! jointly with a seeded RNG, plus habit variation and percentile bodies.
//!
//! Model (standard scores z ~ N(0, 1) per sex):
//! - stature and weight jointly normal with correlation `stature_weight_r`;
//! - chest depth and chest circumference each correlate with weight
//!   (`chest_depth_weight_r`, `chest_circumference_weight_r`);
//! - biacromial breadth correlates 0.45 with stature and 0.5 with weight;
//! - upper arm, forearm and hand lengths correlate `limb_stature_r` with stature;
//! - chest breadth follows from circumference C and depth D through the torso's
//!   rounded-rectangle cross-section (corner radius 0.35·D, see [`stadium_breadth`]).
//!
//! Draws falling outside the spec's validated ranges are redrawn (a truncated
//! normal), so every sampled spec validates.

use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::spec::{BodySpec, Habits, PartnerSpec, Sex, WrapStyle, check_range};
use super::stats::{normal_quantile, purpose, rng_stream, std_normal};
use crate::{Error, Result};

/// Mean and standard deviation of one measure (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measure {
    pub mean: f64,
    pub sd: f64,
}

const fn mm(mean: f64, sd: f64) -> Measure {
    Measure {
        mean: mean / 1000.0,
        sd: sd / 1000.0,
    }
}

/// One sex's row of the ANSUR II table (DESIGN.md §3), converted to m and kg.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnsurRow {
    pub stature: Measure,
    pub biacromial_breadth: Measure,
    pub chest_depth: Measure,
    pub chest_circumference: Measure,
    pub upper_arm_length: Measure,
    pub forearm_length: Measure,
    pub hand_length: Measure,
    pub weight: Measure,
}

/// ANSUR II men.
pub const ANSUR_MALE: AnsurRow = AnsurRow {
    stature: mm(1756.0, 69.0),
    biacromial_breadth: mm(416.0, 19.0),
    chest_depth: mm(254.0, 26.0),
    chest_circumference: mm(1059.0, 87.0),
    upper_arm_length: mm(335.0, 18.0),
    forearm_length: mm(268.0, 15.0),
    hand_length: mm(193.0, 10.0),
    weight: Measure {
        mean: 85.5,
        sd: 14.2,
    },
};

/// ANSUR II women.
pub const ANSUR_FEMALE: AnsurRow = AnsurRow {
    stature: mm(1629.0, 64.0),
    biacromial_breadth: mm(365.0, 18.0),
    chest_depth: mm(247.0, 27.0),
    chest_circumference: mm(947.0, 83.0),
    upper_arm_length: mm(311.0, 17.0),
    forearm_length: mm(241.0, 15.0),
    hand_length: mm(181.0, 10.0),
    weight: Measure {
        mean: 67.8,
        sd: 11.0,
    },
};

/// The table row of a sex.
pub fn ansur_row(sex: Sex) -> &'static AnsurRow {
    match sex {
        Sex::Male => &ANSUR_MALE,
        Sex::Female => &ANSUR_FEMALE,
    }
}

/// Corner radius of the torso cross-section as a fraction of chest depth.
pub const TORSO_CORNER_FRACTION: f64 = 0.35;

/// Chest breadth B of a rounded rectangle of depth D, corner radius r = 0.35·D and
/// perimeter C: C = 2(B − 2r) + 2(D − 2r) + 2πr.
pub fn stadium_breadth(circumference_m: f64, depth_m: f64) -> f64 {
    let r = TORSO_CORNER_FRACTION * depth_m;
    0.5 * (circumference_m - 2.0 * depth_m + (8.0 - 2.0 * std::f64::consts::PI) * r)
}

/// Population parameters. Defaults: an even sex mix and correlations typical of
/// ANSUR II.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Population {
    /// Probability that a sampled partner is drawn from the male row (0–1).
    pub male_fraction: f64,
    /// Correlation of stature and weight within a sex (−0.95–0.95).
    pub stature_weight_r: f64,
    /// Correlation of chest depth with weight (0–0.99).
    pub chest_depth_weight_r: f64,
    /// Correlation of chest circumference with weight (0–0.99).
    pub chest_circumference_weight_r: f64,
    /// Correlation of limb lengths with stature (0–0.99).
    pub limb_stature_r: f64,
    /// Draw habits too (otherwise every partner gets `Habits::default()`).
    pub vary_habits: bool,
}

impl Default for Population {
    fn default() -> Self {
        Self {
            male_fraction: 0.5,
            stature_weight_r: 0.5,
            chest_depth_weight_r: 0.8,
            chest_circumference_weight_r: 0.9,
            limb_stature_r: 0.8,
            vary_habits: true,
        }
    }
}

/// Standard score correlated `r` with `z` (unit variance).
fn correlated(z: f64, r: f64, e: f64) -> f64 {
    r * z + (1.0 - r * r).max(0.0).sqrt() * e
}

/// Standard score with correlations `c1`, `c2` to two standard scores `z1`, `z2`
/// that correlate `r12` with each other.
fn correlated2(z1: f64, z2: f64, r12: f64, c1: f64, c2: f64, e: f64) -> f64 {
    let det = 1.0 - r12 * r12;
    let a = (c1 - r12 * c2) / det;
    let b = (c2 - r12 * c1) / det;
    let explained = a * a + b * b + 2.0 * a * b * r12;
    a * z1 + b * z2 + (1.0 - explained).max(0.0).sqrt() * e
}

/// Standard scores of one body, in the order of [`body_from_scores`].
struct Scores {
    stature: f64,
    weight: f64,
    biacromial: f64,
    chest_depth: f64,
    chest_circumference: f64,
    upper_arm: f64,
    forearm: f64,
    hand: f64,
}

fn body_from_scores(sex: Sex, z: &Scores) -> BodySpec {
    let row = ansur_row(sex);
    let v = |m: Measure, z: f64| m.mean + m.sd * z;
    let depth = v(row.chest_depth, z.chest_depth);
    let circumference = v(row.chest_circumference, z.chest_circumference);
    BodySpec {
        sex,
        stature_m: v(row.stature, z.stature),
        weight_kg: v(row.weight, z.weight),
        biacromial_breadth_m: v(row.biacromial_breadth, z.biacromial),
        chest_depth_m: depth,
        chest_circumference_m: circumference,
        chest_breadth_m: stadium_breadth(circumference, depth),
        upper_arm_length_m: v(row.upper_arm_length, z.upper_arm),
        forearm_length_m: v(row.forearm_length, z.forearm),
        hand_length_m: v(row.hand_length, z.hand),
    }
}

impl Population {
    /// Checks the parameters; errors name the field.
    pub fn validate(&self) -> Result<()> {
        check_range("population.male_fraction", self.male_fraction, 0.0, 1.0, "")?;
        check_range(
            "population.stature_weight_r",
            self.stature_weight_r,
            -0.95,
            0.95,
            "",
        )?;
        check_range(
            "population.chest_depth_weight_r",
            self.chest_depth_weight_r,
            0.0,
            0.99,
            "",
        )?;
        check_range(
            "population.chest_circumference_weight_r",
            self.chest_circumference_weight_r,
            0.0,
            0.99,
            "",
        )?;
        check_range(
            "population.limb_stature_r",
            self.limb_stature_r,
            0.0,
            0.99,
            "",
        )
    }

    /// One body of the given sex (redrawn until it validates).
    pub fn sample_body(&self, sex: Sex, rng: &mut ChaCha8Rng) -> Result<BodySpec> {
        for _ in 0..1000 {
            let zs = std_normal(rng);
            let zw = correlated(zs, self.stature_weight_r, std_normal(rng));
            let z = Scores {
                stature: zs,
                weight: zw,
                biacromial: correlated2(zs, zw, self.stature_weight_r, 0.45, 0.5, std_normal(rng)),
                chest_depth: correlated(zw, self.chest_depth_weight_r, std_normal(rng)),
                chest_circumference: correlated(
                    zw,
                    self.chest_circumference_weight_r,
                    std_normal(rng),
                ),
                upper_arm: correlated(zs, self.limb_stature_r, std_normal(rng)),
                forearm: correlated(zs, self.limb_stature_r, std_normal(rng)),
                hand: correlated(zs, 0.7 * self.limb_stature_r / 0.8, std_normal(rng)),
            };
            let body = body_from_scores(sex, &z);
            if body.validate().is_ok() {
                return Ok(body);
            }
        }
        Err(Error::Invalid {
            field: "population".into(),
            reason: "1000 draws in a row fell outside the valid body ranges".into(),
        })
    }

    /// Habits drawn around the defaults (documented spreads, all inside the ranges).
    pub fn sample_habits(&self, rng: &mut ChaCha8Rng) -> Habits {
        let d = Habits::default();
        if !self.vary_habits {
            return d;
        }
        let mut u = |lo: f64, hi: f64| rng.random_range(lo..hi);
        let walk = u(0.35, 0.75);
        let start = u(0.2, 1.5);
        let raise_delay = u(0.3, 1.5);
        let raise_dur = u(0.6, 1.4);
        let wrap_dur = u(0.8, 1.6);
        let under = u(0.0, 1.0) < 0.7;
        let strength = u(0.1, 0.4);
        let press = u(10.0, 40.0);
        let short = u(1.0, 2.2);
        let long = u(3.0, 6.0);
        let release = u(0.4, 0.9);
        let gain = u(0.3, 1.5);
        let response = u(0.2, 0.5);
        let noise = u(0.05, 0.15);
        Habits {
            walk_speed_m_s: walk,
            start_delay_s: start,
            arm_raise_delay_s: raise_delay,
            arm_raise_duration_s: raise_dur,
            wrap_duration_s: wrap_dur,
            wrap: if under {
                WrapStyle::Under
            } else {
                WrapStyle::Over
            },
            squeeze_strength: strength,
            chest_press_n: press,
            short_hold_s: short,
            long_hold_s: long,
            release_duration_s: release,
            response_gain: gain,
            response_time_s: response,
            trial_noise: noise,
            ..d
        }
    }

    /// `n` partners named `p000`, `p001`, … from one seeded stream: the same
    /// (parameters, n, seed) always give the same specs, and the first k of n are
    /// the k partners of a shorter run.
    pub fn sample(&self, n: usize, seed: u64) -> Result<Vec<PartnerSpec>> {
        self.validate()?;
        let mut rng = rng_stream(seed, purpose::POPULATION);
        let mut out = Vec::with_capacity(n);
        for i in 0..n {
            let sex = if rng.random_range(0.0..1.0) < self.male_fraction {
                Sex::Male
            } else {
                Sex::Female
            };
            let body = self.sample_body(sex, &mut rng)?;
            let habits = self.sample_habits(&mut rng);
            out.push(PartnerSpec {
                name: format!("p{i:03}"),
                body,
                habits,
            });
        }
        Ok(out)
    }
}

/// `n` partners from the default population.
pub fn sample_population(n: usize, seed: u64) -> Result<Vec<PartnerSpec>> {
    Population::default().sample(n, seed)
}

impl BodySpec {
    /// The body whose every measure sits at percentile `p` (0.01–0.99) of the sex's
    /// marginal distribution — e.g. `at_percentile(Sex::Female, 0.05)` for a small
    /// woman, `at_percentile(Sex::Male, 0.95)` for a large man.
    pub fn at_percentile(sex: Sex, p: f64) -> Result<BodySpec> {
        check_range("percentile", p, 0.01, 0.99, "")?;
        let z = normal_quantile(p);
        let scores = Scores {
            stature: z,
            weight: z,
            biacromial: z,
            chest_depth: z,
            chest_circumference: z,
            upper_arm: z,
            forearm: z,
            hand: z,
        };
        let body = body_from_scores(sex, &scores);
        body.validate()?;
        Ok(body)
    }

    /// Percentile (0–1) of this body's stature within its sex.
    pub fn stature_percentile(&self) -> f64 {
        let m = ansur_row(self.sex).stature;
        super::stats::normal_cdf((self.stature_m - m.mean) / m.sd)
    }

    /// Percentile (0–1) of this body's weight within its sex.
    pub fn weight_percentile(&self) -> f64 {
        let m = ansur_row(self.sex).weight;
        super::stats::normal_cdf((self.weight_kg - m.mean) / m.sd)
    }
}

impl PartnerSpec {
    /// A partner with a percentile body (see [`BodySpec::at_percentile`]) and
    /// default habits, named e.g. `female_p05`.
    pub fn at_percentile(sex: Sex, p: f64) -> Result<PartnerSpec> {
        let body = BodySpec::at_percentile(sex, p)?;
        let tag = match sex {
            Sex::Male => "male",
            Sex::Female => "female",
        };
        Ok(PartnerSpec {
            name: format!("{tag}_p{:02}", (p * 100.0).round() as i64),
            body,
            habits: Habits::default(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stadium_breadth_is_consistent_with_its_perimeter() {
        let (b, d) = (stadium_breadth(1.0, 0.25), 0.25);
        let r = TORSO_CORNER_FRACTION * d;
        let perimeter = 2.0 * (b - 2.0 * r) + 2.0 * (d - 2.0 * r) + 2.0 * std::f64::consts::PI * r;
        assert!((perimeter - 1.0).abs() < 1e-12);
    }

    #[test]
    fn correlated2_hits_both_targets() {
        // Population covariance from the coefficients: corr(z, z1) = a + b r12.
        let (r12, c1, c2): (f64, f64, f64) = (0.5, 0.45, 0.5);
        let det = 1.0 - r12 * r12;
        let a = (c1 - r12 * c2) / det;
        let b = (c2 - r12 * c1) / det;
        assert!((a + b * r12 - c1).abs() < 1e-12);
        assert!((a * r12 + b - c2).abs() < 1e-12);
        // And the helper uses exactly these coefficients.
        assert!((correlated2(1.0, 0.0, r12, c1, c2, 0.0) - a).abs() < 1e-12);
        assert!((correlated2(0.0, 1.0, r12, c1, c2, 0.0) - b).abs() < 1e-12);
    }
}
