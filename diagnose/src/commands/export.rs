//! `diagnose export`: the closed-loop matrices and the stationary
//! covariance, for checks in other tools (numpy/scipy, MATLAB, ...).
//!
//! With `--sampled-step H` it also exports the exact stationary statistics
//! of the sampled-data loop that an FMI master runs at communication step
//! `H`. The co-simulation master reproduces that loop bit for bit (zero-order
//! hold of the currents, exact plant step, discretized controller), so its
//! recorded statistics must match this prediction, not the continuous `P`:
//! the difference between the two is the discretization error of the
//! co-simulation (+200 % at H = 1e-3 s), which a statistical check against
//! `P` cannot tell apart from a wrong master.

use std::path::{Path, PathBuf};

use clap::ValueEnum;
use nalgebra::DMatrix;
use rotor_core::controller::AXES;
use rotor_core::correlation::{
    output_correlations_discrete, stationary_covariance, stationary_covariance_discrete,
};
use rotor_core::stepper::{sampled_loop_matrices, Ordering};
use serde_json::json;

use crate::common::{emit, emit_json, parse_speed, ModelArg, RotorArgs};
use crate::error::{Error, Result};
use crate::npy::write_npy;

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// One JSON file per matrix: `{"name", "shape": [rows, cols], "data": [[row 0], ...]}`.
    Json,
    /// One NPY 1.0 file per matrix (`<f8`, C order): `numpy.load`.
    Npy,
}

#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub common: RotorArgs,
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// File format of the matrices.
    #[arg(long, value_enum, default_value_t = Format::Npy)]
    pub format: Format,
    /// Mechanical model.
    #[arg(long, value_enum, default_value_t = ModelArg::Full)]
    pub model: ModelArg,
    /// Spin speed [rad/s]. Default: `operation.speed_rad_s` of the rotor file.
    #[arg(long, value_name = "RAD_S", value_parser = parse_speed, allow_hyphen_values = true)]
    pub speed: Option<f64>,
    /// Also export the sampled-data loop's exact stationary prediction for
    /// this communication step [s] (what `cosim` at `step_s = H` must
    /// reproduce): F_sampled, Q_sampled, P_sampled, C_signals, R_sampled.
    #[arg(long, value_name = "SECONDS", value_parser = parse_step, allow_hyphen_values = true)]
    pub sampled_step: Option<f64>,
    /// Exchange order of the sampled loop, as cosim's `ordering`.
    /// [default: gauss-seidel]
    #[arg(long, value_enum, requires = "sampled_step")]
    pub ordering: Option<OrderingArg>,
    /// Number of lags of R_sampled beyond lag 0 (the Bartlett standard
    /// error of a sample variance needs them out to the correlation time).
    /// [default: 0]
    #[arg(long, value_name = "N", requires = "sampled_step")]
    pub lags: Option<usize>,
    /// Spacing of R_sampled's lags in communication steps: cosim's
    /// `decimation`, so the lags are those of the recorded samples. [default: 1]
    #[arg(long, value_name = "STEPS", requires = "sampled_step")]
    pub lag_stride: Option<usize>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum OrderingArg {
    /// Plant steps first, the controller then sees the new displacements.
    GaussSeidel,
    /// Both step with the values of the start of the step.
    Jacobi,
}

impl OrderingArg {
    fn ordering(self) -> Ordering {
        match self {
            OrderingArg::GaussSeidel => Ordering::GaussSeidel,
            OrderingArg::Jacobi => Ordering::Jacobi,
        }
    }

    fn name(self) -> &'static str {
        match self {
            OrderingArg::GaussSeidel => "gauss-seidel",
            OrderingArg::Jacobi => "jacobi",
        }
    }
}

/// A communication step [s]: finite and > 0.
fn parse_step(s: &str) -> std::result::Result<f64, String> {
    let x: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a number"))?;
    if !x.is_finite() || x <= 0.0 {
        return Err(format!("{x} s must be finite and > 0"));
    }
    Ok(x)
}

fn write_matrix(dir: &Path, name: &str, m: &DMatrix<f64>, format: Format) -> Result<String> {
    match format {
        Format::Npy => {
            let file = format!("{name}.npy");
            write_npy(&dir.join(&file), m)?;
            Ok(file)
        }
        Format::Json => {
            let file = format!("{name}.json");
            let rows: Vec<Vec<f64>> = (0..m.nrows())
                .map(|i| m.row(i).iter().copied().collect())
                .collect();
            let text = serde_json::to_string(
                &json!({ "name": name, "shape": [m.nrows(), m.ncols()], "data": rows }),
            )
            .map_err(|e| Error::io(dir.join(&file), std::io::Error::other(e)))?;
            let path = dir.join(&file);
            std::fs::write(&path, text).map_err(|e| Error::io(&path, e))?;
            Ok(file)
        }
    }
}

pub fn run(args: &Args, out: &mut dyn std::io::Write) -> Result<()> {
    let sys = args.common.load()?;
    let speed = args.speed.unwrap_or(sys.spec.operation.speed_rad_s);
    let cl = sys.closed_loop(args.model.model(), speed)?;
    // An unstable loop has no stationary covariance.
    cl.check_stable()?;
    let w = sys.noise_intensity();
    let b = cl.b_force.clone();
    let q = &b * &w * b.transpose();
    let p = stationary_covariance(&cl.a, &q)?;
    let residual = (&cl.a * &p + &p * cl.a.transpose() + &q).norm() / q.norm();
    let a_unb = cl.with_unbalance_states();
    // Before anything is written: a step the sampled loop is unstable at
    // leaves no half-filled output directory.
    let sampled = args
        .sampled_step
        .map(|h| sampled_statistics(args, &sys, &cl, h))
        .transpose()?;

    std::fs::create_dir_all(&args.out).map_err(|e| Error::io(&args.out, e))?;
    let c_sensor = cl.c_sensor();
    let c_disc = cl.c_disc();
    let matrices: [(&str, &DMatrix<f64>, &str); 7] = [
        ("A", &cl.a, "closed-loop state matrix A_f of Eq. (15)-(16) without the unbalance states: x = [q; q'; x_c]"),
        ("A_with_unbalance", &a_unb, "A_f with the 8 unbalance force states appended (Eq. 16, the paper's 80 x 80 for the 6-node mesh); eigenvalues +-i speed are marginal"),
        ("B", &b, "B_f: disc forces [N] (y_d1, z_d1, ..., y_d4, z_d4) -> state derivative"),
        ("W", &w, "two-sided white-noise intensity of the 8 disc forces [N^2 s]: E[w(t) w(s)^T] = W delta(t - s)"),
        ("C_sensor", &c_sensor, "state -> bearing sensor displacements [m], order y1, y4, z1, z4"),
        ("C_disc", &c_disc, "state -> disc displacements y_d1..y_d4, z_d1..z_d4 [m] then velocities [m/s]"),
        ("P", &p, "stationary covariance: A P + P A^T + B W B^T = 0 (Eq. 21), rotor_core::correlation::stationary_covariance (balanced Bartels-Stewart)"),
    ];
    let mut files = serde_json::Map::new();
    for (name, m, what) in matrices {
        let file = write_matrix(&args.out, name, m, args.format)?;
        files.insert(
            name.into(),
            json!({ "file": file, "shape": [m.nrows(), m.ncols()], "description": what }),
        );
    }
    let sampled = match sampled {
        Some((mats, meta)) => {
            for (name, mat, what) in mats {
                let file = write_matrix(&args.out, name, &mat, args.format)?;
                files.insert(name.into(), json!({ "file": file, "shape": [mat.nrows(), mat.ncols()], "description": what }));
            }
            Some(meta)
        }
        None => None,
    };

    // State layout.
    let mech = sys.mechanical(args.model.model())?;
    let n = mech.n_dof();
    let (positions, node_label): (Vec<f64>, &str) = match args.model {
        ModelArg::Full => (sys.rotor.node_positions().to_vec(), "node"),
        ModelArg::Reduced => (
            sys.spec.discs.iter().map(|d| d.position_m).collect(),
            "disc",
        ),
    };
    let dof_names = ["y", "z", "phi", "theta"];
    let dof_units = ["m", "m", "rad", "rad"];
    let vel_units = ["m/s", "m/s", "rad/s", "rad/s"];
    let mut states = Vec::new();
    for i in 0..n {
        states.push(json!({ "index": i, "name": format!("{}_{node_label}{}", dof_names[i % 4], i / 4), "unit": dof_units[i % 4] }));
    }
    for i in 0..n {
        states.push(json!({ "index": n + i, "name": format!("d{}_{node_label}{}/dt", dof_names[i % 4], i / 4), "unit": vel_units[i % 4] }));
    }
    for (ax, name) in AXES.iter().enumerate() {
        for k in 0..6 {
            states.push(json!({ "index": 2 * n + 6 * ax + k, "name": format!("xc_{name}_{}", k + 1), "unit": "V (canonical state in normalised time tau = w0 t, see rotor_core::controller)" }));
        }
    }
    let nx = cl.n_states();
    let discs: Vec<&str> = sys.spec.discs.iter().map(|d| d.name.as_str()).collect();
    let unbalance_states: Vec<_> = (0..8).map(|k| json!({ "index": nx + k, "name": format!("F_{}_{}", ["y", "z"][k % 2], discs[k / 2]), "unit": "N" })).collect();
    let disc_nodes: Vec<usize> = match args.model {
        ModelArg::Full => sys.rotor.disc_nodes().to_vec(),
        ModelArg::Reduced => vec![0, 1, 2, 3],
    };
    let meta = json!({
        "rotor": args.common.label(),
        "model": args.model.name(),
        "speed_rad_s": speed,
        "format": match args.format { Format::Npy => "npy (NPY 1.0, little-endian <f8, C order)", Format::Json => "json ({name, shape, data: rows})" },
        "files": files,
        "equations": {
            "dynamics": "x' = A x + B w, E[w(t) w(s)^T] = W delta(t - s)",
            "covariance": "A P + P A^T + B W B^T = 0 (Eq. 21)",
            "correlation": "R_xx(tau) = P expm(A^T tau), tau >= 0",
            "sensors": "y_sensor = C_sensor x",
        },
        "n_states": nx,
        "n_dof": n,
        "dof_order": "per node [y, z, phi, theta], index 4 node + k; phi = +dy/dx, theta = -dz/dx (docs/conventions.md)",
        "positions_m": positions,
        "disc_names": discs,
        "disc_nodes": disc_nodes,
        "states": states,
        "unbalance_states": unbalance_states,
        "inputs": discs.iter().flat_map(|d| [format!("F_y_{d}"), format!("F_z_{d}")]).collect::<Vec<_>>(),
        "input_unit": "N",
        "sensor_outputs": AXES,
        "noise_intensity_n2_s": sys.spec.noise.intensity_n2_s,
        "controller_time_scale_rad_s": sys.transfer_function.time_scale(),
        "spectral_abscissa_1_s": cl.spectral_abscissa()?,
        "lyapunov_relative_residual": residual,
    });
    let mut meta = meta;
    if let Some(s) = &sampled {
        meta["sampled_loop"] = s.clone();
    }
    let meta_path = args.out.join("metadata.json");
    let text = serde_json::to_string_pretty(&meta)
        .map_err(|e| Error::io(&meta_path, std::io::Error::other(e)))?;
    std::fs::write(&meta_path, text).map_err(|e| Error::io(&meta_path, e))?;

    if args.common.json {
        let mut summary = json!({ "out": args.out.display().to_string(), "files": meta["files"], "metadata": "metadata.json", "lyapunov_relative_residual": residual });
        if let Some(s) = &sampled {
            summary["sampled_loop"] = s.clone();
        }
        emit_json(out, &summary)?;
    } else {
        let mut s = format!(
            "Exported the {} model of {} at {speed} rad/s to {}:\n",
            args.model.name(),
            args.common.label(),
            args.out.display()
        );
        for (name, v) in meta["files"].as_object().into_iter().flatten() {
            let shape = &v["shape"];
            s.push_str(&format!(
                "  {:<18} {:<24} {} x {}\n",
                name,
                v["file"].as_str().unwrap_or(""),
                shape[0],
                shape[1]
            ));
        }
        s.push_str(&format!("  {:<18} {:<24} state layout, units\nLyapunov relative residual ||A P + P A^T + B W B^T||_F / ||B W B^T||_F = {residual:.3e}\n", "metadata", "metadata.json"));
        if let Some(v) = &sampled {
            s.push_str(&format!(
                "Sampled loop at H = {} s ({}): discrete Ljapunov relative residual {:.3e}, spectral radius of F {:.9}\n",
                v["step_s"], v["ordering"].as_str().unwrap_or(""), v["discrete_lyapunov_relative_residual"].as_f64().unwrap_or(f64::NAN), v["spectral_radius"].as_f64().unwrap_or(f64::NAN)
            ));
        }
        emit(out, &s)?;
    }
    Ok(())
}

/// Named matrices with their descriptions, and the `sampled_loop` metadata.
type Sampled = (Vec<(&'static str, DMatrix<f64>, String)>, serde_json::Value);

/// The sampled loop's stationary statistics at communication step `h` [s].
fn sampled_statistics(
    args: &Args,
    sys: &rotor_core::RotorAmbSystem,
    cl: &rotor_core::closed_loop::ClosedLoop,
    h: f64,
) -> Result<Sampled> {
    let ordering = args.ordering.unwrap_or(OrderingArg::GaussSeidel);
    let lags = args.lags.unwrap_or(0);
    let stride = args.lag_stride.unwrap_or(1);
    if stride == 0 {
        return Err(Error::arg(
            "--lag-stride",
            stride,
            "the lag spacing must be at least 1 communication step",
        ));
    }
    let noise = sys.noise();
    let step_err = |e: rotor_core::RotorError| {
        Error::arg(
            "--sampled-step",
            h,
            format!("the sampled loop has no stationary statistics at this step: {e}"),
        )
    };
    // Same state layout as A and P ([x_m; x_c]), sampled after each full
    // communication step, so C_sensor and C_disc apply to P_sampled.
    let (f, qd) = sampled_loop_matrices(&cl.plant, &cl.controller, &noise, ordering.ordering(), h)
        .map_err(step_err)?;
    let pd = stationary_covariance_discrete(&f, &qd).map_err(step_err)?;
    let pd = (&pd + pd.transpose()) * 0.5;
    let rho = rotor_core::linalg::eigenvalues(&f)?
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max);
    let residual = (&f * &pd * f.transpose() + &qd - &pd).norm() / qd.norm();

    // The FMU's real outputs (fmu-rotor): disc signals, then the bearing
    // sensors. With sensor noise the bearing outputs add a white term that
    // is correlated with the controller state, which z does not carry, so
    // they are left out rather than predicted wrongly.
    let mut c_rows: Vec<DMatrix<f64>> = Vec::new();
    let mut names = Vec::new();
    let mut units = Vec::new();
    let c_disc = cl.c_disc();
    for (k, (sig, unit)) in [("y", "m"), ("z", "m"), ("vy", "m/s"), ("vz", "m/s")]
        .iter()
        .enumerate()
    {
        for d in 0..4 {
            c_rows.push(c_disc.rows(4 * k + d, 1).into_owned());
            names.push(format!("d{}_{sig}", d + 1));
            units.push(*unit);
        }
    }
    let sensors_included = noise.sensor_intensity_m2_s == 0.0;
    if sensors_included {
        let c_sensor = cl.c_sensor();
        for (i, axis) in AXES.iter().enumerate() {
            c_rows.push(c_sensor.rows(i, 1).into_owned());
            names.push(format!("bearing_{axis}"));
            units.push("m");
        }
    }
    let m = c_rows.len();
    let c = DMatrix::from_fn(m, f.ncols(), |i, j| c_rows[i][(0, j)]);
    // Lags of the recorded (decimated) samples: powers of F^stride.
    let mut f_stride = DMatrix::identity(f.nrows(), f.ncols());
    let (mut base, mut e) = (f.clone(), stride);
    while e > 0 {
        if e & 1 == 1 {
            f_stride = &f_stride * &base;
        }
        base = &base * &base;
        e >>= 1;
    }
    let r = output_correlations_discrete(&pd, &f_stride, &c, lags);
    let mut stacked = DMatrix::zeros(m * (lags + 1), m);
    for (k, rk) in r.iter().enumerate() {
        stacked.view_mut((m * k, 0), (m, m)).copy_from(rk);
    }
    let meta = json!({
        "step_s": h,
        "ordering": ordering.name(),
        "lags": lags,
        "lag_stride_steps": stride,
        "lag_spacing_s": stride as f64 * h,
        "signals": names,
        "signal_units": units,
        "bearing_sensors_included": sensors_included,
        "sensor_noise_m2_s": noise.sensor_intensity_m2_s,
        "spectral_radius": rho,
        "discrete_lyapunov_relative_residual": residual,
        "equations": {
            "dynamics": "z_(k+1) = F z_k + e_k, E[e_k e_j^T] = Q delta_kj (rotor_core::stepper::sampled_loop_matrices)",
            "covariance": "F P F^T + Q = P",
            "correlation": "R(k) = C P (F^T)^(k stride) C^T",
            "signals": "s = C_signals z",
        },
    });
    let matrices = vec![
        ("F_sampled", f, format!("sampled loop z_(k+1) = F z_k + e_k at H = {h} s, z = [x_m; x_c] (the layout of A) after each communication step, {} ordering", ordering.name())),
        ("Q_sampled", qd, "E[e_k e_k^T]: plant force noise over one step, and sensor noise through the controller".into()),
        ("P_sampled", pd, "stationary covariance of the sampled loop: F P F^T + Q = P (rotor_core::correlation::stationary_covariance_discrete)".into()),
        ("C_signals", c, "z -> the recorded FMU outputs listed in sampled_loop.signals (metadata.json)".into()),
        ("R_sampled", stacked, format!("R(k) = E[s_j s_(j+k)^T] = C P (F^T)^(k {stride}) C^T for k = 0..{lags}, stacked: rows m k .. m (k+1) (numpy: R.reshape({}, {m}, {m}))", lags + 1)),
    ];
    Ok((matrices, meta))
}
