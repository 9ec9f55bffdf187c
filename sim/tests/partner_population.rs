//! Population sampling: determinism, marginals, correlations, percentiles.

use sim::partner::population::{ANSUR_FEMALE, ANSUR_MALE, Population};
use sim::partner::segments::{BodyGeometry, winter};
use sim::partner::stats::pearson;
use sim::partner::*;

#[test]
fn sampling_is_deterministic_and_prefix_stable() {
    let a = sample_population(40, 7).expect("a");
    let b = sample_population(40, 7).expect("b");
    assert_eq!(a, b);
    let c = sample_population(40, 8).expect("c");
    assert_ne!(a, c);
    let short = sample_population(10, 7).expect("short");
    assert_eq!(&a[..10], &short[..]);
    assert_eq!(a[3].name, "p003");
    for s in &a {
        s.validate().expect("sampled specs validate");
    }
}

#[test]
fn marginals_and_correlations_match_the_model() {
    let pop = Population {
        male_fraction: 1.0,
        ..Population::default()
    };
    let specs = pop.sample(2000, 42).expect("sample");
    let col = |f: &dyn Fn(&PartnerSpec) -> f64| specs.iter().map(f).collect::<Vec<f64>>();
    let weight = col(&|s| s.body.weight_kg);
    let stature = col(&|s| s.body.stature_m);
    let depth = col(&|s| s.body.chest_depth_m);
    let breadth = col(&|s| s.body.chest_breadth_m);
    let circ = col(&|s| s.body.chest_circumference_m);
    let forearm = col(&|s| s.body.forearm_length_m);

    let r_depth = pearson(&weight, &depth);
    assert!(
        (0.7..=0.9).contains(&r_depth),
        "weight–chest depth r = {r_depth}"
    );
    let r_breadth = pearson(&weight, &breadth);
    assert!(
        (0.65..=0.9).contains(&r_breadth),
        "weight–chest breadth r = {r_breadth}"
    );
    let r_circ = pearson(&weight, &circ);
    assert!(
        (0.85..=0.95).contains(&r_circ),
        "weight–circumference r = {r_circ}"
    );
    let r_sw = pearson(&stature, &weight);
    assert!((0.42..=0.58).contains(&r_sw), "stature–weight r = {r_sw}");
    let r_limb = pearson(&stature, &forearm);
    assert!(
        (0.74..=0.86).contains(&r_limb),
        "stature–forearm r = {r_limb}"
    );

    // Means within 4 standard errors of the table (truncation at the valid
    // ranges is > 4 sd away for stature).
    let n = stature.len() as f64;
    let mean = stature.iter().sum::<f64>() / n;
    let se = ANSUR_MALE.stature.sd / n.sqrt();
    assert!(
        (mean - ANSUR_MALE.stature.mean).abs() < 4.0 * se,
        "stature mean {mean}"
    );
    let sd = (stature.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    assert!(
        (sd / ANSUR_MALE.stature.sd - 1.0).abs() < 0.08,
        "stature sd {sd}"
    );
}

#[test]
fn sex_mixture_follows_the_fraction() {
    let specs = Population {
        male_fraction: 0.3,
        ..Population::default()
    }
    .sample(2000, 5)
    .expect("s");
    let males = specs.iter().filter(|s| s.body.sex == Sex::Male).count() as f64 / 2000.0;
    // 4 standard errors of a binomial proportion.
    assert!(
        (males - 0.3).abs() < 4.0 * (0.3f64 * 0.7 / 2000.0).sqrt(),
        "male share {males}"
    );
    let women: Vec<f64> = specs
        .iter()
        .filter(|s| s.body.sex == Sex::Female)
        .map(|s| s.body.stature_m)
        .collect();
    let mean = women.iter().sum::<f64>() / women.len() as f64;
    assert!(
        (mean - ANSUR_FEMALE.stature.mean).abs()
            < 4.0 * ANSUR_FEMALE.stature.sd / (women.len() as f64).sqrt()
    );
}

#[test]
fn percentile_bodies() {
    let z95 = 1.644_853_627;
    let big = BodySpec::at_percentile(Sex::Male, 0.95).expect("95th");
    assert!((big.stature_m - (ANSUR_MALE.stature.mean + z95 * ANSUR_MALE.stature.sd)).abs() < 1e-6);
    assert!((big.weight_kg - (ANSUR_MALE.weight.mean + z95 * ANSUR_MALE.weight.sd)).abs() < 1e-4);
    assert!((big.stature_percentile() - 0.95).abs() < 1e-5);
    let small = BodySpec::at_percentile(Sex::Female, 0.05).expect("5th");
    assert!((small.weight_percentile() - 0.05).abs() < 1e-5);
    let median = BodySpec::at_percentile(Sex::Male, 0.5).expect("50th");
    assert!((median.chest_depth_m - ANSUR_MALE.chest_depth.mean).abs() < 1e-9);
    assert!(small.chest_depth_m < median.chest_depth_m && median.chest_depth_m < big.chest_depth_m);
    assert!(small.stature_m < median.stature_m && median.stature_m < big.stature_m);
    assert!(BodySpec::at_percentile(Sex::Male, 1.0).is_err());
    assert!(BodySpec::at_percentile(Sex::Male, f64::NAN).is_err());
    let p = PartnerSpec::at_percentile(Sex::Female, 0.05).expect("spec");
    assert_eq!(p.name, "female_p05");
    p.validate().expect("valid");
}

#[test]
fn segment_masses_are_winter_fractions() {
    let body = BodySpec::at_percentile(Sex::Female, 0.3).expect("body");
    let g = BodyGeometry::new(&body);
    assert!((g.hand_mass_kg - winter::HAND * body.weight_kg).abs() < 1e-12);
    assert!((g.forearm_mass_kg - winter::FOREARM * body.weight_kg).abs() < 1e-12);
    assert!((g.upper_arm_mass_kg - winter::UPPER_ARM * body.weight_kg).abs() < 1e-12);
    assert!((g.trunk_mass_kg - winter::TRUNK * body.weight_kg).abs() < 1e-12);
}
