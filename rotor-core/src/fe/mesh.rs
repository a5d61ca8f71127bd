//! The mesher: where the nodes go.
//!
//! "Hard" stations are the shaft ends, every disc and the two ends of the
//! damage zone. The shaft splits at the discs into the segments s1..s3
//! (and overhangs, if the shaft extends past d1 or d4). A segment gets
//! `elements_per_segment[i]` elements in total: without a fault, that many
//! equal elements; with the damage zone inside it, the zone is one element
//! of its own and the remaining `n - 1` elements go to the healthy parts
//! beside it (each at least one, the rest to the part with the longest
//! elements). The paper's 6-node meshes are therefore `n = 3` in the faulted
//! segment and 1 elsewhere ([`crate::spec::PaperCase`]):
//! near-left = `[L_d][rest/2][rest/2]`, centre = `[(Ls-L_d)/2][L_d][(Ls-L_d)/2]`,
//! near-right = `[rest/2][rest/2][L_d]`.

use crate::error::{Result, RotorError};
use crate::spec::{RotorSpec, Segment};

/// Which stretch of the shaft an element belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ShaftPart {
    /// From the left shaft end to d1 (only if d1 is not at x = 0).
    LeftOverhang,
    Segment(Segment),
    /// From d4 to the right shaft end (only if d4 is not at the end).
    RightOverhang,
}

impl ShaftPart {
    pub fn name(self) -> &'static str {
        match self {
            ShaftPart::LeftOverhang => "left overhang",
            ShaftPart::Segment(s) => s.name(),
            ShaftPart::RightOverhang => "right overhang",
        }
    }

    /// The rotor-file field that sets this part's element count.
    fn count_field(self) -> String {
        match self {
            ShaftPart::Segment(s) => format!("shaft.elements_per_segment[{}]", s.index()),
            _ => "shaft.elements_per_overhang".into(),
        }
    }
}

/// Node positions and what sits where.
#[derive(Debug, Clone, PartialEq)]
pub struct Mesh {
    /// Axial node positions \[m\], increasing; element e spans nodes e, e + 1.
    pub nodes: Vec<f64>,
    /// Node of each disc d1..d4.
    pub disc_nodes: [usize; 4],
    /// Part of the shaft of each element.
    pub element_parts: Vec<ShaftPart>,
    /// The element that is the damage zone, if there is a fault.
    pub damaged_element: Option<usize>,
    /// Damage zone \[start, end\] \[m\], if there is a fault.
    pub damage_zone: Option<(f64, f64)>,
}

impl Mesh {
    /// Validates the spec and meshes it.
    pub fn from_spec(spec: &RotorSpec) -> Result<Mesh> {
        spec.validate_fields()?;
        Mesh::build(spec)
    }

    /// Meshes a spec whose fields are already valid (called by `validate`).
    pub(crate) fn build(spec: &RotorSpec) -> Result<Mesh> {
        let length = spec.shaft.length_m;
        let x: Vec<f64> = spec.discs.iter().map(|d| d.position_m).collect();
        let zone = spec.fault.as_ref().map(|f| f.zone(spec)).transpose()?;
        let mut parts = Vec::new();
        if x[0] > 0.0 {
            parts.push((
                ShaftPart::LeftOverhang,
                0.0,
                x[0],
                spec.shaft.elements_per_overhang,
            ));
        }
        for s in Segment::ALL {
            let i = s.index();
            parts.push((
                ShaftPart::Segment(s),
                x[i],
                x[i + 1],
                spec.shaft.elements_per_segment[i],
            ));
        }
        if x[3] < length {
            parts.push((
                ShaftPart::RightOverhang,
                x[3],
                length,
                spec.shaft.elements_per_overhang,
            ));
        }

        let mut mesh = Mesh {
            nodes: vec![0.0],
            disc_nodes: [0; 4],
            element_parts: Vec::new(),
            damaged_element: None,
            damage_zone: zone,
        };
        for (part, a, b, n) in parts {
            let pieces = match zone {
                Some((za, zb)) if a <= za && zb <= b => split_around_zone(part, a, b, n, za, zb)?,
                _ => vec![(a, b, n, false)],
            };
            for (p, q, m, damaged) in pieces {
                for j in 1..m {
                    mesh.nodes.push(p + (q - p) * j as f64 / m as f64);
                }
                mesh.nodes.push(q);
                if damaged {
                    mesh.damaged_element = Some(mesh.element_parts.len());
                }
                mesh.element_parts.extend(std::iter::repeat_n(part, m));
            }
            // The part ends at a disc (or at the right shaft end).
            if let ShaftPart::Segment(s) = part {
                mesh.disc_nodes[s.index() + 1] = mesh.nodes.len() - 1;
            } else if part == ShaftPart::LeftOverhang {
                mesh.disc_nodes[0] = mesh.nodes.len() - 1;
            }
        }
        Ok(mesh)
    }
}

/// Pieces `(start, end, elements, damaged)` of a part that holds the zone.
fn split_around_zone(
    part: ShaftPart,
    a: f64,
    b: f64,
    n: usize,
    za: f64,
    zb: f64,
) -> Result<Vec<(f64, f64, usize, bool)>> {
    let healthy: Vec<(f64, f64)> = [(a, za), (zb, b)]
        .into_iter()
        .filter(|(p, q)| q > p)
        .collect();
    if n < healthy.len() + 1 {
        return Err(RotorError::invalid(
            part.count_field(),
            n,
            format!(
                "{} holds the damage zone [{za}, {zb}] m and {} healthy part(s): it needs at least {} elements \
                 (the paper meshes use 3 in the faulted segment, 1 elsewhere)",
                part.name(),
                healthy.len(),
                healthy.len() + 1
            ),
        ));
    }
    let mut counts = vec![1usize; healthy.len()];
    for _ in 0..(n - 1 - healthy.len()) {
        // The next element goes where the elements are longest (first on ties).
        let len = |k: usize| (healthy[k].1 - healthy[k].0) / counts[k] as f64;
        let k = (0..healthy.len()).fold(0, |best, k| if len(k) > len(best) { k } else { best });
        counts[k] += 1;
    }
    let mut pieces = Vec::new();
    let mut h = healthy.iter().zip(counts);
    if za > a {
        let ((p, q), m) = h.next().expect("left healthy part");
        pieces.push((*p, *q, m, false));
    }
    pieces.push((za, zb, 1, true));
    if let Some(((p, q), m)) = h.next() {
        pieces.push((*p, *q, m, false));
    }
    Ok(pieces)
}
