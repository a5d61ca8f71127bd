//! What holds the rotor at d1 and d4: the AMBs with their controller, or
//! plain linear bearings. One enum, read from the rotor file (`[bearings]`)
//! or the command line (`amb`, `linear:K:C`), and one place that turns each
//! kind into a state model ([`crate::RotorAmbSystem::state_model`]): a third
//! kind is a variant here and an arm there.

use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::error::{Result, RotorError};

/// The bearings at d1 and d4.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", try_from = "RawBearings")]
pub enum Bearings {
    /// The AMBs of `[amb]` with the controller of `[controller]` (the closed
    /// loop of Eq. (15)-(16)).
    #[default]
    Amb,
    /// Isotropic linear bearings *instead of* the AMBs: stiffness and
    /// damping at the y and z DOFs of d1 and d4, no negative stiffness, no
    /// controller. For comparisons with conventional rotordynamics codes
    /// (and, with a stiff `k`, the pinned-pinned rotor).
    Linear {
        stiffness_n_m: f64,
        damping_n_s_m: f64,
    },
}

/// The `[bearings]` table as written: read through this so that a key of
/// another kind (`stiffness_n_m` under `kind = "amb"`) is refused, not
/// dropped (serde's tagged unit variants ignore unknown keys).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBearings {
    kind: String,
    stiffness_n_m: Option<f64>,
    damping_n_s_m: Option<f64>,
}

impl TryFrom<RawBearings> for Bearings {
    type Error = String;

    fn try_from(r: RawBearings) -> std::result::Result<Self, String> {
        match (r.kind.as_str(), r.stiffness_n_m, r.damping_n_s_m) {
            ("amb", None, None) => Ok(Bearings::Amb),
            ("amb", _, _) => Err(
                "`stiffness_n_m` and `damping_n_s_m` belong to kind = \"linear\", not \"amb\""
                    .into(),
            ),
            ("linear", Some(stiffness_n_m), Some(damping_n_s_m)) => Ok(Bearings::Linear {
                stiffness_n_m,
                damping_n_s_m,
            }),
            ("linear", _, _) => Err(
                "kind = \"linear\" needs `stiffness_n_m` [N/m] and `damping_n_s_m` [N s/m]".into(),
            ),
            (k, _, _) => Err(format!(
                "unknown bearing kind `{k}`: expected \"amb\" or \"linear\""
            )),
        }
    }
}

impl Bearings {
    pub fn describe(&self) -> String {
        match self {
            Bearings::Amb => "AMBs with controller (closed loop)".into(),
            Bearings::Linear {
                stiffness_n_m,
                damping_n_s_m,
            } => format!(
                "linear bearings K = {stiffness_n_m:e} N/m, C = {damping_n_s_m:e} N s/m at d1, d4 (no AMB, no controller)"
            ),
        }
    }

    /// Refuses negative or non-finite coefficients (`bearings.*`).
    pub fn validate(&self) -> Result<()> {
        if let Bearings::Linear {
            stiffness_n_m,
            damping_n_s_m,
        } = *self
        {
            for (name, v) in [
                ("bearings.stiffness_n_m", stiffness_n_m),
                ("bearings.damping_n_s_m", damping_n_s_m),
            ] {
                if !(v.is_finite() && v >= 0.0) {
                    return Err(RotorError::invalid(name, v, "must be finite and >= 0"));
                }
            }
        }
        Ok(())
    }
}

impl FromStr for Bearings {
    type Err = String;

    /// `amb` or `linear:K:C` (K [N/m], C [N s/m]).
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        if s == "amb" {
            return Ok(Bearings::Amb);
        }
        let parts: Vec<&str> = s.split(':').collect();
        match parts.as_slice() {
            ["linear", k, c] => {
                let num = |name: &str, v: &str| -> std::result::Result<f64, String> {
                    let x: f64 = v
                        .trim()
                        .parse()
                        .map_err(|_| format!("{name} `{v}` is not a number"))?;
                    if !x.is_finite() || x < 0.0 {
                        return Err(format!("{name} = {x} must be finite and >= 0"));
                    }
                    Ok(x)
                };
                Ok(Bearings::Linear {
                    stiffness_n_m: num("stiffness K [N/m]", k)?,
                    damping_n_s_m: num("damping C [N s/m]", c)?,
                })
            }
            _ => Err(
                "expected `amb` or `linear:K:C` (K [N/m], C [N s/m], both >= 0), e.g. `linear:1e6:0`"
                    .into(),
            ),
        }
    }
}
