//! Arm sides, arm parts and the 8 operator channels (4 per arm).

use serde::{Deserialize, Serialize};

/// Which arm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    /// The arm on +y.
    Left,
    /// The arm on −y.
    Right,
}

impl Side {
    /// Both sides, left first.
    pub const ALL: [Side; 2] = [Side::Left, Side::Right];

    /// Lower-case name used in link, joint and sensor names.
    pub fn name(&self) -> &'static str {
        match self {
            Side::Left => "left",
            Side::Right => "right",
        }
    }
}

/// A padded arm part carrying one sensor group and one operator channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ArmPart {
    /// The padded end effector beyond the wrist.
    Hand,
    /// Forearm half next to the wrist.
    ForearmDistal,
    /// Forearm half next to the elbow.
    ForearmProximal,
    /// Between shoulder and elbow.
    UpperArm,
}

impl ArmPart {
    /// All parts, hand first (the order of [`Channel::ALL`] within one arm).
    pub const ALL: [ArmPart; 4] = [
        ArmPart::Hand,
        ArmPart::ForearmDistal,
        ArmPart::ForearmProximal,
        ArmPart::UpperArm,
    ];

    /// Snake-case name.
    pub fn name(&self) -> &'static str {
        match self {
            ArmPart::Hand => "hand",
            ArmPart::ForearmDistal => "forearm_distal",
            ArmPart::ForearmProximal => "forearm_proximal",
            ArmPart::UpperArm => "upper_arm",
        }
    }
}

/// One of the 8 operator channels (the teleoperation suit's force sensors).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct Channel {
    pub side: Side,
    pub part: ArmPart,
}

impl Channel {
    /// Order: L hand, L forearm_distal, L forearm_proximal, L upper_arm, then the same for R.
    pub const ALL: [Channel; 8] = [
        Channel {
            side: Side::Left,
            part: ArmPart::Hand,
        },
        Channel {
            side: Side::Left,
            part: ArmPart::ForearmDistal,
        },
        Channel {
            side: Side::Left,
            part: ArmPart::ForearmProximal,
        },
        Channel {
            side: Side::Left,
            part: ArmPart::UpperArm,
        },
        Channel {
            side: Side::Right,
            part: ArmPart::Hand,
        },
        Channel {
            side: Side::Right,
            part: ArmPart::ForearmDistal,
        },
        Channel {
            side: Side::Right,
            part: ArmPart::ForearmProximal,
        },
        Channel {
            side: Side::Right,
            part: ArmPart::UpperArm,
        },
    ];

    /// Position in [`Channel::ALL`].
    pub fn index(&self) -> usize {
        let side = match self.side {
            Side::Left => 0,
            Side::Right => 4,
        };
        let part = match self.part {
            ArmPart::Hand => 0,
            ArmPart::ForearmDistal => 1,
            ArmPart::ForearmProximal => 2,
            ArmPart::UpperArm => 3,
        };
        side + part
    }

    /// E.g. `"left_hand"`, `"right_forearm_distal"`.
    pub fn name(&self) -> String {
        format!("{}_{}", self.side.name(), self.part.name())
    }

    /// Inverse of [`Channel::name`].
    pub fn from_name(name: &str) -> Option<Channel> {
        Channel::ALL.into_iter().find(|c| c.name() == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn index_matches_position_and_names_round_trip() {
        for (i, c) in Channel::ALL.iter().enumerate() {
            assert_eq!(c.index(), i);
            assert_eq!(Channel::from_name(&c.name()), Some(*c));
        }
        assert_eq!(Channel::from_name("left_elbow"), None);
    }
}
