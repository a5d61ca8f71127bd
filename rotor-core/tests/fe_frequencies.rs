//! Natural frequencies of uniform beams (20 elements, no discs, spin 0)
//! against closed-form Euler-Bernoulli and Timoshenko results (pinned-pinned
//! and free-free), and the
//! rigid-body modes of a free rotor.

use nalgebra::{DMatrix, SymmetricEigen};
use rotor_core::fe::{dof, Dof, Material, Rotor, RotorMatrices, Section, ShaftElement};
use rotor_core::spec::{DampingSpec, RotorSpec};

const N_EL: usize = 20;

fn beam(length: f64, section: Section, material: Material) -> RotorMatrices {
    beam_of(N_EL, length, section, material)
}

fn beam_of(n_el: usize, length: f64, section: Section, material: Material) -> RotorMatrices {
    let le = length / n_el as f64;
    let elements: Vec<ShaftElement> = (0..n_el)
        .map(|e| ShaftElement::new(e, e as f64 * le, le, section, material))
        .collect();
    let none = DampingSpec {
        disc_viscous_n_s_m: 0.0,
        stiffness_proportional_s: 0.0,
    };
    RotorMatrices::assemble(n_el + 1, &elements, &[], &none)
}

fn sub(a: &DMatrix<f64>, idx: &[usize]) -> DMatrix<f64> {
    DMatrix::from_fn(idx.len(), idx.len(), |i, j| a[(idx[i], idx[j])])
}

/// Eigenvalues omega^2 of K x = omega^2 M x, ascending, via the Cholesky
/// factor M = L L^T: eig(L^-1 K L^-T).
fn generalized_eigenvalues(k: &DMatrix<f64>, m: &DMatrix<f64>) -> Vec<f64> {
    let l = m.clone().cholesky().expect("M positive definite").l();
    let linv = l.try_inverse().unwrap();
    let a = &linv * k * linv.transpose();
    let a = (&a + a.transpose()) * 0.5;
    let mut ev: Vec<f64> = SymmetricEigen::new(a).eigenvalues.iter().copied().collect();
    ev.sort_by(|x, y| x.partial_cmp(y).unwrap());
    ev
}

/// x-y plane DOFs (y, phi) of all nodes, minus `pinned` nodes' y.
fn xy_dofs(pinned: &[usize]) -> Vec<usize> {
    (0..=N_EL)
        .flat_map(|n| [dof(n, Dof::Y), dof(n, Dof::Phi)])
        .filter(|&d| !pinned.iter().any(|&p| d == dof(p, Dof::Y)))
        .collect()
}

fn steel() -> Material {
    Material::new(2.1e11, 0.3, 7850.0)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b
}

#[test]
fn slender_beam_matches_euler_bernoulli() {
    // L / d = 200: shear and rotary inertia change these by < 0.05 %.
    let (length, d) = (2.0, 0.01);
    let section = Section::hollow_circle(d, 0.0, 0.3, None);
    let mat = steel();
    let mats = beam(length, section, mat);
    let scale = (mat.youngs_modulus_pa * section.second_moment_m4
        / (mat.density_kg_m3 * section.area_m2 * length.powi(4)))
    .sqrt();

    let pinned = xy_dofs(&[0, N_EL]);
    let ev = generalized_eigenvalues(&sub(&mats.k, &pinned), &sub(&mats.m, &pinned));
    for n in 1..=4 {
        let exact = (n as f64 * std::f64::consts::PI).powi(2) * scale;
        let fe = ev[n - 1].sqrt();
        assert!(
            rel(fe, exact) < 5e-3,
            "pinned-pinned mode {n}: {fe} vs {exact}"
        );
    }

    let free = xy_dofs(&[]);
    let ev = generalized_eigenvalues(&sub(&mats.k, &free), &sub(&mats.m, &free));
    assert!(
        ev[0].abs() < 1e-6 * ev[2] && ev[1].abs() < 1e-6 * ev[2],
        "two rigid-body modes"
    );
    for (n, bl) in [4.730_040_7, 7.853_204_6, 10.995_607_8, 14.137_165_5]
        .into_iter()
        .enumerate()
    {
        let exact = bl * bl * scale;
        let fe = ev[n + 2].sqrt();
        assert!(
            rel(fe, exact) < 5e-3,
            "free-free mode {}: {fe} vs {exact}",
            n + 1
        );
    }
}

/// Lower root omega of the simply supported Timoshenko beam for wave
/// number k = n pi / L (mode w = W sin kx, psi = Psi cos kx):
/// (kGA k^2 - rho A w^2)(EI k^2 + kGA - rho I w^2) - (kGA k)^2 = 0.
fn timoshenko_pinned(n: usize, length: f64, s: &Section, m: &Material) -> f64 {
    let k = n as f64 * std::f64::consts::PI / length;
    let (ra, ri) = (
        m.density_kg_m3 * s.area_m2,
        m.density_kg_m3 * s.second_moment_m4,
    );
    let kga = s.shear_coefficient * m.shear_modulus_pa * s.area_m2;
    let ei = m.youngs_modulus_pa * s.second_moment_m4;
    let a = ra * ri;
    let b = -(ra * (ei * k * k + kga) + ri * kga * k * k);
    let c = kga * k * k * ei * k * k;
    let w2 = (-b - (b * b - 4.0 * a * c).sqrt()) / (2.0 * a);
    w2.sqrt()
}

#[test]
fn thick_beam_matches_timoshenko_pinned_pinned() {
    // L / d = 5: shear and rotary inertia lower the frequencies by 5-25 %.
    let (length, d) = (0.5, 0.1);
    let section = Section::hollow_circle(d, 0.0, 0.3, None);
    let mat = steel();
    let mats = beam(length, section, mat);
    let pinned = xy_dofs(&[0, N_EL]);
    let ev = generalized_eigenvalues(&sub(&mats.k, &pinned), &sub(&mats.m, &pinned));
    let eb = (mat.youngs_modulus_pa * section.second_moment_m4
        / (mat.density_kg_m3 * section.area_m2))
        .sqrt()
        / length.powi(2);
    for n in 1..=3 {
        let exact = timoshenko_pinned(n, length, &section, &mat);
        let fe = ev[n - 1].sqrt();
        assert!(rel(fe, exact) < 5e-3, "mode {n}: {fe} vs {exact}");
        // The test discriminates: Euler-Bernoulli would be far off.
        let euler = (n as f64 * std::f64::consts::PI).powi(2) * eb;
        assert!(
            rel(euler, exact) > 0.04,
            "mode {n}: EB {euler} vs Timoshenko {exact}"
        );
    }
}

/// Uniform beam properties for the free-free Timoshenko frequency equation.
#[derive(Clone, Copy)]
struct Beam {
    length: f64,
    ei: f64,
    kga: f64,
    rho_a: f64,
    rho_i: f64,
}

impl Beam {
    fn of(length: f64, s: &Section, m: &Material) -> Beam {
        Beam {
            length,
            ei: m.youngs_modulus_pa * s.second_moment_m4,
            kga: s.shear_coefficient * m.shear_modulus_pa * s.area_m2,
            rho_a: m.density_kg_m3 * s.area_m2,
            rho_i: m.density_kg_m3 * s.second_moment_m4,
        }
    }

    /// Second-spectrum cut-off sqrt(kGA / rho I) [rad/s]: below it the
    /// solution has one hyperbolic and one trigonometric part.
    fn cutoff(&self) -> f64 {
        if self.rho_i == 0.0 {
            f64::INFINITY
        } else {
            (self.kga / self.rho_i).sqrt()
        }
    }

    /// Frequency determinant of the free-free Timoshenko beam (the classical
    /// closed form, cf. Huang 1961; derived here). Deflection w, section
    /// rotation psi, harmonic at omega:
    ///   kGA (w'' - psi') + rho A omega^2 w = 0,
    ///   EI psi'' + kGA (w' - psi) + rho I omega^2 psi = 0,
    /// shear force Q = kGA (w' - psi), bending moment M = EI psi'.
    /// Eliminating psi: EI w'''' + omega^2 b w'' - c w = 0 with
    /// b = rho I + EI rho A / kGA, c = rho A omega^2 (1 - rho I omega^2 / kGA),
    /// so w ~ e^{lambda x}, EI s^2 + omega^2 b s - c = 0, s = lambda^2. Below
    /// the cut-off c > 0: one root s = alpha^2 > 0, one s = -beta^2 < 0, and
    ///   w = C1 cosh(alpha x) + C2 sinh(alpha x) + C3 cos(beta x) + C4 sin(beta x).
    /// With a = rho A omega^2 / kGA the first equation gives psi' = w'' + a w,
    /// hence term by term:
    ///   cosh: psi = (alpha^2+a)/alpha sinh, Q = -kGA a/alpha sinh, M = EI (alpha^2+a) cosh
    ///   sinh: psi = (alpha^2+a)/alpha cosh, Q = -kGA a/alpha cosh, M = EI (alpha^2+a) sinh
    ///   cos:  psi = (a-beta^2)/beta sin,    Q = -kGA a/beta sin,   M = EI (a-beta^2) cos
    ///   sin:  psi = -(a-beta^2)/beta cos,   Q = +kGA a/beta cos,   M = EI (a-beta^2) sin
    /// Free at x = 0 (Q = M = 0): C1 = (a - beta^2) p, C3 = -(alpha^2 + a) p,
    /// C2 = alpha q, C4 = beta q. Free at x = L, a 2x2 system in (p, q)
    /// (ch = cosh alpha L, sh = sinh alpha L, cs = cos beta L, sn = sin beta L):
    ///   Q(L) / (kGA a) = p [-(a-beta^2)/alpha sh + (alpha^2+a)/beta sn] + q [cs - ch],
    ///   M(L) / EI      = p [(alpha^2+a)(a-beta^2)(ch - cs)] + q [(alpha^2+a) alpha sh + (a-beta^2) beta sn],
    /// whose determinant must vanish. For kGA -> inf, rho I -> 0 (alpha = beta,
    /// a = 0) it is 2 alpha^4 (cosh cos - 1), the Euler-Bernoulli equation.
    fn free_free_determinant(&self, w: f64) -> f64 {
        let w2 = w * w;
        let b = self.rho_i + self.ei * self.rho_a / self.kga;
        let c = self.rho_a * w2 * (1.0 - self.rho_i * w2 / self.kga);
        assert!(c > 0.0, "omega {w} rad/s is above the cut-off");
        let disc = (w2 * w2 * b * b + 4.0 * self.ei * c).sqrt();
        let alpha2 = (-w2 * b + disc) / (2.0 * self.ei);
        let beta2 = (w2 * b + disc) / (2.0 * self.ei);
        let (al, be) = (alpha2.sqrt(), beta2.sqrt());
        let a = self.rho_a * w2 / self.kga;
        let (ch, sh) = ((al * self.length).cosh(), (al * self.length).sinh());
        let (cs, sn) = ((be * self.length).cos(), (be * self.length).sin());
        let q_p = -(a - beta2) / al * sh + (alpha2 + a) / be * sn;
        let q_q = cs - ch;
        let m_p = (alpha2 + a) * (a - beta2) * (ch - cs);
        let m_q = (alpha2 + a) * al * sh + (a - beta2) * be * sn;
        q_p * m_q - q_q * m_p
    }

    /// The first `count` elastic free-free frequencies [rad/s] below `w_max`:
    /// sign changes of the determinant on a fine grid, refined by bisection.
    fn free_free_frequencies(&self, count: usize, w_max: f64) -> Vec<f64> {
        let w_max = w_max.min(self.cutoff() * (1.0 - 1e-9));
        let steps = 20_000;
        let grid = |k: usize| w_max * k as f64 / steps as f64;
        let mut roots = Vec::new();
        let (mut w0, mut d0) = (grid(1), self.free_free_determinant(grid(1)));
        for k in 2..=steps {
            let (w1, d1) = (grid(k), self.free_free_determinant(grid(k)));
            if d0.signum() != d1.signum() {
                let (mut lo, mut hi) = (w0, w1);
                while hi - lo > 1e-14 * hi {
                    let mid = 0.5 * (lo + hi);
                    if self.free_free_determinant(mid).signum() == d0.signum() {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                roots.push(0.5 * (lo + hi));
                if roots.len() == count {
                    break;
                }
            }
            (w0, d0) = (w1, d1);
        }
        roots
    }
}

#[test]
fn free_free_reference_reduces_to_euler_bernoulli() {
    // The reference itself: without shear flexibility and rotary inertia it
    // must give the roots beta L of cosh cos = 1.
    let b = Beam {
        length: 1.0,
        ei: 1.0,
        kga: 1e12,
        rho_a: 1.0,
        rho_i: 0.0,
    };
    let roots = b.free_free_frequencies(4, 300.0);
    assert_eq!(roots.len(), 4, "{roots:?}");
    for (w, bl) in roots
        .iter()
        .zip([4.730_040_745, 7.853_204_624, 10.995_607_838, 14.137_165_491])
    {
        assert!(rel(*w, bl * bl) < 1e-8, "{w} vs {}", bl * bl);
    }
}

#[test]
fn thick_beam_matches_timoshenko_free_free() {
    // L / d = 5, as for pinned-pinned: shear and rotary inertia lower the
    // free-free frequencies far below Euler-Bernoulli.
    let (length, d) = (0.5, 0.1);
    let section = Section::hollow_circle(d, 0.0, 0.3, None);
    let mat = steel();
    let b = Beam::of(length, &section, &mat);
    let eb = (b.ei / b.rho_a).sqrt() / length.powi(2);
    let euler = [4.730_040_7, 7.853_204_6, 10.995_607_8, 14.137_165_5].map(|bl: f64| bl * bl * eb);
    let exact = b.free_free_frequencies(4, 2.0 * euler[3]);
    assert_eq!(
        exact.len(),
        4,
        "four roots below the cut-off {} rad/s: {exact:?}",
        b.cutoff()
    );
    // Elastic free-free frequencies of the FE beam [rad/s], rigid-body modes checked and skipped.
    let fe = |n_el: usize| -> Vec<f64> {
        let mats = beam_of(n_el, length, section, mat);
        let free: Vec<usize> = (0..=n_el)
            .flat_map(|n| [dof(n, Dof::Y), dof(n, Dof::Phi)])
            .collect();
        let ev = generalized_eigenvalues(&sub(&mats.k, &free), &sub(&mats.m, &free));
        assert!(
            ev[0].abs() < 1e-6 * ev[2] && ev[1].abs() < 1e-6 * ev[2],
            "two rigid-body modes: {:?}",
            &ev[..3]
        );
        ev[2..6].iter().map(|v| v.sqrt()).collect()
    };
    let (coarse, fine) = (fe(N_EL), fe(2 * N_EL));
    for n in 0..4 {
        let (e20, e40) = (rel(coarse[n], exact[n]), rel(fine[n], exact[n]));
        eprintln!(
            "free-free mode {}: Timoshenko {:.2} rad/s, FE {:.2} ({e20:.2e}) with {N_EL} elements, {:.2} ({e40:.2e}) with {}, Euler-Bernoulli {:.2}",
            n + 1,
            exact[n],
            coarse[n],
            fine[n],
            2 * N_EL,
            euler[n]
        );
        // The 0.5 % with 20 elements holds for the first three
        // elastic modes; the fourth needs 40 (0.96 % with 20).
        let tol = if n < 3 { e20 } else { e40 };
        assert!(
            tol < 5e-3,
            "free-free mode {}: FE {} / {} vs Timoshenko {}",
            n + 1,
            coarse[n],
            fine[n],
            exact[n]
        );
        // The FE converges onto this reference (second order in the element
        // length), not onto some other limit.
        assert!(
            e40 < e20 / 3.0,
            "mode {}: error {e20:e} with {N_EL}, {e40:e} with {}",
            n + 1,
            2 * N_EL
        );
        // The test discriminates: Euler-Bernoulli would be far off.
        assert!(
            rel(euler[n], exact[n]) > 0.04,
            "mode {}: EB {} vs Timoshenko {}",
            n + 1,
            euler[n],
            exact[n]
        );
    }
}

fn zero_count(k: &DMatrix<f64>) -> (usize, f64) {
    let ev = SymmetricEigen::new(k.clone()).eigenvalues;
    let kmax = ev.max();
    (
        ev.iter().filter(|v| v.abs() < 1e-9 * kmax).count(),
        ev.min() / kmax,
    )
}

#[test]
fn free_rotor_matrices_structure() {
    let section = Section::hollow_circle(0.006, 0.004, 0.3, None);
    let beam = beam(0.45, section, steel());
    let rotor = Rotor::from_spec(&RotorSpec::default()).unwrap().assemble();
    let faulty = {
        let spec = rotor_core::spec::PaperCase::all()[4].apply(&RotorSpec::default());
        Rotor::from_spec(&spec).unwrap().assemble()
    };
    for mats in [beam, rotor, faulty] {
        assert_eq!(mats.m, mats.m.transpose());
        assert_eq!(mats.k, mats.k.transpose());
        assert_eq!(mats.c, mats.c.transpose());
        assert_eq!(mats.g, -mats.g.transpose());
        assert!(mats.m.clone().cholesky().is_some(), "M positive definite");
        let (zeros, min) = zero_count(&mats.k);
        assert_eq!(zeros, 4, "free rotor: 2 rigid-body modes per plane");
        assert!(min > -1e-9, "K positive semi-definite");
    }
}

#[test]
fn gyroscopic_stiffens_forward_whirl() {
    // Free-free default rotor spinning, no damping: the double standstill
    // frequency of the first flexible mode splits into a backward (lower)
    // and a forward (higher) whirl. Forward whirl turns from +y to +z, the
    // sense of the spin about +x: z = Re(-i y), i.e. Im(z / y) < 0.
    use nalgebra::Complex;
    let rotor = Rotor::from_spec(&RotorSpec::default()).unwrap();
    let mats = rotor.assemble();
    let n = rotor.n_dof();
    let minv = mats.m.clone().try_inverse().unwrap();
    let omega = 100.0;
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    a.view_mut((0, n), (n, n)).fill_with_identity();
    a.view_mut((n, 0), (n, n)).copy_from(&(-&minv * &mats.k));
    a.view_mut((n, n), (n, n))
        .copy_from(&(-&minv * &mats.g * omega));
    let still = generalized_eigenvalues(&mats.k, &mats.m);
    let w0 = still.iter().copied().find(|&x| x > 1.0).unwrap().sqrt();
    let ev = a.complex_eigenvalues();
    // (The rigid-body modes are a defective zero eigenvalue: skip them.)
    let worst = ev
        .iter()
        .filter(|l| l.norm() > 1.0)
        .map(|l| l.re.abs() / l.norm())
        .fold(0.0, f64::max);
    assert!(
        worst < 1e-8,
        "undamped: eigenvalues on the imaginary axis, worst re/|l| = {worst}"
    );
    let mut pair: Vec<Complex<f64>> = ev
        .iter()
        .copied()
        .filter(|l| l.im > 0.8 * w0 && l.im < 1.2 * w0)
        .collect();
    pair.sort_by(|x, y| x.im.partial_cmp(&y.im).unwrap());
    assert_eq!(pair.len(), 2, "{pair:?} around {w0}");
    assert!(pair[0].im < w0 * (1.0 - 1e-4) && pair[1].im > w0 * (1.0 + 1e-4));
    // Which is which: a force rotating forward at d2 (f_y = cos wt,
    // f_z = sin wt, i.e. F_z = -i F_y) only excites forward modes of an
    // axisymmetric rotor, a backward one only backward modes. Steady state:
    // (K - w^2 M + i w Omega G) X = F.
    let node = rotor.disc_nodes()[1];
    let response = |w: f64, fz: Complex<f64>| {
        let c = |m: &DMatrix<f64>| m.map(|x| Complex::new(x, 0.0));
        let z = c(&mats.k) - c(&mats.m) * Complex::new(w * w, 0.0)
            + c(&mats.g) * Complex::new(0.0, w * omega);
        let mut f = nalgebra::DVector::<Complex<f64>>::zeros(n);
        f[dof(node, Dof::Y)] = Complex::new(1.0, 0.0);
        f[dof(node, Dof::Z)] = fz;
        z.lu().solve(&f).unwrap().norm()
    };
    let (forward, backward) = (Complex::new(0.0, -1.0), Complex::new(0.0, 1.0));
    let near = |l: Complex<f64>| l.im * (1.0 + 1e-7);
    assert!(
        response(near(pair[1]), forward) > 1e3 * response(near(pair[0]), forward),
        "upper mode whirls forward"
    );
    assert!(
        response(near(pair[0]), backward) > 1e3 * response(near(pair[1]), backward),
        "lower mode whirls backward"
    );
}
