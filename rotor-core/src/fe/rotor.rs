//! The meshed rotor: nodes, shaft elements and discs, ready to assemble.

use super::assembly::RotorMatrices;
use super::disc::DiscElement;
use super::mesh::{Mesh, ShaftPart};
use super::section::{Material, Section};
use super::shaft_element::{Damage, ShaftElement};
use crate::error::Result;
use crate::spec::{DampingSpec, RotorSpec, ShaftSpec};

/// A finite-element rotor: four discs on a Timoshenko shaft, free-free (the
/// AMBs at d1 and d4 are added by the bearing model).
#[derive(Debug, Clone, PartialEq)]
pub struct Rotor {
    nodes: Vec<f64>,
    elements: Vec<ShaftElement>,
    element_parts: Vec<ShaftPart>,
    discs: Vec<DiscElement>,
    damping: DampingSpec,
    damaged_element: Option<usize>,
    damage_zone: Option<(f64, f64)>,
}

/// Bearing discs: the AMBs act at d1 and d4.
const BEARING_DISCS: [usize; 2] = [0, 3];

impl Rotor {
    /// Validates the spec and meshes it.
    pub fn from_spec(spec: &RotorSpec) -> Result<Rotor> {
        Ok(Rotor::from_mesh(spec, Mesh::from_spec(spec)?))
    }

    /// The elements of a valid spec on its mesh.
    pub fn from_mesh(spec: &RotorSpec, mesh: Mesh) -> Rotor {
        let section = section_of(&spec.shaft);
        let s = &spec.shaft;
        let material = Material::new(s.youngs_modulus_pa, s.poisson_ratio, s.density_kg_m3);
        let damage = spec.fault.as_ref().map_or(Damage::HEALTHY, |f| Damage {
            xi_s: f.xi_s,
            xi_b: f.xi_b,
        });
        let elements = mesh
            .nodes
            .windows(2)
            .enumerate()
            .map(|(e, w)| {
                let el = ShaftElement::new(e, w[0], w[1] - w[0], section, material);
                if mesh.damaged_element == Some(e) {
                    el.with_damage(damage)
                } else {
                    el
                }
            })
            .collect();
        let discs = spec
            .discs
            .iter()
            .zip(mesh.disc_nodes)
            .map(|(d, node)| DiscElement {
                name: d.name.clone(),
                node,
                position_m: d.position_m,
                mass_kg: d.mass_kg,
                diametral_inertia_kg_m2: d.diametral_inertia_kg_m2,
                polar_inertia_kg_m2: d.polar_inertia_kg_m2,
            })
            .collect();
        Rotor {
            nodes: mesh.nodes,
            elements,
            element_parts: mesh.element_parts,
            discs,
            damping: spec.damping.clone(),
            damaged_element: mesh.damaged_element,
            damage_zone: mesh.damage_zone,
        }
    }

    pub fn n_nodes(&self) -> usize {
        self.nodes.len()
    }

    /// `4 * n_nodes`.
    pub fn n_dof(&self) -> usize {
        4 * self.nodes.len()
    }

    /// Axial node positions \[m\].
    pub fn node_positions(&self) -> &[f64] {
        &self.nodes
    }

    /// Node index of d1..d4.
    pub fn disc_nodes(&self) -> [usize; 4] {
        std::array::from_fn(|i| self.discs[i].node)
    }

    /// Nodes of the bearing discs d1 and d4.
    pub fn bearing_nodes(&self) -> [usize; 2] {
        BEARING_DISCS.map(|i| self.discs[i].node)
    }

    pub fn elements(&self) -> &[ShaftElement] {
        &self.elements
    }

    /// Shaft part (s1..s3, overhang) of each element.
    pub fn element_parts(&self) -> &[ShaftPart] {
        &self.element_parts
    }

    pub fn discs(&self) -> &[DiscElement] {
        &self.discs
    }

    pub fn damping(&self) -> &DampingSpec {
        &self.damping
    }

    /// Index of the damage-zone element (present even with xi = 1, so that
    /// a healthy twin can name the same element).
    pub fn damaged_element(&self) -> Option<usize> {
        self.damaged_element
    }

    /// Damage zone \[start, end\] \[m\].
    pub fn damage_zone(&self) -> Option<(f64, f64)> {
        self.damage_zone
    }

    /// Same mesh, every element healthy (xi_s = xi_b = 1).
    pub fn healthy_twin(&self) -> Rotor {
        let mut r = self.clone();
        for e in &mut r.elements {
            e.damage = Damage::HEALTHY;
        }
        r
    }

    /// M, C, G (per unit speed) and K of Eq. (9), free-free.
    pub fn assemble(&self) -> RotorMatrices {
        RotorMatrices::assemble(self.n_nodes(), &self.elements, &self.discs, &self.damping)
    }
}

/// The element section of a (validated) shaft spec.
pub fn section_of(shaft: &ShaftSpec) -> Section {
    let s = &shaft.section;
    let nu = shaft.poisson_ratio;
    match (s.outer_diameter_m, s.area_m2, s.second_moment_m4) {
        (Some(outer), _, _) => Section::hollow_circle(
            outer,
            s.inner_diameter_m.unwrap_or(0.0),
            nu,
            shaft.shear_coefficient,
        ),
        (None, Some(a), Some(i)) => Section::from_area_inertia(a, i, nu, shaft.shear_coefficient),
        _ => panic!("section_of: unvalidated shaft.section {s:?}"),
    }
}
