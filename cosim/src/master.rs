//! The closed loop through the FMI API: fixed communication step `h`,
//! time `t_k = k as f64 * h` (as `rotor_core::stepper::SampledLoop`, so the
//! two agree bit for bit), Gauss-Seidel (plant first) or Jacobi ordering.

use std::collections::BTreeMap;

use crate::error::{Error, Result};
use crate::fmu::{FmiError, Fmu, Slave};
use crate::resolve::{Binding, Role};
use crate::scenario::{Case, Ordering};

/// Values moved from one FMU to the other every step.
struct Exchange {
    from: Role,
    from_vrs: Vec<u32>,
    to_vrs: Vec<u32>,
    names: Vec<String>,
    values: Vec<f64>,
}

pub struct Loop<'a> {
    slaves: [Box<dyn Slave + 'a>; 2],
    /// `[plant -> controller, controller -> plant]`.
    exchange: [Exchange; 2],
    /// Recorded value references per role and their column positions.
    rec_vrs: [Vec<u32>; 2],
    rec_pos: [Vec<usize>; 2],
    rec_buf: [Vec<f64>; 2],
    headers: Vec<String>,
    ordering: Ordering,
    pub h: f64,
    pub k: u64,
    abort_above: f64,
}

/// Not finite, or larger in magnitude than the limit.
fn out_of_bounds(v: f64, limit: f64) -> bool {
    v.is_nan() || v.abs() > limit
}

fn fmi(role: Role, t: Option<f64>) -> impl Fn(FmiError) -> Error {
    move |e| match t {
        Some(t) => Error::simulation(format!("{}: at t = {t} s: {e}", role.name())),
        None => Error::bad_input(format!("{}: {e}", role.name())),
    }
}

/// Every parameter's value as the FMU reports it after initialisation.
pub type Parameters = [BTreeMap<String, serde_json::Value>; 2];

impl<'a> Loop<'a> {
    /// Instantiates both FMUs, sets the parameters and initialises them.
    /// Failures here are bad input (the FMU refused the configuration).
    pub fn new(
        case: &Case,
        b: &Binding,
        fmus: [&'a Fmu; 2],
        verbose: bool,
    ) -> Result<(Loop<'a>, Parameters)> {
        let mut slaves = Vec::new();
        for role in Role::BOTH {
            let fmu = fmus[role.index()];
            let mut s = fmu
                .instantiate(
                    role.name(),
                    format!("{}/{}", case.name, role.name()),
                    verbose,
                )
                .map_err(|e| e.context(role.name()))?;
            for (var, value) in &b.params[role.index()] {
                s.set_value(var, *value).map_err(|e| {
                    Error::bad_input(format!(
                        "{}: setting {} = {value:?}: {e}",
                        role.name(),
                        var.name
                    ))
                })?;
            }
            s.enter_initialization(0.0, case.duration_s)
                .map_err(fmi(role, None))?;
            s.exit_initialization().map_err(fmi(role, None))?;
            slaves.push(s);
        }
        let mut params: Parameters = Default::default();
        for role in Role::BOTH {
            for v in fmus[role.index()]
                .md
                .variables
                .iter()
                .filter(|v| v.causality == "parameter" || v.causality == "calculatedParameter")
            {
                let value = slaves[role.index()]
                    .get_value(v)
                    .map(|x| x.to_json())
                    .unwrap_or(serde_json::Value::Null);
                params[role.index()].insert(v.name.clone(), value);
            }
        }
        let exchange = Role::BOTH.map(|from| {
            let list: Vec<_> = b.couplings.iter().filter(|c| c.from.0 == from).collect();
            Exchange {
                from,
                from_vrs: list.iter().map(|c| c.from.1.vr).collect(),
                to_vrs: list.iter().map(|c| c.to.1.vr).collect(),
                names: list
                    .iter()
                    .map(|c| format!("{}.{}", from.name(), c.from.1.name))
                    .collect(),
                values: vec![0.0; list.len()],
            }
        });
        let rec_pos = Role::BOTH.map(|r| {
            b.columns
                .iter()
                .enumerate()
                .filter(|(_, c)| c.role == r)
                .map(|(i, _)| i)
                .collect::<Vec<_>>()
        });
        let rec_vrs = Role::BOTH.map(|r| {
            b.columns
                .iter()
                .filter(|c| c.role == r)
                .map(|c| c.var.vr)
                .collect::<Vec<_>>()
        });
        let rec_buf = Role::BOTH.map(|r| vec![0.0; rec_vrs[r.index()].len()]);
        let [p, c]: [Box<dyn Slave + 'a>; 2] = slaves
            .try_into()
            .map_err(|_| Error::internal("two slaves expected"))?;
        let lp = Loop {
            slaves: [p, c],
            exchange,
            rec_vrs,
            rec_pos,
            rec_buf,
            headers: b.columns.iter().map(|c| c.header.clone()).collect(),
            ordering: case.ordering,
            h: case.step_s,
            k: 0,
            abort_above: case.abort_above,
        };
        Ok((lp, params))
    }

    pub fn time(&self) -> f64 {
        self.k as f64 * self.h
    }

    fn diverged(&self, name: &str, v: f64) -> Error {
        Error::simulation(format!(
            "the loop diverges: {name} = {v:e} at t = {} s (|value| > abort_above = {:e}); check the controller and parameters, or raise abort_above",
            self.time(),
            self.abort_above
        ))
    }

    /// Reads exchange `i` from its source FMU and checks it.
    fn read(&mut self, i: usize, t: f64) -> Result<()> {
        let x = &mut self.exchange[i];
        let from = x.from;
        self.slaves[from.index()]
            .get_real(&x.from_vrs, &mut x.values)
            .map_err(fmi(from, Some(t)))?;
        if let Some(j) = x
            .values
            .iter()
            .position(|&v| out_of_bounds(v, self.abort_above))
        {
            let (name, v) = (x.names[j].clone(), x.values[j]);
            return Err(self.diverged(&name, v));
        }
        Ok(())
    }

    /// Writes exchange `i` into its destination FMU.
    fn write(&mut self, i: usize, t: f64) -> Result<()> {
        let x = &self.exchange[i];
        let to = if x.from == Role::Plant {
            Role::Controller
        } else {
            Role::Plant
        };
        self.slaves[to.index()]
            .set_real(&x.to_vrs, &x.values)
            .map_err(fmi(to, Some(t)))
    }

    fn step_one(&mut self, role: Role, t: f64) -> Result<()> {
        let h = self.h;
        self.slaves[role.index()]
            .do_step(t, h)
            .map_err(fmi(role, Some(t)))
    }

    /// One communication step from `t_k` to `t_{k+1}`.
    pub fn step(&mut self) -> Result<()> {
        let t = self.time();
        let (p2c, c2p) = (0, 1);
        match self.ordering {
            Ordering::GaussSeidel => {
                self.read(c2p, t)?;
                self.write(c2p, t)?;
                self.step_one(Role::Plant, t)?;
                self.read(p2c, t)?;
                self.write(p2c, t)?;
                self.step_one(Role::Controller, t)?;
            }
            Ordering::Jacobi => {
                self.read(c2p, t)?;
                self.read(p2c, t)?;
                self.write(c2p, t)?;
                self.write(p2c, t)?;
                self.step_one(Role::Plant, t)?;
                self.step_one(Role::Controller, t)?;
            }
        }
        self.k += 1;
        Ok(())
    }

    /// The recorded values at the current time into `row` (one per column).
    pub fn sample(&mut self, row: &mut [f64]) -> Result<()> {
        let t = self.time();
        for r in Role::BOTH {
            let i = r.index();
            if self.rec_vrs[i].is_empty() {
                continue;
            }
            self.slaves[i]
                .get_real(&self.rec_vrs[i], &mut self.rec_buf[i])
                .map_err(fmi(r, Some(t)))?;
            for (v, &pos) in self.rec_buf[i].iter().zip(&self.rec_pos[i]) {
                row[pos] = *v;
            }
        }
        if let Some(j) = row.iter().position(|&v| out_of_bounds(v, self.abort_above)) {
            return Err(self.diverged(&self.headers[j].clone(), row[j]));
        }
        Ok(())
    }

    /// `fmi*Terminate` on both (the instances are freed on drop).
    pub fn terminate(&mut self) -> Result<()> {
        let t = self.time();
        for r in Role::BOTH {
            self.slaves[r.index()]
                .terminate()
                .map_err(fmi(r, Some(t)))?;
        }
        Ok(())
    }
}
