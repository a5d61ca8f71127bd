//! Tests of the controller and of the FMI shims, called through the same C
//! entry points the shared library exports (`fmi2_exports`, `fmi3_exports`).

use std::ffi::{c_char, c_void, CStr, CString};
use std::ptr::{null, null_mut};
use std::sync::Mutex;

use fmi_export::sys::fmi2::*;
use fmi_export::sys::fmi3::*;
use fmi_export::{FmiVersion, FmuModel};

use super::fmi2_exports as f2;
use super::fmi3_exports as f3;
use super::{default_transfer_function, vr, AmbController};
use rotor_core::RotorSpec;

const OK2: fmi2Status = fmi2Status_fmi2OK;
const ERR2: fmi2Status = fmi2Status_fmi2Error;
const OK3: fmi3Status = fmi3Status_fmi3OK;
const ERR3: fmi3Status = fmi3Status_fmi3Error;

fn token() -> CString {
    CString::new(fmi_export::instantiation_token::<AmbController>()).unwrap()
}

fn callbacks() -> fmi2CallbackFunctions {
    // The FMI 2 logger is C-variadic, which stable Rust cannot define: the
    // Rust tests run without one (the Python tests use a real host logger).
    fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: null_mut(),
    }
}

// ------------------------------------------------------------------ FMI 2

struct Fmu2(fmi2Component);

impl Fmu2 {
    fn new() -> Fmu2 {
        let cb = callbacks();
        let name = CString::new("ctrl").unwrap();
        let c = unsafe {
            f2::fmi2Instantiate(
                name.as_ptr(),
                fmi2Type_fmi2CoSimulation,
                token().as_ptr(),
                null(),
                &cb,
                0,
                0,
            )
        };
        assert!(!c.is_null());
        Fmu2(c)
    }
    fn init(&self) {
        unsafe {
            assert_eq!(f2::fmi2SetupExperiment(self.0, 0, 0.0, 0.0, 0, 0.0), OK2);
            assert_eq!(f2::fmi2EnterInitializationMode(self.0), OK2);
            assert_eq!(f2::fmi2ExitInitializationMode(self.0), OK2);
        }
    }
    fn set(&self, r: u32, v: f64) -> fmi2Status {
        unsafe { f2::fmi2SetReal(self.0, &r, 1, &v) }
    }
    fn get(&self, r: u32) -> f64 {
        let mut v = f64::NAN;
        assert_eq!(unsafe { f2::fmi2GetReal(self.0, &r, 1, &mut v) }, OK2);
        v
    }
    fn outputs(&self) -> Vec<f64> {
        let vrs: Vec<u32> = (0..4)
            .map(|i| vr::CURRENT + i)
            .chain((0..24).map(|i| vr::STATE + i))
            .collect();
        let mut v = vec![0.0; vrs.len()];
        assert_eq!(
            unsafe { f2::fmi2GetReal(self.0, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()) },
            OK2
        );
        v
    }
    fn step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { f2::fmi2DoStep(self.0, t, h, 0) }
    }
}

impl Drop for Fmu2 {
    fn drop(&mut self) {
        unsafe { f2::fmi2FreeInstance(self.0) };
    }
}

fn input(t: f64) -> [f64; 4] {
    let s = (2.0 * std::f64::consts::PI * 80.0 * t).sin();
    [1e-5 * s, -2e-5 * s, 3e-6, 1e-6 * (t * 1000.0).cos()]
}

fn set_inputs2(f: &Fmu2, t: f64) {
    let u = input(t);
    let vrs: Vec<u32> = (0..4).map(|i| vr::INPUT + i).collect();
    assert_eq!(
        unsafe { f2::fmi2SetReal(f.0, vrs.as_ptr(), 4, u.as_ptr()) },
        OK2
    );
}

#[test]
fn version_and_platform() {
    unsafe {
        assert_eq!(
            CStr::from_ptr(f2::fmi2GetVersion()).to_str().unwrap(),
            "2.0"
        );
        assert_eq!(
            CStr::from_ptr(f2::fmi2GetTypesPlatform()).to_str().unwrap(),
            "default"
        );
        assert_eq!(
            CStr::from_ptr(f3::fmi3GetVersion()).to_str().unwrap(),
            "3.0"
        );
    }
}

#[test]
fn fmi2_instantiate_refuses_bad_arguments() {
    let cb = callbacks();
    let name = CString::new("x").unwrap();
    let bad = CString::new("{00000000-0000-0000-0000-000000000000}").unwrap();
    unsafe {
        assert!(f2::fmi2Instantiate(
            name.as_ptr(),
            fmi2Type_fmi2CoSimulation,
            bad.as_ptr(),
            null(),
            &cb,
            0,
            0
        )
        .is_null());
        assert!(f2::fmi2Instantiate(
            name.as_ptr(),
            fmi2Type_fmi2ModelExchange,
            token().as_ptr(),
            null(),
            &cb,
            0,
            0
        )
        .is_null());
        assert!(f2::fmi2Instantiate(
            name.as_ptr(),
            fmi2Type_fmi2CoSimulation,
            token().as_ptr(),
            null(),
            null(),
            0,
            0
        )
        .is_null());
        assert!(f2::fmi2Instantiate(
            null(),
            fmi2Type_fmi2CoSimulation,
            token().as_ptr(),
            null(),
            &cb,
            0,
            0
        )
        .is_null());
        assert!(f2::fmi2Instantiate(
            name.as_ptr(),
            fmi2Type_fmi2CoSimulation,
            null(),
            null(),
            &cb,
            0,
            0
        )
        .is_null());
        // Freeing NULL is harmless.
        f2::fmi2FreeInstance(null_mut());
    }
}

#[test]
fn start_values_come_from_the_table() {
    let f = Fmu2::new();
    unsafe { assert_eq!(f2::fmi2EnterInitializationMode(f.0), OK2) };
    for v in AmbController::variables() {
        if let Some(fmi_export::Value::F64(s)) = v.start {
            assert_eq!(f.get(v.vr).to_bits(), s.to_bits(), "{}", v.name);
        }
    }
    assert_eq!(f.get(vr::KS), RotorSpec::default().amb.sensor_gain_v_m);
    assert_eq!(f.get(vr::A0), default_transfer_function().denominator[0]);
    assert_eq!(f.get(vr::CURRENT), 0.0);
}

#[test]
fn constant_input_settles_at_the_dc_gain() {
    // i = kp * G(0) * ks * y with G(0) = c0 / a0.
    let f = Fmu2::new();
    f.init();
    let y = [1e-5, -3e-5, 2e-6, 0.0];
    let vrs: Vec<u32> = (0..4).map(|i| vr::INPUT + i).collect();
    assert_eq!(
        unsafe { f2::fmi2SetReal(f.0, vrs.as_ptr(), 4, y.as_ptr()) },
        OK2
    );
    let mut t = 0.0;
    // Variable communication steps.
    // The default design has a leaky integrator (pole near -0.5 rad/s): run
    // 100 s, with large steps where nothing fast is left.
    for (n, h) in [(100, 1e-5), (50, 3.3e-4), (10, 2e-3), (5, 1e-2), (200, 0.5)] {
        for _ in 0..n {
            assert_eq!(f.step(t, h), OK2);
            t += h;
        }
    }
    assert!(t > 100.0);
    let tf = default_transfer_function();
    let amb = RotorSpec::default().amb;
    let g0 = tf.numerator[0] / tf.denominator[0];
    for (i, y) in y.iter().enumerate() {
        let want = amb.amplifier_gain_a_v * g0 * amb.sensor_gain_v_m * y;
        let got = f.get(vr::CURRENT + i as u32);
        assert!(
            (got - want).abs() <= 1e-9 * want.abs().max(1e-12),
            "axis {i}: {got} vs {want}"
        );
    }
    let mut last = 0.0;
    assert_eq!(
        unsafe { f2::fmi2GetRealStatus(f.0, fmi2StatusKind_fmi2LastSuccessfulTime, &mut last) },
        OK2
    );
    assert_eq!(last, t);
}

#[test]
fn one_long_step_equals_many_short_ones() {
    // Exact discretization: with a constant input the result does not depend
    // on how the interval is cut.
    let a = Fmu2::new();
    let b = Fmu2::new();
    a.init();
    b.init();
    for f in [&a, &b] {
        assert_eq!(f.set(vr::INPUT, 2e-5), OK2);
        assert_eq!(f.set(vr::INPUT + 2, -1e-5), OK2);
    }
    assert_eq!(a.step(0.0, 1e-3), OK2);
    let mut t = 0.0;
    for _ in 0..8 {
        assert_eq!(b.step(t, 1.25e-4), OK2);
        t += 1.25e-4;
    }
    let (oa, ob) = (a.outputs(), b.outputs());
    for i in 0..4 {
        assert!(
            (oa[i] - ob[i]).abs() <= 1e-11 * oa[i].abs().max(1e-15),
            "current {i}: {} vs {}",
            oa[i],
            ob[i]
        );
    }
}

#[test]
fn no_direct_feedthrough() {
    let f = Fmu2::new();
    f.init();
    let before = f.outputs();
    assert_eq!(f.set(vr::INPUT, 1e-3), OK2);
    assert_eq!(f.outputs(), before, "outputs change only in doStep");
}

fn run(f: &Fmu2, t0: f64, n: usize, h: f64) -> Vec<u64> {
    let mut bits = Vec::new();
    let mut t = t0;
    for _ in 0..n {
        set_inputs2(f, t);
        assert_eq!(f.step(t, h), OK2);
        t += h;
        bits.extend(f.outputs().iter().map(|x| x.to_bits()));
    }
    bits
}

#[test]
fn fmi2_state_restore_is_bit_identical() {
    let f = Fmu2::new();
    f.init();
    let h = 1e-4;
    run(&f, 0.0, 37, h);
    let t1 = 37.0 * h;
    let mut s: fmi2FMUstate = null_mut();
    unsafe { assert_eq!(f2::fmi2GetFMUstate(f.0, &mut s), OK2) };
    assert!(!s.is_null());
    let first = run(&f, t1, 25, h);
    unsafe { assert_eq!(f2::fmi2SetFMUstate(f.0, s), OK2) };
    let second = run(&f, t1, 25, h);
    assert_eq!(first, second);

    // Serialized into another instance.
    let mut size = 0usize;
    let mut bytes;
    unsafe {
        assert_eq!(f2::fmi2SerializedFMUstateSize(f.0, s, &mut size), OK2);
        bytes = vec![0 as fmi2Byte; size];
        assert_eq!(
            f2::fmi2SerializeFMUstate(f.0, s, bytes.as_mut_ptr(), size),
            OK2
        );
        // Too small a buffer is refused.
        assert_eq!(
            f2::fmi2SerializeFMUstate(f.0, s, bytes.as_mut_ptr(), size - 1),
            ERR2
        );
    }
    let g = Fmu2::new();
    g.init();
    let mut s2: fmi2FMUstate = null_mut();
    unsafe {
        assert_eq!(
            f2::fmi2DeSerializeFMUstate(g.0, bytes.as_ptr(), size, &mut s2),
            OK2
        );
        assert_eq!(f2::fmi2SetFMUstate(g.0, s2), OK2);
    }
    let third = run(&g, t1, 25, h);
    assert_eq!(first, third);

    // Overwriting an existing state, then freeing both.
    unsafe {
        assert_eq!(f2::fmi2GetFMUstate(f.0, &mut s), OK2);
        assert_eq!(f2::fmi2FreeFMUstate(f.0, &mut s), OK2);
        assert!(s.is_null());
        assert_eq!(f2::fmi2FreeFMUstate(g.0, &mut s2), OK2);
        // Corrupted bytes are refused.
        bytes[3] ^= 0x55;
        let mut s3: fmi2FMUstate = null_mut();
        assert_eq!(
            f2::fmi2DeSerializeFMUstate(g.0, bytes.as_ptr(), size, &mut s3),
            ERR2
        );
        assert_eq!(
            f2::fmi2DeSerializeFMUstate(g.0, bytes.as_ptr(), 10, &mut s3),
            ERR2
        );
        assert!(s3.is_null());
    }
}

#[test]
fn fmi2_wrong_state_calls_are_errors() {
    let f = Fmu2::new();
    let mut v = 0.0;
    unsafe {
        // Before initialization: no step, no get, no exit.
        assert_eq!(f.step(0.0, 1e-3), ERR2);
        assert_eq!(f2::fmi2GetReal(f.0, &vr::CURRENT, 1, &mut v), ERR2);
        assert_eq!(f2::fmi2ExitInitializationMode(f.0), ERR2);
        assert_eq!(f2::fmi2Terminate(f.0), ERR2);
        // The instance stays usable after a refused call.
        assert_eq!(f2::fmi2SetupExperiment(f.0, 0, 0.0, 0.0, 0, 0.0), OK2);
        assert_eq!(f2::fmi2EnterInitializationMode(f.0), OK2);
        assert_eq!(f2::fmi2EnterInitializationMode(f.0), ERR2);
        assert_eq!(f2::fmi2SetupExperiment(f.0, 0, 0.0, 0.0, 0, 0.0), ERR2);
        assert_eq!(f.step(0.0, 1e-3), ERR2);
        assert_eq!(f2::fmi2ExitInitializationMode(f.0), OK2);
        // Fixed parameters after initialization, outputs never.
        assert_eq!(f.set(vr::KS, 1.0), ERR2);
        assert_eq!(f.set(vr::CURRENT, 1.0), ERR2);
        assert_eq!(f.set(vr::TIME, 1.0), ERR2);
        assert_eq!(f.get(vr::KS), RotorSpec::default().amb.sensor_gain_v_m);
        // Inputs are fine; time must match; steps must be positive.
        assert_eq!(f.set(vr::INPUT, 1e-6), OK2);
        assert_eq!(f.step(0.5, 1e-3), ERR2);
        assert_eq!(f.step(0.0, 0.0), ERR2);
        assert_eq!(f.step(0.0, -1e-3), ERR2);
        assert_eq!(f.step(0.0, f64::NAN), ERR2);
        assert_eq!(f.step(0.0, 1e-3), OK2);
        assert_eq!(f.get(vr::TIME), 1e-3);
        assert_eq!(f2::fmi2Terminate(f.0), OK2);
        assert_eq!(f.step(1e-3, 1e-3), ERR2);
        assert_eq!(f.set(vr::INPUT, 1e-6), ERR2);
        // Reset goes back to Instantiated with the start values.
        assert_eq!(f2::fmi2Reset(f.0), OK2);
        assert_eq!(f.set(vr::KS, 1.0), OK2);
        assert_eq!(f2::fmi2EnterInitializationMode(f.0), OK2);
        assert_eq!(f.get(vr::STATE), 0.0);
        assert_eq!(f.get(vr::TIME), 0.0);
    }
}

#[test]
fn fmi2_null_pointers_and_bad_references_are_errors() {
    let f = Fmu2::new();
    f.init();
    let mut v = [0.0f64; 2];
    let mut i = [0i32; 1];
    let vrs = [vr::CURRENT, 9999];
    unsafe {
        assert_eq!(
            f2::fmi2GetReal(null_mut(), vrs.as_ptr(), 1, v.as_mut_ptr()),
            ERR2
        );
        assert_eq!(f2::fmi2GetReal(f.0, null(), 1, v.as_mut_ptr()), ERR2);
        assert_eq!(f2::fmi2GetReal(f.0, vrs.as_ptr(), 1, null_mut()), ERR2);
        assert_eq!(f2::fmi2SetReal(f.0, null(), 1, v.as_ptr()), ERR2);
        assert_eq!(
            f2::fmi2GetReal(f.0, null(), 0, null_mut()),
            OK2,
            "empty request"
        );
        assert_eq!(
            f2::fmi2GetReal(f.0, vrs.as_ptr(), 2, v.as_mut_ptr()),
            ERR2,
            "unknown vr"
        );
        assert_eq!(
            f2::fmi2GetInteger(f.0, vrs.as_ptr(), 1, i.as_mut_ptr()),
            ERR2,
            "wrong type"
        );
        assert_eq!(f2::fmi2GetFMUstate(f.0, null_mut()), ERR2);
        assert_eq!(f2::fmi2SetFMUstate(f.0, null_mut()), ERR2);
        assert_eq!(
            f2::fmi2SetFMUstate(f.0, f.0),
            ERR2,
            "an instance is not a state"
        );
        assert_eq!(
            f2::fmi2SerializedFMUstateSize(f.0, null_mut(), null_mut()),
            ERR2
        );
        assert_eq!(f2::fmi2SetDebugLogging(f.0, 1, 1, null()), ERR2);
        let cat = CString::new("logNoSuchThing").unwrap();
        let cats = [cat.as_ptr()];
        assert_eq!(f2::fmi2SetDebugLogging(f.0, 1, 1, cats.as_ptr()), ERR2);
        let cat = CString::new("logEvents").unwrap();
        let cats = [cat.as_ptr()];
        assert_eq!(f2::fmi2SetDebugLogging(f.0, 1, 1, cats.as_ptr()), OK2);
        // Out of range and non-finite inputs.
        assert_eq!(f.set(vr::INPUT, f64::NAN), ERR2);
        assert_eq!(f.set(vr::INPUT, f64::INFINITY), ERR2);
        // Model Exchange and unsupported functions.
        assert_eq!(f2::fmi2SetTime(f.0, 0.0), ERR2);
        assert_eq!(f2::fmi2EnterEventMode(f.0), ERR2);
        assert_eq!(f2::fmi2GetDerivatives(f.0, v.as_mut_ptr(), 1), ERR2);
        assert_eq!(f2::fmi2CancelStep(f.0), ERR2);
        assert_eq!(
            f2::fmi2GetDirectionalDerivative(f.0, null(), 0, null(), 0, null(), null_mut()),
            ERR2
        );
        // An FMI 3 function refuses an FMI 2 instance.
        assert_eq!(f3::fmi3Reset(f.0), ERR3);
    }
}

fn set_i32_2(f: &Fmu2, r: u32, v: i32) -> fmi2Status {
    unsafe { f2::fmi2SetInteger(f.0, &r, 1, &v) }
}

/// The generator on z1: a multisine of 0.05 A peak, 10-800 Hz, period 0.1 s.
fn excited2() -> Fmu2 {
    let f = Fmu2::new();
    assert_eq!(set_i32_2(&f, vr::EXC_KIND, 1), OK2);
    assert_eq!(set_i32_2(&f, vr::EXC_AXIS, 2), OK2);
    assert_eq!(set_i32_2(&f, vr::EXC_LINES, 40), OK2);
    assert_eq!(f.set(vr::EXC_AMPLITUDE, 0.05), OK2);
    assert_eq!(f.set(vr::EXC_F_MIN, 10.0), OK2);
    assert_eq!(f.set(vr::EXC_F_MAX, 800.0), OK2);
    assert_eq!(f.set(vr::EXC_PERIOD, 0.1), OK2);
    f
}

/// [`excited2`]'s generator settings, on `axes` (0: z1 alone).
fn excited2_spec(axes: u8) -> rotor_core::excitation::ExcitationSpec {
    rotor_core::excitation::ExcitationSpec {
        kind: rotor_core::excitation::ExcitationKind::Multisine,
        axis: 2,
        axes,
        amplitude_a: 0.05,
        f_min_hz: 10.0,
        f_max_hz: 800.0,
        period_s: 0.1,
        lines: 40,
        seed: 1,
    }
}

#[test]
fn generator_adds_its_signal_to_the_current_of_its_axis() {
    let f = excited2();
    f.init();
    let quiet = Fmu2::new();
    quiet.init();
    let g = excited2_spec(0).generator(0.307).unwrap();
    let h = 1e-4;
    let mut t = 0.0;
    let mut peak = 0.0f64;
    for k in 0..1500 {
        for m in [&f, &quiet] {
            set_inputs2(m, t);
            assert_eq!(m.step(t, h), OK2);
        }
        t += h;
        // The FMU's clock is t_k + h, as the master's.
        let injected = f.get(vr::INJECTED + 2);
        assert_eq!(injected.to_bits(), g.value_a(t).to_bits(), "step {k}");
        for axis in [0, 1, 3] {
            assert_eq!(f.get(vr::INJECTED + axis), 0.0);
        }
        // The controller does not see its own injection (open loop here):
        // the currents are the undisturbed ones plus the test signal.
        let (a, b) = (f.outputs(), quiet.outputs());
        assert_eq!(a[4..], b[4..], "states");
        assert_eq!(a[2], b[2] + injected);
        assert_eq!([a[0], a[1], a[3]], [b[0], b[1], b[3]]);
        peak = peak.max(injected.abs());
    }
    assert!(peak > 0.045 && peak <= 0.0505, "{peak}");
}

#[test]
fn generator_on_several_axes_plays_each_axis_its_own_lines() {
    // y1 and z4 at once.
    let f = excited2();
    assert_eq!(set_i32_2(&f, vr::EXC_AXES, 0b1001), OK2);
    f.init();
    let g = excited2_spec(0b1001).generator(0.307).unwrap();
    let h = 1e-4;
    let mut t = 0.0;
    let mut peak = [0.0f64; 4];
    for k in 0..1000 {
        set_inputs2(&f, t);
        assert_eq!(f.step(t, h), OK2);
        t += h;
        for axis in 0..4u32 {
            let v = f.get(vr::INJECTED + axis);
            assert_eq!(
                v.to_bits(),
                g.on_axis_a(axis as usize, t).to_bits(),
                "step {k}"
            );
            peak[axis as usize] = peak[axis as usize].max(v.abs());
        }
    }
    // Each excited axis reaches its own peak; excitation_axis (z1) is not one.
    assert!(peak[0] > 0.045 && peak[0] <= 0.0505, "{peak:?}");
    assert!(peak[3] > 0.045 && peak[3] <= 0.0505, "{peak:?}");
    assert_eq!([peak[1], peak[2]], [0.0, 0.0]);
    // A mask beyond the four axes is refused at the set; a PRBS on two axes
    // at initialization.
    let k = Fmu2::new();
    assert_eq!(set_i32_2(&k, vr::EXC_AXES, 16), ERR2);
    let p = excited2();
    assert_eq!(set_i32_2(&p, vr::EXC_KIND, 3), OK2);
    assert_eq!(set_i32_2(&p, vr::EXC_AXES, 3), OK2);
    unsafe {
        assert_eq!(f2::fmi2EnterInitializationMode(p.0), OK2);
        assert_eq!(f2::fmi2ExitInitializationMode(p.0), ERR2);
    }
}

#[test]
fn external_excitation_passes_straight_to_the_current() {
    let f = Fmu2::new();
    f.init();
    let before = f.get(vr::CURRENT + 1);
    assert_eq!(f.set(vr::EXCITATION + 1, 0.01), OK2);
    assert_eq!(f.get(vr::INJECTED + 1), 0.01);
    assert_eq!(f.get(vr::CURRENT + 1), before + 0.01, "direct feedthrough");
    assert_eq!(f.get(vr::CURRENT), 0.0);
}

#[test]
fn generator_state_restores_bit_identically() {
    let f = excited2();
    assert_eq!(set_i32_2(&f, vr::EXC_AXES, 0b0110), OK2);
    f.init();
    let h = 1e-4;
    let injected = |f: &Fmu2, t0: f64, n: usize| {
        let mut out = run(f, t0, n, h);
        out.push(f.get(vr::INJECTED + 2).to_bits());
        out
    };
    injected(&f, 0.0, 333);
    let t1 = 333.0 * h;
    let mut s: fmi2FMUstate = null_mut();
    unsafe { assert_eq!(f2::fmi2GetFMUstate(f.0, &mut s), OK2) };
    let first = injected(&f, t1, 50);
    // Another instance with the generator off takes the whole state.
    let g = Fmu2::new();
    g.init();
    let mut size = 0usize;
    unsafe {
        assert_eq!(f2::fmi2SerializedFMUstateSize(f.0, s, &mut size), OK2);
        let mut bytes = vec![0 as fmi2Byte; size];
        assert_eq!(
            f2::fmi2SerializeFMUstate(f.0, s, bytes.as_mut_ptr(), size),
            OK2
        );
        let mut s2: fmi2FMUstate = null_mut();
        assert_eq!(
            f2::fmi2DeSerializeFMUstate(g.0, bytes.as_ptr(), size, &mut s2),
            OK2
        );
        assert_eq!(f2::fmi2SetFMUstate(g.0, s2), OK2);
        assert_eq!(f2::fmi2FreeFMUstate(g.0, &mut s2), OK2);
        assert_eq!(f2::fmi2FreeFMUstate(f.0, &mut s), OK2);
    }
    assert_eq!(injected(&g, t1, 50), first);
    assert_ne!(first.last(), Some(&0.0f64.to_bits()));
}

#[test]
fn a_saturating_test_signal_is_refused() {
    let f = excited2();
    assert_eq!(f.set(vr::EXC_AMPLITUDE, 0.4), OK2);
    unsafe {
        assert_eq!(f2::fmi2EnterInitializationMode(f.0), OK2);
        assert_eq!(f2::fmi2ExitInitializationMode(f.0), ERR2);
    }
    // Under a raised limit it runs.
    let g = excited2();
    assert_eq!(g.set(vr::EXC_AMPLITUDE, 0.4), OK2);
    assert_eq!(g.set(vr::CURRENT_LIMIT, 0.5), OK2);
    g.init();
    assert_eq!(g.step(0.0, 1e-4), OK2);
    // A kind or axis out of range is refused at the set (the table's max).
    let k = Fmu2::new();
    assert_eq!(set_i32_2(&k, vr::EXC_KIND, 4), ERR2);
    assert_eq!(set_i32_2(&k, vr::EXC_AXIS, 4), ERR2);
    assert_eq!(set_i32_2(&k, vr::EXC_AXIS, 3), OK2);
}

#[test]
fn invalid_parameter_fails_initialization() {
    let f = Fmu2::new();
    assert_eq!(f.set(vr::KS, 0.0), OK2);
    unsafe {
        assert_eq!(f2::fmi2EnterInitializationMode(f.0), OK2);
        assert_eq!(f2::fmi2ExitInitializationMode(f.0), ERR2);
        assert_eq!(f.step(0.0, 1e-3), ERR2, "Error state");
        assert_eq!(f2::fmi2Reset(f.0), OK2);
    }
    f.init();
    assert_eq!(f.step(0.0, 1e-3), OK2);
}

#[test]
fn instances_are_independent() {
    let a = Fmu2::new();
    let b = Fmu2::new();
    a.init();
    b.init();
    assert_eq!(a.set(vr::INPUT, 1e-5), OK2);
    assert_eq!(a.step(0.0, 1e-3), OK2);
    assert_eq!(b.step(0.0, 1e-3), OK2);
    assert_ne!(a.get(vr::CURRENT), 0.0);
    assert_eq!(b.get(vr::CURRENT), 0.0);
}

// ------------------------------------------------------------------ FMI 3

static LOG: Mutex<Vec<(usize, String, String)>> = Mutex::new(Vec::new());

unsafe extern "C" fn log3(
    env: *mut c_void,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
) {
    let cat = CStr::from_ptr(category).to_string_lossy().into_owned();
    let msg = CStr::from_ptr(message).to_string_lossy().into_owned();
    LOG.lock()
        .unwrap()
        .push((env as usize, format!("{status}:{cat}"), msg));
}

fn logs_of(env: usize) -> Vec<(String, String)> {
    LOG.lock()
        .unwrap()
        .iter()
        .filter(|(e, _, _)| *e == env)
        .map(|(_, c, m)| (c.clone(), m.clone()))
        .collect()
}

struct Fmu3(fmi3Instance);

impl Fmu3 {
    fn new(env: usize, logging_on: bool) -> Fmu3 {
        let name = CString::new("ctrl3").unwrap();
        let c = unsafe {
            f3::fmi3InstantiateCoSimulation(
                name.as_ptr(),
                token().as_ptr(),
                null(),
                false,
                logging_on,
                false,
                false,
                null(),
                0,
                env as *mut c_void,
                Some(log3),
                None,
            )
        };
        assert!(!c.is_null());
        Fmu3(c)
    }
    fn init(&self) {
        unsafe {
            assert_eq!(
                f3::fmi3EnterInitializationMode(self.0, false, 0.0, 0.0, false, 0.0),
                OK3
            );
            assert_eq!(f3::fmi3ExitInitializationMode(self.0), OK3);
        }
    }
    fn step(&self, t: f64, h: f64) -> (fmi3Status, f64) {
        let (mut ev, mut term, mut early, mut last) = (true, true, true, f64::NAN);
        let s = unsafe {
            f3::fmi3DoStep(
                self.0, t, h, false, &mut ev, &mut term, &mut early, &mut last,
            )
        };
        if s == OK3 {
            assert!(!ev && !term && !early);
        }
        (s, last)
    }
    fn outputs(&self) -> Vec<f64> {
        let vrs: Vec<u32> = (0..4)
            .map(|i| vr::CURRENT + i)
            .chain((0..24).map(|i| vr::STATE + i))
            .collect();
        let mut v = vec![0.0; vrs.len()];
        assert_eq!(
            unsafe { f3::fmi3GetFloat64(self.0, vrs.as_ptr(), vrs.len(), v.as_mut_ptr(), v.len()) },
            OK3
        );
        v
    }
    fn set_inputs(&self, t: f64) {
        let u = input(t);
        let vrs: Vec<u32> = (0..4).map(|i| vr::INPUT + i).collect();
        assert_eq!(
            unsafe { f3::fmi3SetFloat64(self.0, vrs.as_ptr(), 4, u.as_ptr(), 4) },
            OK3
        );
    }
}

impl Drop for Fmu3 {
    fn drop(&mut self) {
        unsafe { f3::fmi3FreeInstance(self.0) };
    }
}

#[test]
fn fmi2_and_fmi3_give_identical_results() {
    let a = Fmu2::new();
    let b = Fmu3::new(1, false);
    a.init();
    b.init();
    let mut t = 0.0;
    for k in 0..200 {
        let h = if k % 3 == 0 { 1e-4 } else { 2.5e-5 };
        set_inputs2(&a, t);
        b.set_inputs(t);
        assert_eq!(a.step(t, h), OK2);
        let (s, last) = b.step(t, h);
        assert_eq!(s, OK3);
        t += h;
        assert_eq!(last, t);
        assert_eq!(a.outputs(), b.outputs());
    }
}

#[test]
fn fmi3_state_restore_and_serialization() {
    let f = Fmu3::new(2, false);
    f.init();
    let h = 2e-4;
    let mut t = 0.0;
    for _ in 0..20 {
        f.set_inputs(t);
        assert_eq!(f.step(t, h).0, OK3);
        t += h;
    }
    let mut s: fmi3FMUState = null_mut();
    unsafe { assert_eq!(f3::fmi3GetFMUState(f.0, &mut s), OK3) };
    let go = |f: &Fmu3| {
        let mut t = t;
        let mut out = Vec::new();
        for _ in 0..15 {
            f.set_inputs(t);
            assert_eq!(f.step(t, h).0, OK3);
            t += h;
            out.extend(f.outputs().iter().map(|x| x.to_bits()));
        }
        out
    };
    let first = go(&f);
    unsafe { assert_eq!(f3::fmi3SetFMUState(f.0, s), OK3) };
    assert_eq!(go(&f), first);
    let mut size = 0;
    let mut bytes;
    unsafe {
        assert_eq!(f3::fmi3SerializedFMUStateSize(f.0, s, &mut size), OK3);
        bytes = vec![0u8; size];
        assert_eq!(
            f3::fmi3SerializeFMUState(f.0, s, bytes.as_mut_ptr(), size),
            OK3
        );
    }
    let g = Fmu3::new(2, false);
    g.init();
    let mut s2: fmi3FMUState = null_mut();
    unsafe {
        assert_eq!(
            f3::fmi3DeserializeFMUState(g.0, bytes.as_ptr(), size, &mut s2),
            OK3
        );
        assert_eq!(f3::fmi3SetFMUState(g.0, s2), OK3);
    }
    assert_eq!(go(&g), first);
    unsafe {
        assert_eq!(f3::fmi3FreeFMUState(f.0, &mut s), OK3);
        assert_eq!(f3::fmi3FreeFMUState(g.0, &mut s2), OK3);
        assert!(s.is_null() && s2.is_null());
        // An FMI 2 state function refuses an FMI 3 instance.
        assert_eq!(f2::fmi2GetFMUstate(f.0, &mut s), ERR2);
    }
}

#[test]
fn fmi3_errors_are_logged_and_refused() {
    let env = 3;
    let f = Fmu3::new(env, false);
    let mut v = [0.0f64; 2];
    let vrs = [vr::CURRENT, 4242];
    unsafe {
        assert_eq!(f.step(0.0, 1e-3).0, ERR3);
        assert_eq!(
            f3::fmi3GetFloat64(f.0, vrs.as_ptr(), 1, v.as_mut_ptr(), 1),
            ERR3
        );
        assert_eq!(f3::fmi3EnterStepMode(f.0), ERR3);
        assert_eq!(f3::fmi3EnterConfigurationMode(f.0), ERR3);
        f.init();
        assert_eq!(
            f3::fmi3GetFloat64(f.0, vrs.as_ptr(), 2, v.as_mut_ptr(), 2),
            ERR3
        );
        assert_eq!(
            f3::fmi3GetFloat64(f.0, vrs.as_ptr(), 1, v.as_mut_ptr(), 2),
            ERR3,
            "nValues != nvr"
        );
        assert_eq!(
            f3::fmi3GetFloat64(f.0, vrs.as_ptr(), 1, null_mut(), 1),
            ERR3
        );
        let mut i = [0i32];
        assert_eq!(
            f3::fmi3GetInt32(f.0, vrs.as_ptr(), 1, i.as_mut_ptr(), 1),
            ERR3
        );
        let mut u = [0u64];
        assert_eq!(
            f3::fmi3GetUInt64(f.0, vrs.as_ptr(), 1, u.as_mut_ptr(), 1),
            ERR3
        );
        let (mut a, mut b, mut c) = (false, false, false);
        assert_eq!(
            f3::fmi3DoStep(f.0, 0.0, 1e-3, false, &mut a, &mut b, &mut c, null_mut()),
            ERR3
        );
        assert_eq!(
            f3::fmi3SetFloat64(f.0, &vr::A0, 1, &1.0, 1),
            ERR3,
            "fixed parameter"
        );
        assert_eq!(
            f3::fmi3UpdateDiscreteStates(f.0, &mut a, &mut b, &mut c, &mut a, &mut b, null_mut()),
            ERR3
        );
        assert_eq!(f3::fmi3SetTime(f.0, 0.0), ERR3);
        assert_eq!(f3::fmi3GetNumberOfContinuousStates(f.0, null_mut()), ERR3);
        assert_eq!(f3::fmi3GetClock(f.0, null(), 0, null_mut()), ERR3);
        assert_eq!(f.step(0.0, 1e-3).0, OK3);
        assert_eq!(f3::fmi3Terminate(f.0), OK3);
        assert_eq!(f.step(1e-3, 1e-3).0, ERR3);
        assert_eq!(
            f3::fmi3GetFloat64(f.0, vrs.as_ptr(), 1, v.as_mut_ptr(), 1),
            OK3,
            "get after terminate"
        );
    }
    let logs = logs_of(env);
    assert!(
        logs.iter()
            .all(|(c, _)| c == &format!("{ERR3}:logStatusError")),
        "{logs:?}"
    );
    assert!(
        logs.iter()
            .any(|(_, m)| m.contains("fmi3DoStep: not allowed in state Instantiated")),
        "{logs:?}"
    );
    assert!(
        logs.iter()
            .any(|(_, m)| m.contains("unknown value reference 4242")),
        "{logs:?}"
    );
    assert!(
        logs.iter()
            .any(|(_, m)| m.contains("`a0` is a fixed parameter")),
        "{logs:?}"
    );
    assert!(
        logs.iter().any(|(_, m)| m.contains("lastSuccessfulTime")),
        "{logs:?}"
    );
}

#[test]
fn fmi3_debug_logging_by_category() {
    let env = 4;
    let f = Fmu3::new(env, true);
    f.init();
    assert!(logs_of(env)
        .iter()
        .any(|(c, m)| c.ends_with("logEvents") && m.contains("controller ready")));
    let calls = CString::new("logCalls").unwrap();
    let cats = [calls.as_ptr()];
    unsafe { assert_eq!(f3::fmi3SetDebugLogging(f.0, true, 1, cats.as_ptr()), OK3) };
    let before = logs_of(env).len();
    assert_eq!(f.step(0.0, 1e-3).0, OK3);
    let new: Vec<_> = logs_of(env).into_iter().skip(before).collect();
    assert_eq!(
        new,
        vec![(format!("{OK3}:logCalls"), "fmi3DoStep".to_string())]
    );
    unsafe { assert_eq!(f3::fmi3SetDebugLogging(f.0, false, 0, null()), OK3) };
    let before = logs_of(env).len();
    assert_eq!(f.step(1e-3, 1e-3).0, OK3);
    assert_eq!(logs_of(env).len(), before, "debug logging off");
    let all = CString::new("logAll").unwrap();
    let cats = [all.as_ptr()];
    unsafe {
        assert_eq!(f3::fmi3SetDebugLogging(f.0, true, 1, cats.as_ptr()), OK3);
        assert_eq!(f3::fmi3Reset(f.0), OK3);
    }
    assert!(logs_of(env)
        .iter()
        .any(|(c, m)| c.ends_with("logEvents") && m.contains("instance reset")));
}

#[test]
fn fmi3_instantiate_refuses_other_interface_types_and_tokens() {
    let name = CString::new("x").unwrap();
    let bad = CString::new("nope").unwrap();
    unsafe {
        assert!(f3::fmi3InstantiateModelExchange(
            name.as_ptr(),
            token().as_ptr(),
            null(),
            false,
            false,
            null_mut(),
            Some(log3)
        )
        .is_null());
        assert!(f3::fmi3InstantiateCoSimulation(
            name.as_ptr(),
            bad.as_ptr(),
            null(),
            false,
            false,
            false,
            false,
            null(),
            0,
            5 as *mut c_void,
            Some(log3),
            None
        )
        .is_null());
        f3::fmi3FreeInstance(null_mut());
    }
    assert!(logs_of(5).iter().any(|(_, m)| m.contains("does not match")));
}

// ------------------------------------------------------------------ XML

fn committed(version: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(format!("../modelDescription/{version}/AmbController.xml"))
}

#[test]
fn model_descriptions_match_the_committed_files() {
    for (v, dir) in [(FmiVersion::Fmi2, "fmi2"), (FmiVersion::Fmi3, "fmi3")] {
        let xml = fmi_export::xml::model_description::<AmbController>(v);
        if let Err(e) =
            fmi_export::check_generated(&committed(dir), &xml, "cargo xtask model-description")
        {
            panic!("{e}");
        }
    }
}

#[test]
fn c_strings_are_plain() {
    // `c_char` pointers of the shims point at NUL-terminated static text.
    let p: *const c_char = unsafe { f2::fmi2GetVersion() };
    assert_eq!(unsafe { CStr::from_ptr(p) }.to_bytes(), b"2.0");
}

#[test]
fn value_references_of_released_variables_never_move() {
    // Every variable of the released FMU, by value reference: new ones are
    // appended, none of these moves (a literal list on purpose:
    // regenerating the model description cannot update it).
    let released: &[(u32, &str)] = &[
        (0, "time"),
        (1, "a0"),
        (2, "a1"),
        (3, "a2"),
        (4, "a3"),
        (5, "a4"),
        (6, "a5"),
        (7, "c0"),
        (8, "c1"),
        (9, "c2"),
        (10, "c3"),
        (11, "c4"),
        (12, "c5"),
        (13, "sensor_gain_v_m"),
        (14, "amplifier_gain_a_v"),
        (100, "bearing_y1"),
        (101, "bearing_y4"),
        (102, "bearing_z1"),
        (103, "bearing_z4"),
        (200, "current_y1"),
        (201, "current_y4"),
        (202, "current_z1"),
        (203, "current_z4"),
        (300, "x_y1_1"),
        (301, "x_y1_2"),
        (302, "x_y1_3"),
        (303, "x_y1_4"),
        (304, "x_y1_5"),
        (305, "x_y1_6"),
        (306, "x_y4_1"),
        (307, "x_y4_2"),
        (308, "x_y4_3"),
        (309, "x_y4_4"),
        (310, "x_y4_5"),
        (311, "x_y4_6"),
        (312, "x_z1_1"),
        (313, "x_z1_2"),
        (314, "x_z1_3"),
        (315, "x_z1_4"),
        (316, "x_z1_5"),
        (317, "x_z1_6"),
        (318, "x_z4_1"),
        (319, "x_z4_2"),
        (320, "x_z4_3"),
        (321, "x_z4_4"),
        (322, "x_z4_5"),
        (323, "x_z4_6"),
    ];
    let moved = fmi_export::variable::moved_variables(AmbController::variables(), released);
    assert!(moved.is_empty(), "{moved:#?}");
}
