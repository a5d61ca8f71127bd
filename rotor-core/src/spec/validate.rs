//! Physical validation of a [`RotorSpec`]: geometry, materials, discs,
//! damping, faults (by [`crate::fault`]), bearings, AMB, and the ranges of
//! operation, unbalance and noise. One set of rules, applied once per
//! system built.

use super::{RotorSpec, SectionSpec};
use crate::error::{Result, RotorError};

fn finite(field: &str, v: f64) -> Result<()> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(RotorError::invalid(field, v, "must be a finite number"))
    }
}

fn positive(field: &str, v: f64) -> Result<()> {
    finite(field, v)?;
    if v > 0.0 {
        Ok(())
    } else {
        Err(RotorError::invalid(field, v, "must be > 0"))
    }
}

fn non_negative(field: &str, v: f64) -> Result<()> {
    finite(field, v)?;
    if v >= 0.0 {
        Ok(())
    } else {
        Err(RotorError::invalid(field, v, "must be >= 0"))
    }
}

impl RotorSpec {
    /// Checks every value this crate's mechanics depends on, then meshes the
    /// shaft once (so that a fault the mesh cannot hold is refused here too).
    /// The controller is checked where its transfer function is built
    /// ([`crate::controller::ControllerSpec::transfer_function`]).
    pub fn validate(&self) -> Result<()> {
        self.validate_fields()?;
        crate::fe::mesh::Mesh::build(self).map(|_| ())
    }

    /// [`Self::validate`] without the mesh: for the one caller that meshes
    /// right after ([`crate::RotorAmbSystem`]).
    pub(crate) fn validate_fields(&self) -> Result<()> {
        self.validate_shaft()?;
        self.validate_discs()?;
        non_negative(
            "damping.disc_viscous_n_s_m",
            self.damping.disc_viscous_n_s_m,
        )?;
        non_negative(
            "damping.stiffness_proportional_s",
            self.damping.stiffness_proportional_s,
        )?;
        self.validate_faults()?;
        self.validate_run()?;
        self.bearings.validate()?;
        for (name, &v) in &self.measurement_noise {
            let field = format!("measurement_noise.{name}");
            if !crate::closed_loop::LoopSignal::parse(name).is_some_and(|s| s.is_measurement()) {
                return Err(RotorError::invalid(
                    field,
                    v,
                    "is not a measured signal (d<1..4>_<y|z|vy|vz>)",
                ));
            }
            non_negative(&field, v)?;
        }
        self.amb.validate("amb")
    }

    fn validate_shaft(&self) -> Result<()> {
        let s = &self.shaft;
        positive("shaft.length_m", s.length_m)?;
        positive("shaft.youngs_modulus_pa", s.youngs_modulus_pa)?;
        finite("shaft.poisson_ratio", s.poisson_ratio)?;
        if !(s.poisson_ratio > -1.0 && s.poisson_ratio <= 0.5) {
            return Err(RotorError::invalid(
                "shaft.poisson_ratio",
                s.poisson_ratio,
                "must be in (-1, 0.5]",
            ));
        }
        positive("shaft.density_kg_m3", s.density_kg_m3)?;
        if let Some(k) = s.shear_coefficient {
            positive("shaft.shear_coefficient", k)?;
        }
        for (i, &n) in s.elements_per_segment.iter().enumerate() {
            if n == 0 {
                return Err(RotorError::invalid(
                    format!("shaft.elements_per_segment[{i}]"),
                    n,
                    "must be >= 1",
                ));
            }
        }
        if s.elements_per_overhang == 0 {
            return Err(RotorError::invalid(
                "shaft.elements_per_overhang",
                0,
                "must be >= 1",
            ));
        }
        validate_section(&s.section)
    }

    fn validate_discs(&self) -> Result<()> {
        if self.discs.len() != 4 {
            return Err(RotorError::invalid(
                "discs",
                self.discs.len(),
                "exactly 4 discs d1..d4 are required",
            ));
        }
        let length = self.shaft.length_m;
        for (i, d) in self.discs.iter().enumerate() {
            let f = |name: &str| format!("discs[{i}].{name}");
            finite(&f("position_m"), d.position_m)?;
            if d.position_m < 0.0 || d.position_m > length {
                return Err(RotorError::invalid(
                    f("position_m"),
                    d.position_m,
                    format!("disc `{}` is off the shaft [0, {length}] m", d.name),
                ));
            }
            if i > 0 && d.position_m <= self.discs[i - 1].position_m {
                return Err(RotorError::invalid(
                    f("position_m"),
                    d.position_m,
                    format!(
                        "discs must be in strictly increasing order (discs[{}].position_m = {})",
                        i - 1,
                        self.discs[i - 1].position_m
                    ),
                ));
            }
            non_negative(&f("mass_kg"), d.mass_kg)?;
            non_negative(&f("diametral_inertia_kg_m2"), d.diametral_inertia_kg_m2)?;
            non_negative(&f("polar_inertia_kg_m2"), d.polar_inertia_kg_m2)?;
        }
        Ok(())
    }

    fn validate_faults(&self) -> Result<()> {
        if let Some(f) = &self.fault {
            f.validate()?;
        }
        if let Some(a) = &self.amb_fault {
            a.validate(self)?;
        }
        Ok(())
    }

    fn validate_run(&self) -> Result<()> {
        non_negative("operation.speed_rad_s", self.operation.speed_rad_s)?;
        for i in 0..4 {
            non_negative(
                &format!("unbalance.mass_eccentricity_kg_m[{i}]"),
                self.unbalance.mass_eccentricity_kg_m[i],
            )?;
            finite(
                &format!("unbalance.phase_rad[{i}]"),
                self.unbalance.phase_rad[i],
            )?;
        }
        non_negative("noise.intensity_n2_s", self.noise.intensity_n2_s)?;
        non_negative("noise.sensor_noise_m2_s", self.noise.sensor_noise_m2_s)?;
        non_negative("noise.disc_noise_m2_s", self.noise.disc_noise_m2_s)?;
        non_negative(
            "noise.disc_velocity_noise_m2_per_s",
            self.noise.disc_velocity_noise_m2_per_s,
        )
    }
}

fn validate_section(s: &SectionSpec) -> Result<()> {
    match (
        s.outer_diameter_m,
        s.inner_diameter_m,
        s.area_m2,
        s.second_moment_m4,
    ) {
        (Some(outer), inner, None, None) => {
            positive("shaft.section.outer_diameter_m", outer)?;
            let inner = inner.unwrap_or(0.0);
            non_negative("shaft.section.inner_diameter_m", inner)?;
            if inner >= outer {
                return Err(RotorError::invalid(
                    "shaft.section.inner_diameter_m",
                    inner,
                    format!("must be smaller than outer_diameter_m = {outer}"),
                ));
            }
            Ok(())
        }
        (None, None, Some(a), Some(i)) => {
            positive("shaft.section.area_m2", a)?;
            positive("shaft.section.second_moment_m4", i)
        }
        (None, Some(inner), None, None) => Err(RotorError::invalid(
            "shaft.section.outer_diameter_m",
            "(missing)",
            format!("inner_diameter_m = {inner} needs outer_diameter_m"),
        )),
        (None, None, Some(_), None) => Err(RotorError::invalid(
            "shaft.section.second_moment_m4",
            "(missing)",
            "area_m2 needs second_moment_m4",
        )),
        (None, None, None, Some(_)) => Err(RotorError::invalid(
            "shaft.section.area_m2",
            "(missing)",
            "second_moment_m4 needs area_m2",
        )),
        (None, None, None, None) => Err(RotorError::invalid(
            "shaft.section",
            "(empty)",
            "give outer_diameter_m (+ inner_diameter_m) or area_m2 + second_moment_m4",
        )),
        _ => Err(RotorError::invalid(
            "shaft.section",
            "(diameters and area/moment)",
            "give either diameters or area_m2 + second_moment_m4, not both",
        )),
    }
}
