//! Named degrees of freedom (DoFs), their kind and their role in the filter.

use serde::{Deserialize, Serialize};

use crate::error::{Result, data_err};

/// What a DoF measures. Force kinds get the OLS basis and take part in MIFS / grouping.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DofKind {
    /// Partner pose (e.g. a keypoint coordinate in pixels). Observed.
    Pose,
    /// A robot skin sensor or sensor group (raw counts). Observed; MIFS/grouping candidates.
    InputForce,
    /// A robot joint command (rad). Controlled.
    Joint,
    /// An operator force channel (raw). Controlled; the MIFS output variables.
    OperatorForce,
}

impl DofKind {
    /// The default role of this kind: poses and input forces are observed, the rest controlled.
    pub fn default_role(self) -> Role {
        match self {
            DofKind::Pose | DofKind::InputForce => Role::Observed,
            DofKind::Joint | DofKind::OperatorForce => Role::Controlled,
        }
    }

    /// Whether the DoF is a force (gets the OLS basis when OLS is enabled).
    pub fn is_force(self) -> bool {
        matches!(self, DofKind::InputForce | DofKind::OperatorForce)
    }
}

/// Whether the filter sees a DoF (observed) or only predicts it (controlled).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// Enters the measurement update.
    Observed,
    /// Masked from the update; predicted from the correlations learned in training.
    Controlled,
}

/// The columns of a demonstration: names (unique), kinds and roles, all of the same length.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DofLayout {
    /// Unique DoF names, one per column.
    pub names: Vec<String>,
    /// Kind of each DoF.
    pub kinds: Vec<DofKind>,
    /// Role of each DoF.
    pub roles: Vec<Role>,
}

impl DofLayout {
    /// A layout whose roles follow [`DofKind::default_role`].
    pub fn new(names: Vec<String>, kinds: Vec<DofKind>) -> Result<Self> {
        let roles = kinds.iter().map(|k| k.default_role()).collect();
        Self::with_roles(names, kinds, roles)
    }

    /// A layout with explicit roles.
    pub fn with_roles(names: Vec<String>, kinds: Vec<DofKind>, roles: Vec<Role>) -> Result<Self> {
        let l = DofLayout {
            names,
            kinds,
            roles,
        };
        l.validate()?;
        Ok(l)
    }

    /// Checks equal lengths, at least one DoF, unique non-empty names.
    pub fn validate(&self) -> Result<()> {
        let n = self.names.len();
        if n == 0 {
            return Err(data_err("DoF layout has no DoFs"));
        }
        if self.kinds.len() != n || self.roles.len() != n {
            return Err(data_err(format!(
                "DoF layout has {} names, {} kinds and {} roles (must be equal)",
                n,
                self.kinds.len(),
                self.roles.len()
            )));
        }
        let mut sorted: Vec<&str> = self.names.iter().map(String::as_str).collect();
        sorted.sort_unstable();
        if let Some(w) = sorted.windows(2).find(|w| w[0] == w[1]) {
            return Err(data_err(format!("DoF name `{}` appears twice", w[0])));
        }
        if sorted.first().is_some_and(|s| s.is_empty()) {
            return Err(data_err("a DoF has an empty name"));
        }
        Ok(())
    }

    /// Number of DoFs.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Whether the layout has no DoFs (never true for a validated layout).
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// Index of the DoF called `name`.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// Indices of the DoFs with the given role, in column order.
    pub fn indices_with_role(&self, role: Role) -> Vec<usize> {
        (0..self.len()).filter(|&i| self.roles[i] == role).collect()
    }

    /// Indices of the DoFs of the given kind, in column order.
    pub fn indices_of_kind(&self, kind: DofKind) -> Vec<usize> {
        (0..self.len()).filter(|&i| self.kinds[i] == kind).collect()
    }
}
