//! The shims with a toy model: panics are contained, a bad table is refused,
//! and the generated XML follows the table.

use std::ffi::{c_void, CStr, CString};
use std::ptr::{null, null_mut};
use std::sync::{LazyLock, Mutex};

use fmi_export::sys::fmi3::*;
use fmi_export::{fmi3, FmiVersion, FmuModel, Logger, ModelError, ValueReference, Variable};

/// `y = k * (integral of u)`, panicking when asked to.
struct Toy {
    k: f64,
    u: f64,
    x: f64,
    seed: u64,
    on: bool,
}

static TOY: LazyLock<Vec<Variable>> = LazyLock::new(|| {
    vec![
        Variable::time(0),
        Variable::f64("k", 1)
            .parameter()
            .unit("N/m")
            .start_f64(2.0)
            .min(fmi_export::Value::F64(0.0))
            .description("gain <&>"),
        Variable::u64("seed", 2)
            .parameter()
            .start(fmi_export::Value::U64(5))
            .description("a seed"),
        Variable::boolean("on", 3)
            .tunable()
            .start(fmi_export::Value::Bool(true))
            .description("switch"),
        Variable::f64("u", 10)
            .input()
            .unit("m")
            .start_f64(0.0)
            .description("input"),
        Variable::f64("y", 20)
            .output()
            .unit("N.s")
            .depends_on(&[])
            .description("output"),
    ]
});

impl FmuModel for Toy {
    const MODEL_NAME: &'static str = "Toy";
    const DESCRIPTION: &'static str = "toy";
    const VERSION: &'static str = "1";
    fn variables() -> &'static [Variable] {
        &TOY
    }
    fn new(_: &Logger) -> Self {
        Toy {
            k: 0.0,
            u: 0.0,
            x: 0.0,
            seed: 0,
            on: false,
        }
    }
    fn get_f64(&self, vr: ValueReference) -> Result<f64, ModelError> {
        match vr {
            1 => Ok(self.k),
            10 => Ok(self.u),
            20 => Ok(self.k * self.x),
            _ => Err(ModelError::unknown_vr(vr, "Float64")),
        }
    }
    fn set_f64(&mut self, vr: ValueReference, v: f64) -> Result<(), ModelError> {
        match vr {
            1 => self.k = v,
            10 => self.u = v,
            _ => return Err(ModelError::unknown_vr(vr, "Float64")),
        }
        Ok(())
    }
    fn get_u64(&self, _: ValueReference) -> Result<u64, ModelError> {
        Ok(self.seed)
    }
    fn set_u64(&mut self, _: ValueReference, v: u64) -> Result<(), ModelError> {
        self.seed = v;
        Ok(())
    }
    fn get_bool(&self, _: ValueReference) -> Result<bool, ModelError> {
        Ok(self.on)
    }
    fn set_bool(&mut self, _: ValueReference, v: bool) -> Result<(), ModelError> {
        self.on = v;
        Ok(())
    }
    fn exit_initialization(&mut self, _: &Logger) -> Result<(), ModelError> {
        Ok(())
    }
    fn do_step(&mut self, _t: f64, h: f64, _: &Logger) -> Result<(), ModelError> {
        if self.u.is_sign_negative() && self.u != 0.0 {
            panic!("negative input {}", self.u);
        }
        self.x += self.u * h;
        Ok(())
    }
    fn serialize_state(&self) -> Vec<u8> {
        self.x.to_le_bytes().to_vec()
    }
    fn deserialize_state(&mut self, b: &[u8]) -> Result<(), ModelError> {
        self.x = f64::from_le_bytes(b.try_into().map_err(|_| ModelError::Error("bad".into()))?);
        Ok(())
    }
}

static LOG: Mutex<Vec<(u32, String)>> = Mutex::new(Vec::new());

unsafe extern "C" fn log(_env: *mut c_void, status: fmi3Status, _cat: fmi3String, msg: fmi3String) {
    LOG.lock()
        .unwrap()
        .push((status, CStr::from_ptr(msg).to_string_lossy().into_owned()));
}

unsafe fn new_toy() -> fmi3Instance {
    let name = CString::new("toy").unwrap();
    let token = CString::new(fmi_export::instantiation_token::<Toy>()).unwrap();
    let c = fmi3::instantiate_co_simulation::<Toy>(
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
        Some(log),
        None,
    );
    assert!(!c.is_null());
    c
}

#[test]
fn a_panic_in_the_model_becomes_fatal_and_is_logged() {
    unsafe {
        let c = new_toy();
        assert_eq!(
            fmi3::enter_initialization_mode::<Toy>(c, false, 0.0, 0.0, false, 0.0),
            fmi3Status_fmi3OK
        );
        assert_eq!(fmi3::exit_initialization_mode::<Toy>(c), fmi3Status_fmi3OK);
        let (mut a, mut b, mut e, mut t) = (false, false, false, 0.0);
        assert_eq!(
            fmi3::set_float64::<Toy>(c, &10, 1, &-1.0, 1),
            fmi3Status_fmi3OK
        );
        assert_eq!(
            fmi3::do_step::<Toy>(c, 0.0, 0.1, false, &mut a, &mut b, &mut e, &mut t),
            fmi3Status_fmi3Fatal
        );
        assert!(LOG
            .lock()
            .unwrap()
            .iter()
            .any(|(s, m)| *s == fmi3Status_fmi3Fatal
                && m.contains("panic")
                && m.contains("negative input")));
        // Fatal: everything but FreeInstance is refused.
        assert_eq!(fmi3::reset::<Toy>(c), fmi3Status_fmi3Error);
        let mut y = 0.0;
        assert_eq!(
            fmi3::get_float64::<Toy>(c, &20, 1, &mut y, 1),
            fmi3Status_fmi3Error
        );
        fmi3::free_instance::<Toy>(c);
    }
}

#[test]
fn types_ranges_and_tunables_are_enforced() {
    unsafe {
        let c = new_toy();
        // min = 0 on k.
        assert_eq!(
            fmi3::set_float64::<Toy>(c, &1, 1, &-1.0, 1),
            fmi3Status_fmi3Error
        );
        let mut seed = 0u64;
        assert_eq!(
            fmi3::enter_initialization_mode::<Toy>(c, false, 0.0, 0.0, false, 0.0),
            fmi3Status_fmi3OK
        );
        assert_eq!(
            fmi3::get_uint64::<Toy>(c, &2, 1, &mut seed, 1),
            fmi3Status_fmi3OK
        );
        assert_eq!(seed, 5, "start value applied");
        assert_eq!(fmi3::exit_initialization_mode::<Toy>(c), fmi3Status_fmi3OK);
        // Tunable Boolean may change in Step Mode, the fixed UInt64 may not.
        assert_eq!(
            fmi3::set_boolean::<Toy>(c, &3, 1, &false, 1),
            fmi3Status_fmi3OK
        );
        assert_eq!(
            fmi3::set_uint64::<Toy>(c, &2, 1, &9, 1),
            fmi3Status_fmi3Error
        );
        // Wrong type for a value reference.
        let mut b = false;
        assert_eq!(
            fmi3::get_boolean::<Toy>(c, &1, 1, &mut b, 1),
            fmi3Status_fmi3Error
        );
        let mut i = 0i32;
        assert_eq!(
            fmi3::get_int32::<Toy>(c, &2, 1, &mut i, 1),
            fmi3Status_fmi3Error
        );
        fmi3::free_instance::<Toy>(c);
    }
}

#[test]
fn xml_escapes_and_declares_units() {
    let x2 = fmi_export::xml::model_description::<Toy>(FmiVersion::Fmi2);
    let x3 = fmi_export::xml::model_description::<Toy>(FmiVersion::Fmi3);
    for x in [&x2, &x3] {
        assert!(x.contains("gain &lt;&amp;&gt;"));
        assert!(
            x.contains(r#"<Unit name="N.s">"#) && x.contains(r#"<BaseUnit kg="1" m="1" s="-1"/>"#)
        );
        assert!(x.contains(&fmi_export::instantiation_token::<Toy>()));
    }
    assert!(
        x2.contains(r#"<Integer start="5" min="0" max="2147483647"/>"#),
        "{x2}"
    );
    assert!(
        x2.contains(r#"<Unknown index="6" dependencies=""/>"#),
        "{x2}"
    );
    assert!(
        x3.contains(r#"<UInt64 name="seed" valueReference="2""#),
        "{x3}"
    );
    assert!(
        x3.contains(r#"<Output valueReference="20" dependencies=""/>"#),
        "{x3}"
    );
    assert!(
        x3.contains(r#"<InitialUnknown valueReference="20"/>"#),
        "{x3}"
    );
}

#[test]
fn the_token_is_stable_and_follows_the_table() {
    let t = fmi_export::instantiation_token::<Toy>();
    assert_eq!(t, fmi_export::instantiation_token::<Toy>());
    assert_eq!(t.len(), 38);
    assert!(t.starts_with('{') && t.ends_with('}'));
}

fn logged(what: &[&str]) -> bool {
    LOG.lock()
        .unwrap()
        .iter()
        .any(|(s, m)| *s == fmi3Status_fmi3Error && what.iter().all(|w| m.contains(w)))
}

/// The Float64 fast path (one pass over the value references) refuses and
/// reports exactly what the general checks do, and sets nothing when one
/// value of a call is refused.
#[test]
fn float64_get_set_keep_every_check() {
    unsafe {
        let c = new_toy();
        let (mut k, mut u) = (0.0, 0.0);
        assert_eq!(
            fmi3::set_float64::<Toy>(c, [1, 10].as_ptr(), 2, [3.0, 0.5].as_ptr(), 2),
            fmi3Status_fmi3OK
        );
        assert_eq!(
            fmi3::enter_initialization_mode::<Toy>(c, false, 0.0, 0.0, false, 0.0),
            fmi3Status_fmi3OK
        );
        assert_eq!(
            fmi3::get_float64::<Toy>(c, &1, 1, &mut k, 1),
            fmi3Status_fmi3OK
        );
        assert_eq!(k, 3.0);
        // All or nothing: u = 0.25 is fine, k = -1 is below min.
        assert_eq!(
            fmi3::set_float64::<Toy>(c, [10, 1].as_ptr(), 2, [0.25, -1.0].as_ptr(), 2),
            fmi3Status_fmi3Error
        );
        assert!(logged(&["fmi3SetFloat64", "`k` = -1", "below min = 0"]));
        assert_eq!(
            fmi3::get_float64::<Toy>(c, &10, 1, &mut u, 1),
            fmi3Status_fmi3OK
        );
        assert_eq!(u, 0.5, "nothing set by a refused call");
        assert_eq!(fmi3::exit_initialization_mode::<Toy>(c), fmi3Status_fmi3OK);
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(
                fmi3::set_float64::<Toy>(c, &10, 1, &bad, 1),
                fmi3Status_fmi3Error
            );
            assert!(
                logged(&["fmi3SetFloat64", &format!("`u` = {bad}: must be finite")]),
                "{bad}"
            );
        }
        // A fixed parameter in Step Mode, an output, time, an unknown reference, another type.
        assert_eq!(
            fmi3::set_float64::<Toy>(c, [10, 1].as_ptr(), 2, [1.0, 4.0].as_ptr(), 2),
            fmi3Status_fmi3Error
        );
        assert!(logged(&["fmi3SetFloat64", "`k` is a fixed parameter"]));
        assert_eq!(
            fmi3::set_float64::<Toy>(c, &20, 1, &1.0, 1),
            fmi3Status_fmi3Error
        );
        assert!(logged(&["fmi3SetFloat64", "`y` has causality output"]));
        assert_eq!(
            fmi3::set_float64::<Toy>(c, &0, 1, &1.0, 1),
            fmi3Status_fmi3Error
        );
        assert!(logged(&[
            "fmi3SetFloat64",
            "`time` has causality independent"
        ]));
        assert_eq!(
            fmi3::set_float64::<Toy>(c, &4242, 1, &1.0, 1),
            fmi3Status_fmi3Error
        );
        assert!(logged(&["fmi3SetFloat64", "unknown value reference 4242"]));
        assert_eq!(
            fmi3::set_float64::<Toy>(c, &3, 1, &1.0, 1),
            fmi3Status_fmi3Error
        );
        assert!(logged(&[
            "fmi3SetFloat64",
            "value reference 3 (`on`) is not of type Float64"
        ]));
        assert_eq!(
            fmi3::get_float64::<Toy>(c, [10, 4243].as_ptr(), 2, [0.0; 2].as_mut_ptr(), 2),
            fmi3Status_fmi3Error
        );
        assert!(logged(&["fmi3GetFloat64", "unknown value reference 4243"]));
        assert_eq!(
            fmi3::set_float64::<Toy>(c, null(), 1, &1.0, 1),
            fmi3Status_fmi3Error
        );
        assert!(logged(&[
            "fmi3SetFloat64",
            "`valueReferences` is a null pointer"
        ]));
        assert_eq!(
            fmi3::get_float64::<Toy>(c, &10, 1, null_mut(), 1),
            fmi3Status_fmi3Error
        );
        assert!(logged(&["fmi3GetFloat64", "`values` is a null pointer"]));
        // The happy path in Step Mode, `time` through the general path.
        let (mut a, mut b, mut e, mut t) = (false, false, false, 0.0);
        assert_eq!(
            fmi3::set_float64::<Toy>(c, &10, 1, &2.0, 1),
            fmi3Status_fmi3OK
        );
        assert_eq!(
            fmi3::do_step::<Toy>(c, 0.0, 0.5, false, &mut a, &mut b, &mut e, &mut t),
            fmi3Status_fmi3OK
        );
        let mut out = [f64::NAN; 4];
        assert_eq!(
            fmi3::get_float64::<Toy>(c, [20, 0, 10, 1].as_ptr(), 4, out.as_mut_ptr(), 4),
            fmi3Status_fmi3OK
        );
        assert_eq!(out, [3.0, 0.5, 2.0, 3.0], "y = k * u * h, time, u, k");
        // After Terminate a get is fine, a set is refused with the state named.
        assert_eq!(fmi3::terminate::<Toy>(c), fmi3Status_fmi3OK);
        assert_eq!(
            fmi3::get_float64::<Toy>(c, &10, 1, &mut u, 1),
            fmi3Status_fmi3OK
        );
        assert_eq!(
            fmi3::set_float64::<Toy>(c, &10, 1, &1.0, 1),
            fmi3Status_fmi3Error
        );
        assert!(logged(&[
            "fmi3SetFloat64",
            "not allowed in state Terminated"
        ]));
        fmi3::free_instance::<Toy>(c);
    }
}
