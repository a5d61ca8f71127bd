//! From the four MSDs to a verdict.
//!
//! Detection: network `i` alarms when its MSD exceeds the upper prediction
//! bound of healthy MSDs at level `alpha / k` ([`MsdStats::threshold`]); with
//! a model-based baseline the fit's statistic ([`crate::signature`]) is a
//! fifth test at the same level (`k = 5`, else 4). The run is faulty when any
//! test alarms. The family-wise false-alarm rate is then at most `alpha`
//! (Bonferroni), under the model that ln MSD of healthy runs is Gaussian.
//!
//! Location (paper, Figs. 6-14): segment s1 is watched by A1+A2, s2 by
//! A2+A3, s3 by A3+A4. With the relative excess `d_i = max(0, MSD_i /
//! typical healthy MSD_i - 1)` (the networks' healthy levels differ by an
//! order of magnitude: A1 and A4 also map the controller states), the
//! segment is the pair with the largest `d_l + d_r`;
//! inside it, the left share `rho = d_l / (d_l + d_r)` gives near the left
//! disc (`rho >= NEAR_SHARE`), near the right disc (`rho <= 1 - NEAR_SHARE`)
//! or the centre.
//!
//! Confidence = `(1 - p) x share`: `p = min(1, 4 min_i p_i)` is the
//! Bonferroni-adjusted tail probability of the largest deviation under the
//! healthy model, `share = (d_l + d_r) / sum_i d_i` the part of the excess
//! the chosen pair explains. A second pair scoring at least `AMBIGUOUS` of
//! the best is reported as an alternative.
//!
//! `--near-share` and `--ambiguous` set `NEAR_SHARE` and `AMBIGUOUS`.
//!
//! The default location method is the model-based fit of
//! [`crate::signature`] (`--locate model`): on this rotor the MSD rule cannot
//! place s1 and s3 faults, which load A2/A3 more than A1/A4 (see there). The
//! rule above stays available as `--locate msd` and is always reported.
//!
//! Next to an inner disc (d2, d3) the segment is a coin toss for the rule: a fault in s1
//! near d2 and one in s2 near d2 give the same MSD pattern (largest at A2,
//! then A3, then A1: the synthetic paper campaign, docs/diagnose.md). Such a
//! verdict names the disc, gives the mirrored location across it as the
//! alternative, and halves the confidence.

use rotor_core::fault::{FaultKind, FaultPosition};
use rotor_core::spec::Segment;
use serde::Serialize;

use crate::error::Result;
use crate::features::RunFeatures;
use crate::model::Model;
use crate::signature::{self, Bank, BearingEstimate, Component, ModelFit, Suspect};

pub const NEAR_SHARE: f64 = 0.65;
pub const AMBIGUOUS: f64 = 0.8;

/// How a detected fault is located.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Locate {
    /// Fit of the Ljapunov-predicted fault signatures (module `signature`).
    Model,
    /// The paper's rule on the four MSDs.
    Msd,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocateOptions {
    pub method: Locate,
    /// MSD rule: left share of a pair's excess at or above which the fault is near the left disc.
    pub near_share: f64,
    /// MSD rule: a second pair scoring this fraction of the best is an alternative.
    pub ambiguous: f64,
}

impl Default for LocateOptions {
    fn default() -> Self {
        LocateOptions {
            method: Locate::Model,
            near_share: NEAR_SHARE,
            ambiguous: AMBIGUOUS,
        }
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct NetResult {
    pub name: String,
    pub msd: f64,
    /// Geometric mean of the healthy (cross-validated) MSDs.
    pub healthy_msd: f64,
    pub threshold: f64,
    /// `P(healthy MSD > msd)`.
    pub p_value: f64,
    pub alarm: bool,
}

#[derive(Debug, Clone, Serialize)]
pub struct Location {
    pub segment: Segment,
    /// The paper's place (for the model-based fit: the nearest to `position_m`).
    pub position: FaultPosition,
    /// `d_l / (d_l + d_r)` (the MSD rule).
    pub left_share: f64,
    /// `d_l + d_r` (relative excesses over the typical healthy MSDs).
    pub score: f64,
    /// Model-based fit: the zone's centre [m] and its standard error.
    pub position_m: Option<f64>,
    pub position_sd_m: Option<f64>,
}

impl Location {
    /// The disc the fault is next to (1..4), if not central.
    pub fn near_disc(&self) -> Option<usize> {
        let s = self.segment.index() + 1;
        match self.position {
            FaultPosition::NearLeft => Some(s),
            FaultPosition::NearRight => Some(s + 1),
            FaultPosition::Centre => None,
        }
    }

    /// The same spot seen from the other side of an inner disc.
    pub fn mirrored(&self) -> Option<Location> {
        let (segment, position) = match (self.position, self.near_disc()) {
            (FaultPosition::NearLeft, Some(d)) if d >= 2 => (d - 2, FaultPosition::NearRight),
            (FaultPosition::NearRight, Some(d)) if d <= 3 => (d - 1, FaultPosition::NearLeft),
            _ => return None,
        };
        Some(Location {
            segment: Segment::ALL[segment],
            position,
            left_share: 1.0 - self.left_share,
            score: self.score,
            position_m: None,
            position_sd_m: None,
        })
    }

    pub fn segment_name(&self) -> &'static str {
        self.segment.name()
    }

    /// E.g. `s2, near its left disc d2` (and `at 0.162 +- 0.004 m`).
    pub fn describe(&self) -> String {
        let s = self.segment.index() + 1;
        let (l, r) = (s, s + 1);
        let place = match self.position {
            FaultPosition::NearLeft => format!("s{s}, near its left disc d{l}"),
            FaultPosition::Centre => format!("s{s}, centre (between d{l} and d{r})"),
            FaultPosition::NearRight => format!("s{s}, near its right disc d{r}"),
        };
        match (self.position_m, self.position_sd_m) {
            (Some(x), Some(sd)) => format!("{place}, zone centre at {x:.3} +- {sd:.3} m"),
            _ => place,
        }
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct Verdict {
    pub networks: Vec<NetResult>,
    pub faulty: bool,
    /// Family-wise false-alarm rate of the thresholds.
    pub false_alarm: f64,
    /// Bonferroni-adjusted tail probability of the largest deviation.
    pub p_value: f64,
    /// What is broken (`None` when healthy).
    pub kind: Option<FaultKind>,
    /// Where, for a shaft fault (`None` when healthy or for a bearing fault).
    pub location: Option<Location>,
    /// Which axis and part, for a bearing fault (model-based fit only).
    pub bearing: Option<BearingEstimate>,
    /// Another pair nearly as likely (see the module doc).
    pub alternative: Option<Location>,
    /// `(1 - p) x share`; 0 when healthy.
    pub confidence: f64,
    pub share: f64,
    /// The MSD rule's location, whichever method chose `location`.
    pub msd_location: Option<Location>,
    /// The model-based fit, when the model carries a healthy baseline.
    pub model_fit: Option<ModelFit>,
    /// The model-based statistic alone exceeds its threshold.
    pub model_alarm: bool,
    pub method: Locate,
}

impl Verdict {
    pub fn summary(&self) -> String {
        let model_based = self.method == Locate::Model && self.model_fit.is_some();
        let mut s = match (&self.location, &self.bearing) {
            (_, Some(b)) => format!(
                "FAULT in bearing {} ({} {} ~ {:.3} +- {:.3}; confidence {:.2}, p = {:.2e})",
                b.axis.name(),
                b.component.name(),
                match b.component {
                    Component::Actuator => "force factor",
                    Component::Probe => "gain",
                },
                b.factor,
                b.factor_sd,
                self.confidence,
                self.p_value
            ),
            (Some(l), None) => {
                let mut s = format!(
                    "FAULT in {} (confidence {:.2}, p = {:.2e})",
                    l.describe(),
                    self.confidence,
                    self.p_value
                );
                if let (true, Some(f)) = (model_based, self.model_fit.as_ref()) {
                    let sd = f.xi_sd().map_or(String::new(), |sd| format!(" +- {sd:.2}"));
                    match f.shaft.as_ref().filter(|e| e.length_resolved) {
                        Some(e) => s.push_str(&format!(
                            ", severity: xi ~ {:.2}{sd} over L_d = {} m",
                            e.xi, e.length_m
                        )),
                        None => {
                            if let Some(xi) = f.xi() {
                                s.push_str(&format!(
                                    ", severity: xi ~ {xi:.2}{sd} over L_d = 0.02 m"
                                ));
                            }
                        }
                    }
                }
                s
            }
            (None, None) => {
                return format!(
                    "healthy (no network above its threshold; p = {:.3})",
                    self.p_value
                )
            }
        };
        match (model_based, &self.alternative) {
            (true, _) => {
                if let Some(a) = self.model_fit.as_ref().and_then(|f| f.alternative.as_ref()) {
                    if a.equal {
                        s.push_str(&format!("; equally {}", a.suspect.describe()));
                    } else {
                        s.push_str(&format!("; runner-up {}", a.suspect.describe()));
                    }
                }
            }
            (false, Some(a)) => match &self.location {
                Some(l) if l.mirrored().is_some() => s.push_str(&format!(
                    "; next to inner disc d{}, equally {}",
                    l.near_disc().unwrap_or(0),
                    a.describe()
                )),
                _ => s.push_str(&format!("; also consistent with {}", a.describe())),
            },
            (false, None) => {}
        }
        s
    }
}

fn locate(d: &[f64], pair: usize, near_share: f64) -> Location {
    let (dl, dr) = (d[pair], d[pair + 1]);
    let score = dl + dr;
    let left_share = if score > 0.0 { dl / score } else { 0.5 };
    let position = if left_share >= near_share {
        FaultPosition::NearLeft
    } else if left_share <= 1.0 - near_share {
        FaultPosition::NearRight
    } else {
        FaultPosition::Centre
    };
    Location {
        segment: Segment::ALL[pair],
        position,
        left_share,
        score,
        position_m: None,
        position_sd_m: None,
    }
}

/// The verdict on one run's features. `false_alarm` overrides the model's;
/// `bank` (the oracle for the model's features) enables `--locate model`,
/// whose best hypothesis is refined against the oracle when the run is faulty.
pub fn diagnose(
    model: &Model,
    run: &RunFeatures,
    false_alarm: Option<f64>,
    lo: &LocateOptions,
    bank: Option<&Bank>,
) -> Result<Verdict> {
    let fit = match (bank, &model.signature) {
        (Some(b), Some(base)) => Some(signature::fit(b, base, run)?),
        _ => None,
    };
    let mut verdict = from_msds(model, &model.msds(run), false_alarm, lo, fit);
    if verdict.faulty && lo.method == Locate::Model {
        if let (Some(b), Some(base), Some(f)) = (bank, &model.signature, verdict.model_fit.as_mut())
        {
            signature::refine(b, base, f, run)?;
            verdict.take_model_location();
        }
    }
    Ok(verdict)
}

/// The oracle bank for a model, if it carries a healthy baseline.
pub fn bank_for(model: &Model) -> Result<Option<Bank>> {
    match &model.signature {
        Some(base) => Ok(Some(Bank::build(
            &base.rotor,
            &model.features,
            &base.measurement(&model.features, model.dt_s),
        )?)),
        None => Ok(None),
    }
}

/// The verdict on given MSDs (e.g. a training run's cross-validated ones).
pub fn from_msds(
    model: &Model,
    msds: &[f64],
    false_alarm: Option<f64>,
    lo: &LocateOptions,
    fit: Option<ModelFit>,
) -> Verdict {
    let alpha = false_alarm.unwrap_or(model.healthy.false_alarm);
    let nn = model.networks.len();
    // The model-based statistic is a fifth test when present (Bonferroni).
    let tests = nn + usize::from(fit.is_some());
    let per = alpha / tests as f64;
    let networks: Vec<NetResult> = model
        .networks
        .iter()
        .zip(&model.healthy.per_network)
        .zip(msds)
        .map(|((net, st), &msd)| {
            let threshold = st.threshold(per);
            NetResult {
                name: net.name.clone(),
                msd,
                healthy_msd: st.typical(),
                threshold,
                p_value: st.p_value(msd),
                alarm: msd > threshold,
            }
        })
        .collect();
    let model_p = fit.as_ref().map_or(1.0, |f| f.p_value);
    let p_min = networks.iter().map(|n| n.p_value).fold(model_p, f64::min);
    let p_value = (tests as f64 * p_min).min(1.0);
    let faulty = networks.iter().any(|n| n.alarm) || model_p < per;
    let mut verdict = Verdict {
        networks,
        faulty,
        false_alarm: alpha,
        p_value,
        kind: None,
        location: None,
        bearing: None,
        alternative: None,
        confidence: 0.0,
        share: 0.0,
        msd_location: None,
        // The method that places the fault: the MSD rule when there is no
        // model-based fit to place it with.
        method: if fit.is_some() {
            lo.method
        } else {
            Locate::Msd
        },
        model_fit: fit,
        model_alarm: false,
    };
    verdict.model_alarm = model_p < per;
    if !faulty || nn < 2 {
        return verdict;
    }
    let d: Vec<f64> = verdict
        .networks
        .iter()
        .map(|n| (n.msd / n.healthy_msd - 1.0).max(0.0))
        .collect();
    let mut pairs: Vec<Location> = (0..nn - 1).map(|p| locate(&d, p, lo.near_share)).collect();
    pairs.sort_by(|a, b| {
        b.score
            .total_cmp(&a.score)
            .then(a.segment.index().cmp(&b.segment.index()))
    });
    let total: f64 = d.iter().sum();
    let best = pairs.remove(0);
    verdict.share = if total > 0.0 { best.score / total } else { 0.0 };
    verdict.confidence = (1.0 - p_value) * verdict.share;
    verdict.alternative = pairs
        .into_iter()
        .next()
        .filter(|a| a.score >= lo.ambiguous * best.score);
    if let Some(m) = best.mirrored() {
        verdict.confidence *= 0.5;
        verdict.alternative = Some(m);
    }
    verdict.msd_location = Some(best.clone());
    verdict.location = Some(best);
    verdict.kind = Some(FaultKind::Shaft);
    if lo.method == Locate::Model && verdict.model_fit.is_some() {
        verdict.take_model_location();
    }
    verdict
}

impl Verdict {
    /// The model-based fit's verdict (refined if [`signature::refine`] ran):
    /// kind, place or bearing, confidence from the best hypothesis's probability.
    fn take_model_location(&mut self) {
        let Some(fit) = &self.model_fit else { return };
        let best = &fit.hypotheses[0];
        self.kind = Some(fit.kind);
        self.confidence = (1.0 - self.p_value) * best.probability;
        self.share = best.probability;
        self.alternative = None;
        match best.suspect {
            Suspect::Shaft { segment, centre_m } => {
                let (x, sd, position) = match &fit.shaft {
                    Some(e) => (e.position_m, Some(e.position_sd_m), e.position),
                    None => (
                        centre_m,
                        None,
                        best.paper_position.unwrap_or(FaultPosition::Centre),
                    ),
                };
                self.location = Some(Location {
                    segment,
                    position,
                    left_share: f64::NAN,
                    score: fit.misfit_healthy - best.misfit,
                    position_m: Some(x),
                    position_sd_m: sd,
                });
                self.bearing = None;
            }
            Suspect::Bearing { .. } => {
                self.location = None;
                self.bearing = fit.bearing.clone();
            }
        }
    }
}
