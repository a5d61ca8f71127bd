//! The shaft fault: a damaged zone whose element stiffness is Eq. (13)-(14),
//! placed by segment and paper position or by its absolute start.
//!
//! This module is the one place that knows how a zone is placed: the
//! mesher asks it for the zone's ends ([`ShaftFault::zone`]), the FMU and
//! the readers of recorded runs ask it for the truth ([`ShaftTruth`]).

use serde::{Deserialize, Serialize};

use crate::error::{Result, RotorError};
use crate::spec::{RotorSpec, Segment};

/// A zone placed by its start that ends closer than this fraction of the
/// shaft's length to a disc or shaft end is moved against it
/// ([`ShaftFault::zone`]); 1.1 mm on the default 0.45 m shaft.
pub const SLIVER: f64 = 2.5e-3;

/// Where a damage zone sits inside its segment (the paper's three places).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FaultPosition {
    /// Starts at the segment's left disc.
    NearLeft,
    /// Centred in the segment.
    #[serde(alias = "center")]
    Centre,
    /// Ends at the segment's right disc.
    NearRight,
}

impl FaultPosition {
    pub const ALL: [FaultPosition; 3] = [
        FaultPosition::NearLeft,
        FaultPosition::Centre,
        FaultPosition::NearRight,
    ];

    pub fn name(self) -> &'static str {
        ["near-left", "centre", "near-right"][self as usize]
    }

    /// `near-left`, `centre` (or `center`), `near-right`.
    pub fn from_name(name: &str) -> Option<FaultPosition> {
        match name {
            "near-left" => Some(FaultPosition::NearLeft),
            "centre" | "center" => Some(FaultPosition::Centre),
            "near-right" => Some(FaultPosition::NearRight),
            _ => None,
        }
    }

    /// Start of a zone of `length_m` at this place in the segment `[l, r]` \[m\].
    pub fn zone_start(self, l: f64, r: f64, length_m: f64) -> f64 {
        match self {
            FaultPosition::NearLeft => l,
            FaultPosition::Centre => l + 0.5 * (r - l - length_m),
            FaultPosition::NearRight => r - length_m,
        }
    }
}

/// How a zone is placed: the paper's way, or anywhere by its start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Placement {
    Paper {
        segment: Segment,
        position: FaultPosition,
    },
    Start {
        start_m: f64,
    },
}

/// A damaged zone of the shaft (Eq. 13-14), placed either by `segment` +
/// `position` or by its absolute start `start_m`. Severity fields have no
/// defaults: a fault must say how bad it is.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShaftFault {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub segment: Option<Segment>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position: Option<FaultPosition>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_m: Option<f64>,
    /// Damage length L_d \[m\].
    pub length_m: f64,
    /// Shear-area factor xi_s in (0, 1].
    pub xi_s: f64,
    /// Second-moment factor xi_b in (0, 1].
    pub xi_b: f64,
}

/// The truth about a shaft fault in a given rotor: what a report compares a
/// verdict with, for either placement.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShaftTruth {
    /// The segment holding the zone (`null` for a zone on an overhang).
    pub segment: Option<Segment>,
    /// The nearest of the paper's three places in that segment.
    pub position: Option<FaultPosition>,
    /// `paper` (segment + position) or `start` (absolute start).
    pub placed_by: String,
    pub start_m: f64,
    pub length_m: f64,
    /// Axial position of the zone's centre \[m\].
    pub centre_m: f64,
    pub xi_s: f64,
    pub xi_b: f64,
}

fn finite(field: &str, v: f64) -> Result<()> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(RotorError::invalid(field, v, "must be a finite number"))
    }
}

impl ShaftFault {
    /// The paper's fault at `segment`/`position` with xi_s = xi_b = `xi`.
    pub fn paper(segment: Segment, position: FaultPosition, length_m: f64, xi: f64) -> ShaftFault {
        ShaftFault {
            segment: Some(segment),
            position: Some(position),
            start_m: None,
            length_m,
            xi_s: xi,
            xi_b: xi,
        }
    }

    /// A zone of `length_m` starting at `start_m` with xi_s = xi_b = `xi`.
    pub fn at_start(start_m: f64, length_m: f64, xi: f64) -> ShaftFault {
        ShaftFault {
            segment: None,
            position: None,
            start_m: Some(start_m),
            length_m,
            xi_s: xi,
            xi_b: xi,
        }
    }

    /// The same zone with xi_s = xi_b = 1: the healthy element on the same mesh.
    pub fn healed(&self) -> ShaftFault {
        ShaftFault {
            xi_s: 1.0,
            xi_b: 1.0,
            ..self.clone()
        }
    }

    /// Whether the zone is weaker than the healthy shaft.
    pub fn is_damage(&self) -> bool {
        self.xi_s != 1.0 || self.xi_b != 1.0
    }

    /// Checks the values and the placement alone (`fault.length_m`, ...);
    /// where the zone falls on a given shaft is [`Self::zone`]'s check.
    pub fn validate(&self) -> Result<Placement> {
        finite("fault.length_m", self.length_m)?;
        if self.length_m <= 0.0 {
            return Err(RotorError::invalid(
                "fault.length_m",
                self.length_m,
                "must be > 0",
            ));
        }
        for (name, xi) in [("fault.xi_s", self.xi_s), ("fault.xi_b", self.xi_b)] {
            finite(name, xi)?;
            if !(xi > 0.0 && xi <= 1.0) {
                return Err(RotorError::invalid(
                    name,
                    xi,
                    "must be in (0, 1] (1 = healthy)",
                ));
            }
        }
        match (self.segment, self.position, self.start_m) {
            (Some(segment), Some(position), None) => Ok(Placement::Paper { segment, position }),
            (None, None, Some(x)) => {
                finite("fault.start_m", x)?;
                Ok(Placement::Start { start_m: x })
            }
            (Some(_), None, None) => Err(RotorError::invalid(
                "fault.position",
                "(missing)",
                "`segment` needs `position` = \"near-left\", \"centre\" or \"near-right\"",
            )),
            (None, Some(p), None) => Err(RotorError::invalid(
                "fault.segment",
                "(missing)",
                format!(
                    "`position` = \"{}\" needs `segment` = \"s1\", \"s2\" or \"s3\"",
                    p.name()
                ),
            )),
            (_, _, Some(x)) if self.segment.is_some() || self.position.is_some() => {
                Err(RotorError::invalid(
                    "fault.start_m",
                    x,
                    "give either `segment` + `position` or `start_m`, not both",
                ))
            }
            _ => Err(RotorError::invalid(
                "fault",
                "(no position)",
                "give `segment` + `position` or `start_m`",
            )),
        }
    }

    /// The zone `[start, end]` on the shaft of `spec` \[m\], snapped to a
    /// disc or shaft end closer than 1e-9 of the shaft length (so that
    /// "near-right" ends exactly at its disc), and a zone placed by its start
    /// moved against a disc or shaft end closer than [`SLIVER`] of the shaft.
    /// Refuses a zone off the shaft, over a disc, or filling a whole part.
    pub fn zone(&self, spec: &RotorSpec) -> Result<(f64, f64)> {
        let length = spec.shaft.length_m;
        let x: Vec<f64> = spec.discs.iter().map(|d| d.position_m).collect();
        let (field, value, a, b) = match self.validate()? {
            Placement::Paper { segment, position } => {
                let (l, r) = (x[segment.index()], x[segment.index() + 1]);
                let ls = r - l;
                if self.length_m >= ls {
                    return Err(RotorError::invalid(
                        "fault.length_m",
                        self.length_m,
                        format!("must be shorter than segment {} ({ls} m)", segment.name()),
                    ));
                }
                let a = position.zone_start(l, r, self.length_m);
                let b = match position {
                    // The right end computed from the right disc, not a + L.
                    FaultPosition::NearLeft => l + self.length_m,
                    FaultPosition::Centre => r - 0.5 * (ls - self.length_m),
                    FaultPosition::NearRight => r,
                };
                ("fault.length_m", self.length_m, a, b)
            }
            Placement::Start { start_m } => {
                ("fault.start_m", start_m, start_m, start_m + self.length_m)
            }
        };
        let tol = 1e-9 * length;
        let stations: Vec<f64> = std::iter::once(0.0)
            .chain(x.iter().copied())
            .chain(std::iter::once(length))
            .collect();
        let snap = |v: f64| {
            stations
                .iter()
                .copied()
                .find(|s| (s - v).abs() <= tol)
                .unwrap_or(v)
        };
        let (mut a, mut b) = (snap(a), snap(b));
        if matches!(self.validate()?, Placement::Start { .. }) {
            // A zone that ends closer than SLIVER x the shaft length to a
            // disc or a shaft end is moved against it (its length kept): the
            // healthy sliver element between (sub-millimetre gaps measured on
            // the default shaft) is so much stiffer than its neighbours that
            // the closed loop's eigenvalues go wrong, and no measurement tells
            // a zone 1 mm from a disc from one against it.
            let gap = SLIVER * length;
            if let Some(s) = stations
                .iter()
                .copied()
                .filter(|&s| s <= a)
                .reduce(f64::max)
            {
                if a - s > 0.0 && a - s < gap {
                    b -= a - s;
                    a = s;
                }
            }
            if let Some(s) = stations
                .iter()
                .copied()
                .filter(|&s| s >= b)
                .reduce(f64::min)
            {
                if s - b > 0.0 && s - b < gap {
                    a += s - b;
                    b = s;
                }
            }
        }
        if a < 0.0 || b > length {
            return Err(RotorError::invalid(
                field,
                value,
                format!("damage zone [{a}, {b}] m is outside the shaft [0, {length}] m"),
            ));
        }
        if let Some(d) = spec
            .discs
            .iter()
            .find(|d| a < d.position_m && d.position_m < b)
        {
            return Err(RotorError::invalid(
                field,
                value,
                format!(
                    "damage zone [{a}, {b}] m overlaps disc `{}` at {} m",
                    d.name, d.position_m
                ),
            ));
        }
        // The zone lies between two consecutive stations; it must not fill them.
        let (lo, hi) = stations
            .windows(2)
            .map(|w| (w[0], w[1]))
            .find(|&(p, q)| p <= a && b <= q)
            .expect("zone between stations");
        if a == lo && b == hi {
            return Err(RotorError::invalid(
                "fault.length_m",
                self.length_m,
                format!(
                    "damage zone fills the whole shaft part [{lo}, {hi}] m: it must be shorter"
                ),
            ));
        }
        Ok((a, b))
    }

    /// Where the zone is on the shaft of `spec`, whichever way it was placed.
    pub fn truth(&self, spec: &RotorSpec) -> Result<ShaftTruth> {
        let placement = self.validate()?;
        let (a, b) = self.zone(spec)?;
        let centre = 0.5 * (a + b);
        let segment = segment_at(spec, centre);
        let position = segment.map(|s| nearest_position(spec, s, centre, b - a));
        Ok(ShaftTruth {
            segment,
            position,
            placed_by: match placement {
                Placement::Paper { .. } => "paper".into(),
                Placement::Start { .. } => "start".into(),
            },
            start_m: a,
            length_m: self.length_m,
            centre_m: centre,
            xi_s: self.xi_s,
            xi_b: self.xi_b,
        })
    }
}

impl ShaftTruth {
    /// The same zone as a rotor-file fault, placed as it was placed.
    pub fn fault(&self) -> ShaftFault {
        let placed = match (self.placed_by.as_str(), self.segment, self.position) {
            ("paper", Some(segment), Some(position)) => {
                ShaftFault::paper(segment, position, self.length_m, 1.0)
            }
            _ => ShaftFault::at_start(self.start_m, self.length_m, 1.0),
        };
        ShaftFault {
            xi_s: self.xi_s,
            xi_b: self.xi_b,
            ..placed
        }
    }
}

/// The segment whose span holds `x` \[m\] (`None` on an overhang).
pub fn segment_at(spec: &RotorSpec, x: f64) -> Option<Segment> {
    Segment::ALL.into_iter().find(|s| {
        let i = s.index();
        spec.discs[i].position_m <= x && x <= spec.discs[i + 1].position_m
    })
}

/// The paper place in `segment` whose zone of `length_m` has its centre
/// nearest to `centre_m` (ties to the first: near-left, centre, near-right).
pub fn nearest_position(
    spec: &RotorSpec,
    segment: Segment,
    centre_m: f64,
    length_m: f64,
) -> FaultPosition {
    let (l, r) = (
        spec.discs[segment.index()].position_m,
        spec.discs[segment.index() + 1].position_m,
    );
    let distance =
        |p: FaultPosition| (p.zone_start(l, r, length_m) + 0.5 * length_m - centre_m).abs();
    FaultPosition::ALL
        .into_iter()
        .fold(FaultPosition::NearLeft, |best, p| {
            if distance(p) < distance(best) {
                p
            } else {
                best
            }
        })
}
