//! Cost of one communication step of the RotorAmb plant through the FMI C
//! API against the model core's `PlantStepper` for the same plant, in the
//! same process and the same build (the FMI functions of the rlib, feature
//! `fmu` off: the very code of the FMU's shared library).
//!
//! ```text
//! python3 bench/fmi_overhead.py            # builds and runs this (test profile)
//! cargo run -q --profile test -p fmu-rotor --example fmi_overhead [-- --check]
//! ```
//!
//! Per step, what a master does with the plant and what the core does:
//! - exchange: set the 4 currents, step, read the 4 bearing sensors
//!   (`fmi2SetReal` + `fmi2DoStep` + `fmi2GetReal`, the same in FMI 3)
//!   against `set_currents` + `step` + `sensor_m`;
//! - all outputs: the same, reading all 20 displacement/velocity outputs;
//! - step only: `fmi2DoStep` against `step`.
//!
//! The plant is open-loop unstable: each timed batch starts from the same
//! saved state (restored outside the timing). Batches alternate between the
//! two sides; the fastest of 41 batches of 1000 steps is the estimate (the
//! median is printed too). Target: overhead <= 10 % for the
//! exchange. `--check` exits 1 when it is not met. (The test profile is
//! opt-level 2; `--release` would rebuild target/release/libfmu_rotor.so
//! without the FMI symbols, which `cargo xtask fmu` packages.)

use std::ffi::CString;
use std::hint::black_box;
use std::ptr::{null, null_mut};
use std::time::Instant;

use fmi_export::sys::fmi2::*;
use fmi_export::FmuModel;
use fmu_rotor::{fmi2_exports as f2, fmi3_exports as f3, vr, RotorAmb};
use rotor_core::stepper::PlantStepper;
use rotor_core::{Model, RotorAmbSystem, RotorSpec};

const H: f64 = 1e-4;
const BATCH: usize = 1000;
const SAMPLES: usize = 41;

/// The fastest batch: on a shared machine, interference only ever adds time,
/// so the minimum is the robust estimate of the cost itself.
fn fastest(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::INFINITY, f64::min)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn currents(k: usize) -> [f64; 4] {
    let x = k as f64 * 1e-3;
    [1e-3 * x.sin(), -1e-3 * x.cos(), 2e-4, 0.0]
}

const IN: [u32; 4] = [
    vr::CURRENT,
    vr::CURRENT + 1,
    vr::CURRENT + 2,
    vr::CURRENT + 3,
];
const SENS: [u32; 4] = [
    vr::BEARING,
    vr::BEARING + 1,
    vr::BEARING + 2,
    vr::BEARING + 3,
];

fn all_outputs() -> Vec<u32> {
    (0..16).map(|i| vr::DISC + i).chain(SENS).collect()
}

/// What is timed per step.
#[derive(Clone, Copy, PartialEq)]
enum Work {
    Exchange,
    AllOutputs,
    StepOnly,
}

struct Core {
    plant: PlantStepper,
    start: rotor_core::stepper::PlantState,
}

impl Core {
    fn new() -> Core {
        let sys = RotorAmbSystem::without_loop_check(&RotorSpec::default()).expect("default rotor");
        let mut plant = sys.plant_stepper(Model::Full).expect("plant");
        plant.set_currents(currents(0));
        plant.step(0.0, H).expect("step"); // builds the cached matrices
        let start = plant.state();
        Core { plant, start }
    }

    fn batch(&mut self, work: Work) -> f64 {
        self.plant.set_state(&self.start).unwrap();
        let t0 = Instant::now();
        for k in 0..BATCH {
            let t = (k + 1) as f64 * H;
            if work != Work::StepOnly {
                self.plant.set_currents(currents(k));
            }
            self.plant.step(black_box(t), H).unwrap();
            match work {
                Work::Exchange => {
                    black_box(self.plant.sensor_m());
                }
                Work::AllOutputs => {
                    black_box(self.plant.sensor_m());
                    black_box(self.plant.disc_signals());
                }
                Work::StepOnly => {}
            }
        }
        t0.elapsed().as_nanos() as f64 / BATCH as f64
    }
}

fn callbacks2() -> fmi2CallbackFunctions {
    fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: null_mut(),
    }
}

/// The plant through its FMI 2 or FMI 3 entry points.
struct Fmu {
    v3: bool,
    c: *mut std::ffi::c_void,
    start: *mut std::ffi::c_void,
    outputs: Vec<u32>,
}

impl Fmu {
    fn new(v3: bool) -> Fmu {
        let name = CString::new("bench").unwrap();
        let token = CString::new(fmi_export::instantiation_token::<RotorAmb>()).unwrap();
        let cb = callbacks2();
        unsafe {
            let c = if v3 {
                f3::fmi3InstantiateCoSimulation(
                    name.as_ptr(),
                    token.as_ptr(),
                    null(),
                    false,
                    false,
                    false,
                    false,
                    null(),
                    0,
                    null_mut(),
                    None,
                    None,
                )
            } else {
                f2::fmi2Instantiate(
                    name.as_ptr(),
                    fmi2Type_fmi2CoSimulation,
                    token.as_ptr(),
                    null(),
                    &cb,
                    0,
                    0,
                )
            };
            assert!(!c.is_null());
            let mut f = Fmu {
                v3,
                c,
                start: null_mut(),
                outputs: all_outputs(),
            };
            if v3 {
                assert_eq!(
                    f3::fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0),
                    0
                );
                assert_eq!(f3::fmi3ExitInitializationMode(c), 0);
            } else {
                assert_eq!(f2::fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), 0);
                assert_eq!(f2::fmi2EnterInitializationMode(c), 0);
                assert_eq!(f2::fmi2ExitInitializationMode(c), 0);
            }
            f.set(&IN, &currents(0));
            f.step(0.0);
            f.start = f.save();
            f
        }
    }

    unsafe fn set(&self, vrs: &[u32], v: &[f64]) {
        let s = if self.v3 {
            f3::fmi3SetFloat64(self.c, vrs.as_ptr(), vrs.len(), v.as_ptr(), v.len())
        } else {
            f2::fmi2SetReal(self.c, vrs.as_ptr(), vrs.len(), v.as_ptr())
        };
        debug_assert_eq!(s, 0);
    }

    unsafe fn get(&self, vrs: &[u32], out: &mut [f64]) {
        let s = if self.v3 {
            f3::fmi3GetFloat64(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len())
        } else {
            f2::fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
        };
        debug_assert_eq!(s, 0);
    }

    unsafe fn step(&self, t: f64) {
        let s = if self.v3 {
            let (mut e, mut term, mut early, mut last) = (false, false, false, 0.0);
            f3::fmi3DoStep(self.c, t, H, true, &mut e, &mut term, &mut early, &mut last)
        } else {
            f2::fmi2DoStep(self.c, t, H, 1)
        };
        assert_eq!(s, 0, "doStep at t = {t}");
    }

    unsafe fn save(&self) -> *mut std::ffi::c_void {
        let mut s = null_mut();
        let r = if self.v3 {
            f3::fmi3GetFMUState(self.c, &mut s)
        } else {
            f2::fmi2GetFMUstate(self.c, &mut s)
        };
        assert_eq!(r, 0);
        s
    }

    /// ns per call of SetReal(4 currents) and of GetReal(4 sensors), no step:
    /// the bookkeeping of the shim alone.
    fn calls(&self) -> (f64, f64) {
        let mut y = [0.0; 4];
        let n = 100_000;
        let (mut set, mut get) = (f64::INFINITY, f64::INFINITY);
        for _ in 0..5 {
            let t0 = Instant::now();
            for k in 0..n {
                unsafe { self.set(&IN, black_box(&currents(k))) };
            }
            set = set.min(t0.elapsed().as_nanos() as f64 / n as f64);
            let t0 = Instant::now();
            for _ in 0..n {
                unsafe { self.get(&SENS, &mut y) };
                black_box(&y);
            }
            get = get.min(t0.elapsed().as_nanos() as f64 / n as f64);
        }
        (set, get)
    }

    fn batch(&mut self, work: Work) -> f64 {
        let mut y = [0.0; 4];
        let mut all = vec![0.0; self.outputs.len()];
        unsafe {
            let r = if self.v3 {
                f3::fmi3SetFMUState(self.c, self.start)
            } else {
                f2::fmi2SetFMUstate(self.c, self.start)
            };
            assert_eq!(r, 0);
            let t0 = Instant::now();
            for k in 0..BATCH {
                let t = (k + 1) as f64 * H;
                if work != Work::StepOnly {
                    self.set(&IN, &currents(k));
                }
                self.step(black_box(t));
                match work {
                    Work::Exchange => {
                        self.get(&SENS, &mut y);
                        black_box(&y);
                    }
                    Work::AllOutputs => {
                        self.get(&self.outputs, &mut all);
                        black_box(&all);
                    }
                    Work::StepOnly => {}
                }
            }
            t0.elapsed().as_nanos() as f64 / BATCH as f64
        }
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe {
            if self.v3 {
                f3::fmi3FreeFMUState(self.c, &mut self.start);
                f3::fmi3FreeInstance(self.c);
            } else {
                f2::fmi2FreeFMUstate(self.c, &mut self.start);
                f2::fmi2FreeInstance(self.c);
            }
        }
    }
}

fn main() {
    let check = std::env::args().any(|a| a == "--check");
    assert_eq!(RotorAmb::MODEL_NAME, "RotorAmb");
    let mut core = Core::new();
    let mut fmus = [Fmu::new(false), Fmu::new(true)];
    println!(
        "RotorAmb, default rotor (48 states + noise), h = {H} s, fastest of {SAMPLES} batches of {BATCH} steps"
    );
    println!(
        "{:<36} {:>9} {:>9} {:>7} {:>14}",
        "per step", "core_ns", "fmi_ns", "ratio", "median ratio"
    );
    let mut worst_exchange: f64 = 0.0;
    for (work, label) in [
        (Work::Exchange, "exchange (set 4, step, get 4)"),
        (Work::AllOutputs, "all outputs (set 4, step, get 20)"),
        (Work::StepOnly, "doStep only"),
    ] {
        for fmu in fmus.iter_mut() {
            // Warm-up, then alternate the two sides batch by batch.
            core.batch(work);
            fmu.batch(work);
            let (mut a, mut b) = (Vec::new(), Vec::new());
            for _ in 0..SAMPLES {
                a.push(core.batch(work));
                b.push(fmu.batch(work));
            }
            let (ca, fb) = (fastest(&a), fastest(&b));
            let ratio = fb / ca;
            let median_ratio = median(b) / median(a);
            let v = if fmu.v3 { "FMI 3" } else { "FMI 2" };
            println!(
                "{:<36} {ca:>9.1} {fb:>9.1} {ratio:>7.3} {median_ratio:>14.3}",
                format!("{v} {label}")
            );
            if work == Work::Exchange {
                worst_exchange = worst_exchange.max(ratio);
            }
        }
    }
    for fmu in &fmus {
        let (set, get) = fmu.calls();
        let v = if fmu.v3 { "FMI 3" } else { "FMI 2" };
        println!("{v} shim alone: SetFloat64/SetReal of 4 values {set:.1} ns, Get of 4 values {get:.1} ns per call");
    }
    let met = worst_exchange <= 1.10;
    println!(
        "overhead of the C API for the exchange: {:+.1} % (target <= 10 %) -> {}",
        (worst_exchange - 1.0) * 100.0,
        if met { "met" } else { "NOT met" }
    );
    if check && !met {
        std::process::exit(1);
    }
}
