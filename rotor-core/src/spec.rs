//! The rotor file: a serde/TOML description of the machine and its run.
//!
//! `RotorSpec::default()` is the shipped `rotors/default.toml` (a test keeps
//! the two equal); every default there names its source. Parsing rejects
//! unknown keys; [`RotorSpec::validate`] rejects physically impossible
//! values, naming the dotted field (`discs[2].position_m`) and its value.
//! The `amb` and `controller` tables are carried here so that the file is
//! one place, but are validated by their own modules.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

pub use crate::amb::AmbSpec;
pub use crate::bearing::Bearings;
pub use crate::controller::ControllerSpec;
use crate::error::{Result, RotorError};
use crate::fault::{AmbFault, ShaftFault};

mod paper;
mod validate;

pub use paper::PaperCase;

/// The whole rotor file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RotorSpec {
    pub shaft: ShaftSpec,
    /// Exactly four discs d1..d4, by increasing position.
    pub discs: Vec<DiscSpec>,
    pub damping: DampingSpec,
    /// A shaft fault (Eq. 13-14); `None`: the shaft is healthy.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fault: Option<ShaftFault>,
    /// What holds the rotor at d1 and d4 (default: the AMBs and controller below).
    pub bearings: Bearings,
    pub amb: AmbSpec,
    /// A fault of one AMB axis (actuator or probe); `None`: the AMBs are healthy.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub amb_fault: Option<AmbFault>,
    pub controller: ControllerSpec,
    pub operation: OperationSpec,
    pub unbalance: UnbalanceSpec,
    pub noise: NoiseSpec,
    /// The white measurement noise a diagnosis assumes on recorded signals:
    /// variance per sample \[m^2 or (m/s)^2\] by signal name (`d1_y`,
    /// `d2_vz`), as `diagnose calibrate` estimates it. The plant ignores it
    /// (its own measurement noise is `noise.disc_noise_m2_s`).
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub measurement_noise: BTreeMap<String, f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ShaftSpec {
    /// Shaft length \[m\], from x = 0 (left end) to x = length_m.
    pub length_m: f64,
    pub youngs_modulus_pa: f64,
    pub poisson_ratio: f64,
    pub density_kg_m3: f64,
    /// Timoshenko shear coefficient; `None`: Cowper's value (see `fe::section`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shear_coefficient: Option<f64>,
    /// Elements in segments s1, s2, s3 (between the discs). A segment that
    /// holds the damage zone counts it as one of its elements.
    pub elements_per_segment: [usize; 3],
    /// Elements in each overhang (shaft end to d1, d4 to shaft end), if any.
    pub elements_per_overhang: usize,
    pub section: SectionSpec,
}

/// Either `outer_diameter_m` (+ `inner_diameter_m`, default 0) or
/// `area_m2` + `second_moment_m4`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SectionSpec {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub outer_diameter_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inner_diameter_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub area_m2: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub second_moment_m4: Option<f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DiscSpec {
    pub name: String,
    pub position_m: f64,
    pub mass_kg: f64,
    pub diametral_inertia_kg_m2: f64,
    pub polar_inertia_kg_m2: f64,
}

/// Non-rotating viscous damping: `C = c_disc at each disc's y, z + beta K`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DampingSpec {
    /// c_disc \[N s/m\].
    pub disc_viscous_n_s_m: f64,
    /// beta \[s\].
    pub stiffness_proportional_s: f64,
}

/// Shaft segment between two discs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Segment {
    S1,
    S2,
    S3,
}

impl Segment {
    pub const ALL: [Segment; 3] = [Segment::S1, Segment::S2, Segment::S3];

    /// 0, 1, 2: the segment runs from disc `index` to disc `index + 1`.
    pub fn index(self) -> usize {
        self as usize
    }

    pub fn name(self) -> &'static str {
        ["s1", "s2", "s3"][self.index()]
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OperationSpec {
    pub speed_rad_s: f64,
}

/// Unbalance per disc d1..d4.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct UnbalanceSpec {
    pub mass_eccentricity_kg_m: [f64; 4],
    pub phase_rad: [f64; 4],
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NoiseSpec {
    /// Two-sided white-noise force intensity W per disc axis \[N^2 s\].
    pub intensity_n2_s: f64,
    pub seed: u64,
    /// Two-sided sensor-noise intensity \[m^2 s\] of the bearing probes
    /// (inside the loop: the controller sees it).
    pub sensor_noise_m2_s: f64,
    /// Two-sided intensity of white measurement noise on each disc
    /// displacement output \[m^2 s\] (outside the loop: what a probe or a
    /// data recorder adds to the record). A sample held over the step `h`
    /// has variance `intensity / h`.
    #[serde(default)]
    pub disc_noise_m2_s: f64,
    /// The same for each disc velocity output \[(m/s)^2 s = m^2/s\].
    #[serde(default)]
    pub disc_velocity_noise_m2_per_s: f64,
}

impl Default for RotorSpec {
    fn default() -> Self {
        let disc = |name: &str, position_m: f64| DiscSpec {
            name: name.into(),
            position_m,
            mass_kg: 0.088,
            diametral_inertia_kg_m2: 3.1e-5,
            polar_inertia_kg_m2: 6.02e-5,
        };
        RotorSpec {
            shaft: ShaftSpec::default(),
            discs: vec![
                disc("d1", 0.0),
                disc("d2", 0.15),
                disc("d3", 0.30),
                disc("d4", 0.45),
            ],
            damping: DampingSpec::default(),
            fault: None,
            bearings: Bearings::default(),
            amb: AmbSpec::default(),
            amb_fault: None,
            controller: ControllerSpec::default(),
            operation: OperationSpec::default(),
            unbalance: UnbalanceSpec::default(),
            noise: NoiseSpec::default(),
            measurement_noise: BTreeMap::new(),
        }
    }
}

impl Default for ShaftSpec {
    fn default() -> Self {
        ShaftSpec {
            length_m: 0.45,
            youngs_modulus_pa: 2.1e11,
            poisson_ratio: 0.3,
            density_kg_m3: 7850.0,
            shear_coefficient: None,
            elements_per_segment: [1, 3, 1],
            elements_per_overhang: 1,
            section: SectionSpec {
                outer_diameter_m: Some(0.006),
                inner_diameter_m: Some(0.004),
                ..SectionSpec::default()
            },
        }
    }
}

impl Default for DampingSpec {
    fn default() -> Self {
        DampingSpec {
            disc_viscous_n_s_m: 0.5,
            stiffness_proportional_s: 2e-5,
        }
    }
}

impl Default for OperationSpec {
    fn default() -> Self {
        OperationSpec { speed_rad_s: 315.0 }
    }
}

impl Default for UnbalanceSpec {
    fn default() -> Self {
        UnbalanceSpec {
            mass_eccentricity_kg_m: [0.0, 1e-7, 1e-7, 0.0],
            phase_rad: [0.0; 4],
        }
    }
}

impl Default for NoiseSpec {
    fn default() -> Self {
        NoiseSpec {
            intensity_n2_s: 1e-5,
            seed: 1,
            sensor_noise_m2_s: 0.0,
            disc_noise_m2_s: 0.0,
            disc_velocity_noise_m2_per_s: 0.0,
        }
    }
}

impl RotorSpec {
    /// Parses and validates a rotor file. `path` only labels messages.
    /// Syntax or type errors give `RotorError::File` with line and column.
    pub fn from_toml_str(text: &str, path: &str) -> Result<RotorSpec> {
        let spec: RotorSpec = toml::from_str(text).map_err(|e| {
            let at = e
                .span()
                .map(|s| line_col(text, s.start))
                .map(|(l, c)| format!("line {l}, column {c}: "));
            RotorError::File {
                path: path.to_string(),
                message: format!("{}{}", at.unwrap_or_default(), e.message().trim_end()),
            }
        })?;
        spec.validate()?;
        Ok(spec)
    }

    /// Reads, parses and validates a rotor file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<RotorSpec> {
        let path = path.as_ref();
        let label = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| RotorError::File {
            path: label.clone(),
            message: e.to_string(),
        })?;
        RotorSpec::from_toml_str(&text, &label)
    }

    /// The spec as TOML (round-trips through [`RotorSpec::from_toml_str`]).
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).expect("a RotorSpec always serializes")
    }

    /// The same rotor and mesh with the shaft fault's severity set to xi = 1
    /// and the AMBs nominal: the healthy reference that shares the faulty
    /// run's mesh (and so its state vector). Without a fault, a plain copy.
    pub fn healthy_twin(&self) -> RotorSpec {
        let mut s = self.clone();
        s.fault = s.fault.as_ref().map(ShaftFault::healed);
        s.amb_fault = None;
        s
    }
}

/// 1-based line and column of a byte offset.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = text.get(..offset).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}
