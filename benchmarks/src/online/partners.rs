//! Who the robot hugs: the paper protocol's seen and novel partners, and the
//! population-mode partners sampled across the anthropometric range.

use std::path::Path;

use serde::{Deserialize, Serialize};
use sim::partner::{PartnerSpec, Population, Sex, read_partners};

use crate::error::{Error, Result};
use crate::generate::{PARTICIPANTS_FILE, Participant, read_participants};

/// One partner of the online tests.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OnlinePartner {
    /// Body and habits.
    pub spec: PartnerSpec,
    /// Whether the model was trained on this partner's demonstrations.
    pub seen: bool,
    /// Where the partner comes from.
    pub source: String,
}

/// Participants listed by `path`: a `partners.toml` of `hugbench generate` (with seen
/// flags) or a plain `[[partner]]` list (seen = trained on, by name).
fn read_any(path: &Path, trained_on: &[String]) -> Result<Vec<Participant>> {
    if let Ok(p) = read_participants(path) {
        return Ok(p);
    }
    let specs = read_partners(path).map_err(|e| Error::invalid(path, "partners", e.to_string()))?;
    Ok(specs
        .into_iter()
        .map(|spec| Participant {
            seen: trained_on.contains(&spec.name),
            demos: 0,
            spec,
        })
        .collect())
}

/// The paper protocol's partners: the first seen participant the model was trained on,
/// then `novel` participants not seen in training, from `partners` or the dataset's
/// `partners.toml`.
pub fn protocol_partners(
    data_dir: &Path,
    partners: Option<&Path>,
    trained_on: &[String],
    novel: usize,
) -> Result<Vec<OnlinePartner>> {
    let default = data_dir.join(PARTICIPANTS_FILE);
    let path = partners.unwrap_or(&default);
    if !path.exists() {
        return Err(Error::invalid(
            path,
            "partners",
            "missing: pass --partners FILE or use a dataset written by `hugbench generate`",
        ));
    }
    let list = read_any(path, trained_on)?;
    // The file name only: outputs must not depend on where the dataset lives.
    let label = match partners {
        None => format!("the dataset's {PARTICIPANTS_FILE}"),
        Some(p) => p.file_name().map_or_else(
            || p.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        ),
    };
    let seen = list
        .iter()
        .find(|p| p.seen && trained_on.contains(&p.spec.name))
        .ok_or_else(|| {
            Error::invalid(
                path,
                "participant",
                "no participant is both marked seen and among the dataset's kept demos",
            )
        })?;
    let mut out = vec![OnlinePartner {
        spec: seen.spec.clone(),
        seen: true,
        source: format!("training participant ({label})"),
    }];
    let novel_list: Vec<&Participant> = list
        .iter()
        .filter(|p| !p.seen && !trained_on.contains(&p.spec.name))
        .take(novel)
        .collect();
    if novel_list.len() < novel {
        return Err(Error::invalid(
            path,
            "participant",
            format!(
                "{} novel participants (seen = false, not in the training demos) but the protocol needs {novel}",
                novel_list.len()
            ),
        ));
    }
    for p in novel_list {
        out.push(OnlinePartner {
            spec: p.spec.clone(),
            seen: false,
            source: format!("novel participant ({label})"),
        });
    }
    Ok(out)
}

/// `n` novel partners across the anthropometric range: first the extremes (a 5th
/// percentile woman, a 95th percentile man, then 1st and 99th — beyond the usual
/// design range), then partners sampled from the default population (ANSUR II body
/// statistics, varied habits) with `seed`. Names `pop-…`.
pub fn population_partners(n: usize, seed: u64) -> Result<Vec<OnlinePartner>> {
    let extremes = [
        (Sex::Female, 0.05),
        (Sex::Male, 0.95),
        (Sex::Female, 0.01),
        (Sex::Male, 0.99),
    ];
    let mut out = Vec::with_capacity(n);
    for &(sex, p) in extremes.iter().take(n) {
        let mut spec = PartnerSpec::at_percentile(sex, p)
            .map_err(|e| Error::arg("population", e.to_string()))?;
        spec.name = format!("pop-{}", spec.name);
        out.push(OnlinePartner {
            spec,
            seen: false,
            source: format!("percentile body ({:.0}th, default habits)", p * 100.0),
        });
    }
    let rest = n.saturating_sub(out.len());
    let sampled = Population {
        vary_habits: true,
        ..Population::default()
    }
    .sample(rest, seed)
    .map_err(|e| Error::arg("population", e.to_string()))?;
    for mut spec in sampled {
        spec.name = format!("pop-{}", spec.name);
        out.push(OnlinePartner {
            spec,
            seen: false,
            source: "sampled from the population".into(),
        });
    }
    Ok(out)
}
