//! Sensor manifest (TOML): 61 pads, 14 groups, operator channels.
//!
//! ```toml
//! count = 61
//! groups = ["left_hand", ...]
//! [[sensor]]
//! name = "left_hand_0"
//! link = "left_link7"
//! xyz = [0.0, 0.0, 0.1]          # pad centre in the link frame (m)
//! rpy = [0.0, 0.0, 0.0]          # URDF roll-pitch-yaw; pad local +z = outward normal
//! half_extents = [0.05, 0.1, 0.01]
//! group = "left_hand"
//! channel = "left_hand"          # arm sensors only
//! ```

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use serde::Deserialize;

use crate::channel::Channel;
use crate::error::{Error, Result};
use crate::model::{GROUP_COUNT, Link, SENSOR_COUNT, SensorSpec};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ManifestFile {
    count: usize,
    groups: Vec<String>,
    #[serde(default)]
    sensor: Vec<SensorEntry>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SensorEntry {
    name: String,
    link: String,
    xyz: [f64; 3],
    rpy: [f64; 3],
    half_extents: [f64; 3],
    group: String,
    channel: Option<String>,
}

fn invalid(file: &str, element: impl Into<String>, reason: impl Into<String>) -> Error {
    Error::Invalid {
        file: file.to_string(),
        element: element.into(),
        reason: reason.into(),
    }
}

pub(crate) fn parse(
    text: &str,
    file: &str,
    links: &[Link],
) -> Result<(Vec<SensorSpec>, Vec<String>)> {
    let m: ManifestFile =
        toml::from_str(text).map_err(|e| invalid(file, "manifest", e.to_string()))?;
    if m.count != SENSOR_COUNT {
        return Err(invalid(
            file,
            "count",
            format!("declares {} sensors; the robot has {SENSOR_COUNT}", m.count),
        ));
    }
    if m.sensor.len() != m.count {
        return Err(invalid(
            file,
            "sensor",
            format!("lists {} sensors but count = {}", m.sensor.len(), m.count),
        ));
    }
    if m.groups.len() != GROUP_COUNT {
        return Err(invalid(
            file,
            "groups",
            format!("lists {} groups; expected {GROUP_COUNT}", m.groups.len()),
        ));
    }
    for (i, g) in m.groups.iter().enumerate() {
        if m.groups[..i].contains(g) {
            return Err(invalid(file, "groups", format!("duplicate group `{g}`")));
        }
    }
    let mut sensors = Vec::with_capacity(m.sensor.len());
    for (i, s) in m.sensor.iter().enumerate() {
        let el = format!("sensor `{}` (#{i})", s.name);
        if m.sensor[..i].iter().any(|o| o.name == s.name) {
            return Err(invalid(file, el, "duplicate sensor name"));
        }
        let link = links.iter().position(|l| l.name == s.link).ok_or_else(|| {
            invalid(
                file,
                format!("{el} link"),
                format!("unknown link `{}`", s.link),
            )
        })?;
        let finite = |v: &[f64; 3]| v.iter().all(|x| x.is_finite());
        if !finite(&s.xyz) {
            return Err(invalid(
                file,
                format!("{el} xyz"),
                format!("{:?} is not finite", s.xyz),
            ));
        }
        if !finite(&s.rpy) {
            return Err(invalid(
                file,
                format!("{el} rpy"),
                format!("{:?} is not finite", s.rpy),
            ));
        }
        if !s.half_extents.iter().all(|h| h.is_finite() && *h > 0.0) {
            return Err(invalid(
                file,
                format!("{el} half_extents"),
                format!("{:?} must be finite and > 0", s.half_extents),
            ));
        }
        let group = m.groups.iter().position(|g| *g == s.group).ok_or_else(|| {
            invalid(
                file,
                format!("{el} group"),
                format!("unknown group `{}`", s.group),
            )
        })?;
        let channel = match &s.channel {
            None => None,
            Some(c) => Some(Channel::from_name(c).ok_or_else(|| {
                invalid(
                    file,
                    format!("{el} channel"),
                    format!("unknown channel `{c}`"),
                )
            })?),
        };
        let pose = Isometry3::from_parts(
            Translation3::new(s.xyz[0], s.xyz[1], s.xyz[2]),
            UnitQuaternion::from_euler_angles(s.rpy[0], s.rpy[1], s.rpy[2]),
        );
        sensors.push(SensorSpec {
            name: s.name.clone(),
            link,
            link_name: s.link.clone(),
            pose,
            half_extents: Vector3::from(s.half_extents),
            group,
            channel,
        });
    }
    for (g, name) in m.groups.iter().enumerate() {
        if !sensors.iter().any(|s| s.group == g) {
            return Err(invalid(
                file,
                format!("group `{name}`"),
                "no sensor in this group",
            ));
        }
    }
    for ch in Channel::ALL {
        if !sensors.iter().any(|s| s.channel == Some(ch)) {
            return Err(invalid(
                file,
                format!("channel `{}`", ch.name()),
                "no sensor feeds this channel",
            ));
        }
    }
    Ok((sensors, m.groups))
}
