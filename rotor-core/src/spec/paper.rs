//! The paper's nine fault cases (three segments x near-left, centre,
//! near-right; xi_s = xi_b = 0.7, L_d = 0.02 m) on its 6-node meshes.

use std::fmt;
use std::str::FromStr;

use super::{RotorSpec, Segment};
use crate::error::{Result, RotorError};
use crate::fault::{FaultPosition, ShaftFault};

/// One of the paper's cases, e.g. `paper-s2-centre` (Fig. 6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct PaperCase {
    pub segment: Segment,
    pub position: FaultPosition,
}

impl PaperCase {
    /// xi_s = xi_b of the paper's faults.
    pub const XI: f64 = 0.7;
    /// L_d of the paper's faults \[m\].
    pub const DAMAGE_LENGTH_M: f64 = 0.02;

    /// All nine, by segment then position.
    pub fn all() -> [PaperCase; 9] {
        std::array::from_fn(|k| PaperCase {
            segment: Segment::ALL[k / 3],
            position: FaultPosition::ALL[k % 3],
        })
    }

    /// The paper's mesh for a fault in `segment`: 3 elements there, 1 in the
    /// other two (6 nodes, 5 elements, 48 plant states).
    pub fn elements_per_segment(segment: Segment) -> [usize; 3] {
        let mut n = [1; 3];
        n[segment.index()] = 3;
        n
    }

    /// The paper's fault for this case.
    pub fn fault(&self) -> ShaftFault {
        ShaftFault::paper(self.segment, self.position, Self::DAMAGE_LENGTH_M, Self::XI)
    }

    /// `base` with this case's fault and the paper's mesh for it.
    pub fn apply(&self, base: &RotorSpec) -> RotorSpec {
        let mut s = base.clone();
        s.shaft.elements_per_segment = Self::elements_per_segment(self.segment);
        s.fault = Some(self.fault());
        s
    }

    /// The healthy reference on the same mesh (xi = 1).
    pub fn apply_healthy(&self, base: &RotorSpec) -> RotorSpec {
        self.apply(base).healthy_twin()
    }
}

impl fmt::Display for PaperCase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "paper-{}-{}", self.segment.name(), self.position.name())
    }
}

impl FromStr for PaperCase {
    type Err = RotorError;

    /// `paper-s1-near-left` .. `paper-s3-near-right` (`center` accepted).
    fn from_str(name: &str) -> Result<PaperCase> {
        let bad = || {
            RotorError::invalid(
                "case",
                name,
                "expected paper-<s1|s2|s3>-<near-left|centre|near-right>",
            )
        };
        let rest = name.strip_prefix("paper-").ok_or_else(bad)?;
        let (seg, pos) = rest.split_once('-').ok_or_else(bad)?;
        let segment = *Segment::ALL
            .iter()
            .find(|s| s.name() == seg)
            .ok_or_else(bad)?;
        let position = FaultPosition::from_name(pos).ok_or_else(bad)?;
        Ok(PaperCase { segment, position })
    }
}
