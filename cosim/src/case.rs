//! Running one case end to end: sidecar (incomplete) first, then the loop
//! streaming rows to the writers, then the sidecar again, complete, last.

use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

use serde_json::{json, Value};

use crate::error::{Error, Result};
use crate::fmu::Fmu;
use crate::master::Loop;
use crate::output::{sidecar, Recorder};
use crate::resolve::{Binding, Role};
use crate::scenario::Case;

/// Steps between progress reports (keeps the shared bar off the hot path).
const REPORT_EVERY: u64 = 500;

#[derive(Debug, Clone)]
pub struct Done {
    pub steps: u64,
    pub rows: u64,
    /// Wall time of the stepping loop alone [s].
    pub loop_s: f64,
    pub total_s: f64,
}

fn metadata(side: &Value) -> BTreeMap<String, String> {
    let mut m = BTreeMap::new();
    for key in [
        "name",
        "scenario",
        "scenario_fingerprint",
        "seed",
        "fmus",
        "fault",
        "faults",
        "tool",
        "parameters",
    ] {
        let v = side.get(key).cloned().unwrap_or(Value::Null);
        m.insert(
            key.to_string(),
            if let Value::String(s) = v {
                s
            } else {
                v.to_string()
            },
        );
    }
    m
}

pub fn run(
    case: &Case,
    b: &Binding,
    fmus: [&Fmu; 2],
    dir: &Path,
    verbose: bool,
    progress: &dyn Fn(u64),
) -> Result<Done> {
    let start = Instant::now();
    let headers: Vec<String> = b.columns.iter().map(|c| c.header.clone()).collect();
    let mut side = sidecar::describe(case, fmus, &headers, None);
    sidecar::write(dir, &case.name, &side)?;
    let mut loop_s = 0.0;
    let result = (|| -> Result<(u64, u64)> {
        let (mut lp, params) = Loop::new(case, b, fmus, verbose)?;
        side = sidecar::describe(case, fmus, &headers, Some(&params));
        sidecar::write(dir, &case.name, &side)?;
        let models = [
            fmus[Role::Plant.index()].md.model_name.as_str(),
            fmus[Role::Controller.index()].md.model_name.as_str(),
        ];
        let mut rec = Recorder::create(dir, case, &b.columns, models, metadata(&side))?;
        let mut row = vec![0.0; b.columns.len()];
        lp.sample(&mut row)?;
        rec.row(0.0, &row)?;
        let (n, decimation) = (case.steps(), case.decimation);
        let t0 = Instant::now();
        let mut pending = 0;
        for k in 1..=n {
            lp.step()?;
            if k % decimation == 0 {
                lp.sample(&mut row)?;
                rec.row(lp.time(), &row)?;
            }
            pending += 1;
            if pending == REPORT_EVERY {
                progress(pending);
                pending = 0;
                if let Some(signal) = crate::interrupt::received() {
                    return Err(Error::interrupted(format!(
                        "interrupted by {signal} at t = {} s",
                        lp.time()
                    )));
                }
            }
        }
        progress(pending);
        loop_s = t0.elapsed().as_secs_f64();
        lp.terminate()?;
        let rows = rec.rows;
        rec.finish()?;
        Ok((n, rows))
    })();
    let total_s = start.elapsed().as_secs_f64();
    let obj = side.as_object_mut().expect("sidecar is an object");
    obj.insert("wall_time_s".into(), json!(total_s));
    match result {
        Ok((steps, rows)) => {
            obj.insert("steps".into(), json!(steps));
            obj.insert("rows".into(), json!(rows));
            obj.insert("loop_wall_time_s".into(), json!(loop_s));
            obj.insert("error".into(), Value::Null);
            // Written last: only now are the outputs complete.
            obj.insert("complete".into(), json!(true));
            sidecar::write(dir, &case.name, &side)?;
            Ok(Done {
                steps,
                rows,
                loop_s,
                total_s,
            })
        }
        Err(e) => {
            obj.insert("error".into(), json!(e.message));
            sidecar::write(dir, &case.name, &side)?;
            Err(e)
        }
    }
}
