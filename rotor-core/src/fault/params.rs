//! The faults as the plant FMU's flat parameters, and back.
//!
//! An FMU parameter is a number, so each fault is a few of them: the shaft
//! fault as `fault_segment` (0: none), `fault_position` (0: by
//! `fault_start_m`), length and the two xi; the AMB fault as
//! `amb_fault_axis` (0: none) and its three factors. [`FaultParameters`] is
//! that encoding; [`FaultParameters::decode`] turns it (as set on the FMU,
//! or as recorded beside a run) into the rotor file's faults.

use crate::error::{Result, RotorError};
use crate::fault::shaft::segment_at;
use crate::fault::{AmbFault, Axis, FaultPosition, Placement, ShaftFault};
use crate::params::{int, real, ParamValue, Parameter, PlantParameters, NONE, ZERO};
use crate::spec::{RotorSpec, Segment};

/// The fault parameters of the plant FMU.
#[derive(Debug, Clone, PartialEq)]
pub struct FaultParameters {
    /// 0 healthy, 1..3 segment s1..s3.
    pub segment: i32,
    /// 0 by `fault_start_m`, 1 near-left, 2 centre, 3 near-right.
    pub position: i32,
    pub start_m: f64,
    pub length_m: f64,
    pub xi_s: f64,
    pub xi_b: f64,
    /// 0 none, 1..4 y1, y4, z1, z4.
    pub amb_axis: i32,
    pub amb_force_factor: f64,
    pub amb_sensor_gain: f64,
    pub amb_sensor_offset_m: f64,
}

impl Default for FaultParameters {
    fn default() -> Self {
        FaultParameters {
            segment: 0,
            position: 2,
            start_m: 0.0,
            length_m: 0.02,
            xi_s: 0.7,
            xi_b: 0.7,
            amb_axis: 0,
            amb_force_factor: 1.0,
            amb_sensor_gain: 1.0,
            amb_sensor_offset_m: 0.0,
        }
    }
}

impl FaultParameters {
    /// The rotor file's faults. Errors name the FMU parameter.
    pub fn decode(&self) -> Result<(Option<ShaftFault>, Option<AmbFault>)> {
        let shaft = match self.segment {
            0 => None,
            s @ 1..=3 => {
                let segment = Segment::ALL[(s - 1) as usize];
                let (segment, position, start_m) = match self.position {
                    0 => (None, None, Some(self.start_m)),
                    p @ 1..=3 => (
                        Some(segment),
                        Some(FaultPosition::ALL[(p - 1) as usize]),
                        None,
                    ),
                    p => {
                        return Err(RotorError::invalid(
                            "fault_position",
                            p,
                            "0 (by fault_start_m) or 1..3",
                        ))
                    }
                };
                Some(ShaftFault {
                    segment,
                    position,
                    start_m,
                    length_m: self.length_m,
                    xi_s: self.xi_s,
                    xi_b: self.xi_b,
                })
            }
            s => {
                return Err(RotorError::invalid(
                    "fault_segment",
                    s,
                    "0 (healthy) or 1..3",
                ))
            }
        };
        let amb = match self.amb_axis {
            0 => None,
            a @ 1..=4 => Some(AmbFault {
                axis: Axis::ALL[(a - 1) as usize],
                force_factor: self.amb_force_factor,
                sensor_gain: self.amb_sensor_gain,
                sensor_offset_m: self.amb_sensor_offset_m,
            }),
            a => {
                return Err(RotorError::invalid(
                    "amb_fault_axis",
                    a,
                    "0 (none) or 1..4 (y1, y4, z1, z4)",
                ))
            }
        };
        Ok((shaft, amb))
    }

    /// The encoding of `spec`'s faults (defaults where it has none). A zone
    /// placed by its start is enabled through the segment that holds it.
    pub fn encode(spec: &RotorSpec) -> FaultParameters {
        let mut p = FaultParameters::default();
        if let Some(f) = &spec.fault {
            p.length_m = f.length_m;
            p.xi_s = f.xi_s;
            p.xi_b = f.xi_b;
            match f.validate() {
                Ok(Placement::Paper { segment, position }) => {
                    p.segment = segment.index() as i32 + 1;
                    p.position = position as i32 + 1;
                }
                Ok(Placement::Start { start_m }) => {
                    let centre = start_m + 0.5 * f.length_m;
                    p.segment = segment_at(spec, centre).map_or(1, |s| s.index() as i32 + 1);
                    p.position = 0;
                    p.start_m = start_m;
                }
                // Not a placement: leave it to the decoder's validation to name.
                Err(_) => p.segment = 0,
            }
        }
        if let Some(a) = &spec.amb_fault {
            p.amb_axis = a.axis.index() as i32 + 1;
            p.amb_force_factor = a.force_factor;
            p.amb_sensor_gain = a.sensor_gain;
            p.amb_sensor_offset_m = a.sensor_offset_m;
        }
        p
    }
}

/// The shaft fault's parameters (in the table where they always were: their
/// place is their FMU value reference).
pub(crate) fn shaft_parameters() -> Vec<Parameter> {
    let mut p = Vec::new();
    p.push(int(
        "fault_segment",
        "fault.segment",
        0,
        3,
        "Faulted shaft segment: 0 healthy, 1 s1 (d1-d2), 2 s2 (d2-d3), 3 s3 (d3-d4); with fault_position = 0 any non-zero value enables the fault",
        |p| p.faults.segment,
        |p, x| p.faults.segment = x,
    ));
    p.push(int(
        "fault_position",
        "fault.position",
        0,
        3,
        "Damage zone inside its segment: 1 near-left, 2 centre, 3 near-right; 0: placed by fault_start_m",
        |p| p.faults.position,
        |p, x| p.faults.position = x,
    ));
    p.push(real!(
        "fault_start_m",
        "fault.start_m",
        Some("m"),
        ZERO,
        "Axial start of the damage zone when fault_position = 0",
        |p| p.faults.start_m
    ));
    p.push(real!(
        "fault_length_m",
        "fault.length_m",
        Some("m"),
        ZERO,
        "Damage length L_d, Eq. (13)-(14) (paper: 0.02 m)",
        |p| p.faults.length_m
    ));
    let mut xi_s = real!("fault_xi_s", "fault.xi_s", None, ZERO, "Factor xi_s in (0, 1] of the shear area of the damaged element, Eq. (13)-(14) (1: healthy)", |p| p.faults.xi_s);
    xi_s.max = Some(ParamValue::F64(1.0));
    p.push(xi_s);
    let mut xi_b = real!("fault_xi_b", "fault.xi_b", None, ZERO, "Factor xi_b in (0, 1] of the second moment of the damaged element, Eq. (13)-(14) (1: healthy)", |p| p.faults.xi_b);
    xi_b.max = Some(ParamValue::F64(1.0));
    p.push(xi_b);
    p
}

/// The AMB fault's parameters (appended to the table: new value references).
pub(crate) fn amb_parameters() -> Vec<Parameter> {
    let mut p = vec![int(
        "amb_fault_axis",
        "amb_fault.axis",
        0,
        4,
        "Bearing axis with a faulty actuator or probe: 0 none, 1 y1, 2 y4, 3 z1, 4 z4",
        |p| p.faults.amb_axis,
        |p, x| p.faults.amb_axis = x,
    )];
    let mut force = real!(
        "amb_fault_force_factor",
        "amb_fault.force_factor",
        None,
        ZERO,
        "Actuator force per control current of the faulty axis relative to km_i, Eq. (3) (1: healthy; 0.9: a 10 % loss)",
        |p| p.faults.amb_force_factor
    );
    force.max = Some(ParamValue::F64(10.0));
    p.push(force);
    let mut gain = real!(
        "amb_fault_sensor_gain",
        "amb_fault.sensor_gain",
        None,
        ZERO,
        "Probe gain of the faulty axis relative to nominal: its bearing output is gain x displacement + offset (1: healthy)",
        |p| p.faults.amb_sensor_gain
    );
    gain.max = Some(ParamValue::F64(10.0));
    p.push(gain);
    p.push(real!(
        "amb_fault_sensor_offset_m",
        "amb_fault.sensor_offset_m",
        Some("m"),
        NONE,
        "Probe zero error of the faulty axis: what it reads with the rotor centred (0: healthy)",
        |p| p.faults.amb_sensor_offset_m
    ));
    p
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::PaperCase;

    #[test]
    fn every_placement_round_trips_through_the_flat_encoding() {
        let base = RotorSpec::default();
        let mut specs: Vec<RotorSpec> = PaperCase::all().iter().map(|c| c.apply(&base)).collect();
        let mut by_start = base.clone();
        by_start.shaft.elements_per_segment = [3, 3, 3];
        by_start.fault = Some(ShaftFault::at_start(0.2, 0.03, 0.8));
        specs.push(by_start);
        let mut amb = base.clone();
        amb.amb_fault = Some(AmbFault {
            axis: Axis::Z4,
            force_factor: 0.9,
            sensor_gain: 1.05,
            sensor_offset_m: 1e-5,
        });
        specs.push(amb);
        specs.push(base);
        for s in specs {
            let (shaft, amb) = FaultParameters::encode(&s).decode().unwrap();
            assert_eq!((shaft, amb), (s.fault.clone(), s.amb_fault.clone()));
        }
    }

    #[test]
    fn bad_codes_name_the_parameter() {
        for (p, name) in [
            (
                FaultParameters {
                    segment: 4,
                    ..Default::default()
                },
                "fault_segment",
            ),
            (
                FaultParameters {
                    segment: 1,
                    position: 7,
                    ..Default::default()
                },
                "fault_position",
            ),
            (
                FaultParameters {
                    amb_axis: 5,
                    ..Default::default()
                },
                "amb_fault_axis",
            ),
        ] {
            let e = p.decode().unwrap_err().to_string();
            assert!(e.contains(name), "{e}");
        }
    }
}
