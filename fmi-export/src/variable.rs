//! The table of variables: the single source from which the FMI shims check
//! every get/set call, `modelDescription.xml` is generated for FMI 2 and 3,
//! and the variable documentation is written.

use std::fmt::Write as _;

/// Value reference, as in both standards (`unsigned int` / `uint32_t`).
pub type ValueReference = u32;

/// Scalar types the shims can exchange. `UInt64` appears as `Integer` in
/// FMI 2 (with the range restricted to `0..=i32::MAX`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    Float64,
    Int32,
    UInt64,
    Boolean,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
    Independent,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

/// A typed scalar value (start, min, max).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    F64(f64),
    I32(i32),
    U64(u64),
    Bool(bool),
}

impl Value {
    pub fn var_type(&self) -> VarType {
        match self {
            Value::F64(_) => VarType::Float64,
            Value::I32(_) => VarType::Int32,
            Value::U64(_) => VarType::UInt64,
            Value::Bool(_) => VarType::Boolean,
        }
    }

    /// As a number, for range checks (`Bool` is 0 or 1).
    pub fn as_f64(&self) -> f64 {
        match *self {
            Value::F64(v) => v,
            Value::I32(v) => v as f64,
            Value::U64(v) => v as f64,
            Value::Bool(v) => v as u8 as f64,
        }
    }

    /// The XML attribute text: shortest round-trip representation.
    pub fn xml(&self) -> String {
        match *self {
            Value::F64(v) => fmt_f64(v),
            Value::I32(v) => v.to_string(),
            Value::U64(v) => v.to_string(),
            Value::Bool(v) => v.to_string(),
        }
    }
}

/// Shortest representation that parses back to the same `f64`, as a valid
/// `xs:double` (exponent form for very large or small magnitudes).
pub fn fmt_f64(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if (1e-4..1e7).contains(&a) {
        format!("{v}")
    } else {
        let mut s = String::new();
        write!(s, "{v:e}").unwrap();
        s
    }
}

impl Causality {
    pub fn as_str(&self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
            Causality::Independent => "independent",
        }
    }
}

impl Variability {
    pub fn as_str(&self) -> &'static str {
        match self {
            Variability::Constant => "constant",
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

impl Initial {
    pub fn as_str(&self) -> &'static str {
        match self {
            Initial::Exact => "exact",
            Initial::Approx => "approx",
            Initial::Calculated => "calculated",
        }
    }
}

/// One scalar variable of a model. Build with [`Variable::new`] and the
/// chained setters, e.g.
/// `Variable::new("ks", 13, VarType::Float64).parameter().unit("V/m").start(Value::F64(19000.0))`.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    pub name: String,
    pub vr: ValueReference,
    pub ty: VarType,
    pub causality: Causality,
    pub variability: Variability,
    /// `None`: the standard's default for the causality/variability pair
    /// (and the attribute is not written).
    pub initial: Option<Initial>,
    /// A unit string of [`crate::units`] (e.g. `"m/s"`, `"N2.s"`); Float64 only.
    pub unit: Option<String>,
    pub description: String,
    pub start: Option<Value>,
    pub min: Option<Value>,
    pub max: Option<Value>,
    /// For outputs: the inputs (value references) on which the output
    /// depends *directly* at a communication point (direct feedthrough).
    /// An empty list declares no direct feedthrough.
    pub dependencies: Vec<ValueReference>,
    /// For initial unknowns: the knowns (inputs, parameters) the initial value
    /// depends on; `None` writes no attribute (depends on all knowns).
    pub initial_dependencies: Option<Vec<ValueReference>>,
}

impl Variable {
    /// A local continuous variable of type `ty`; refine with the setters.
    pub fn new(name: impl Into<String>, vr: ValueReference, ty: VarType) -> Self {
        Variable {
            name: name.into(),
            vr,
            ty,
            causality: Causality::Local,
            variability: if ty == VarType::Float64 {
                Variability::Continuous
            } else {
                Variability::Discrete
            },
            initial: None,
            unit: None,
            description: String::new(),
            start: None,
            min: None,
            max: None,
            dependencies: Vec::new(),
            initial_dependencies: None,
        }
    }

    pub fn f64(name: impl Into<String>, vr: ValueReference) -> Self {
        Self::new(name, vr, VarType::Float64)
    }
    pub fn i32(name: impl Into<String>, vr: ValueReference) -> Self {
        Self::new(name, vr, VarType::Int32)
    }
    pub fn u64(name: impl Into<String>, vr: ValueReference) -> Self {
        Self::new(name, vr, VarType::UInt64)
    }
    pub fn boolean(name: impl Into<String>, vr: ValueReference) -> Self {
        Self::new(name, vr, VarType::Boolean)
    }

    /// The independent variable `time` [s].
    pub fn time(vr: ValueReference) -> Self {
        let mut v = Self::f64("time", vr)
            .unit("s")
            .description("Simulation time");
        v.causality = Causality::Independent;
        v.variability = Variability::Continuous;
        v
    }

    /// A fixed parameter (set before initialization only).
    pub fn parameter(mut self) -> Self {
        self.causality = Causality::Parameter;
        self.variability = Variability::Fixed;
        self
    }
    /// A tunable parameter (may also be set between steps).
    pub fn tunable(mut self) -> Self {
        self.causality = Causality::Parameter;
        self.variability = Variability::Tunable;
        self
    }
    /// A parameter computed from other parameters at initialization.
    pub fn calculated_parameter(mut self) -> Self {
        self.causality = Causality::CalculatedParameter;
        self.variability = Variability::Fixed;
        self
    }
    pub fn input(mut self) -> Self {
        self.causality = Causality::Input;
        self
    }
    /// An output without direct feedthrough (see [`Variable::depends_on`]).
    pub fn output(mut self) -> Self {
        self.causality = Causality::Output;
        self
    }
    pub fn variability(mut self, v: Variability) -> Self {
        self.variability = v;
        self
    }
    pub fn initial(mut self, i: Initial) -> Self {
        self.initial = Some(i);
        self
    }
    pub fn unit(mut self, u: impl Into<String>) -> Self {
        self.unit = Some(u.into());
        self
    }
    pub fn description(mut self, d: impl Into<String>) -> Self {
        self.description = d.into();
        self
    }
    pub fn start(mut self, v: Value) -> Self {
        self.start = Some(v);
        self
    }
    pub fn start_f64(self, v: f64) -> Self {
        self.start(Value::F64(v))
    }
    pub fn min(mut self, v: Value) -> Self {
        self.min = Some(v);
        self
    }
    pub fn max(mut self, v: Value) -> Self {
        self.max = Some(v);
        self
    }
    /// Direct feedthrough from these inputs.
    pub fn depends_on(mut self, inputs: &[ValueReference]) -> Self {
        self.dependencies = inputs.to_vec();
        self
    }
    pub fn initially_depends_on(mut self, knowns: &[ValueReference]) -> Self {
        self.initial_dependencies = Some(knowns.to_vec());
        self
    }

    /// `initial` as the standard defines it when the attribute is absent.
    pub fn effective_initial(&self) -> Option<Initial> {
        if let Some(i) = self.initial {
            return Some(i);
        }
        use Causality as C;
        use Variability as V;
        match (self.causality, self.variability) {
            (C::Independent, _) | (C::Input, _) => None,
            (C::Parameter, _) => Some(Initial::Exact),
            (_, V::Constant) => Some(Initial::Exact),
            (C::CalculatedParameter, _) => Some(Initial::Calculated),
            (C::Output, _) | (C::Local, _) => Some(Initial::Calculated),
        }
    }

    /// Whether the variable is an initial unknown of the ModelStructure
    /// (Co-Simulation: outputs and calculated parameters that are not exact).
    pub fn is_initial_unknown(&self) -> bool {
        matches!(
            self.causality,
            Causality::Output | Causality::CalculatedParameter
        ) && matches!(
            self.effective_initial(),
            Some(Initial::Approx | Initial::Calculated)
        )
    }
}

/// Released variables (value reference, name) that `vars` no longer has at
/// that value reference: masters, parameter sets and records address
/// variables by these numbers, so a table may only grow. Returns every
/// problem found (empty: none moved).
pub fn moved_variables(vars: &[Variable], released: &[(ValueReference, &str)]) -> Vec<String> {
    released
        .iter()
        .filter_map(|&(vr, name)| match vars.iter().find(|v| v.name == name) {
            None => Some(format!(
                "released variable {name} (value reference {vr}) is gone"
            )),
            Some(v) if v.vr != vr => Some(format!(
                "{name} moved from value reference {vr} to {}",
                v.vr
            )),
            Some(_) => None,
        })
        .collect()
}

/// Checks a table for what both standards and the shims require. Returns
/// every problem found (an empty list is a valid table).
pub fn validate_table(vars: &[Variable]) -> Vec<String> {
    let mut errs = Vec::new();
    let mut names = std::collections::HashSet::new();
    let mut vrs = std::collections::HashSet::new();
    let mut independents = 0;
    for v in vars {
        let id = format!("`{}` (vr {})", v.name, v.vr);
        if !names.insert(v.name.as_str()) {
            errs.push(format!("{id}: duplicate name"));
        }
        if !vrs.insert(v.vr) {
            errs.push(format!("{id}: duplicate value reference"));
        }
        if v.name.is_empty()
            || v.name
                .chars()
                .any(|c| !(c.is_ascii_alphanumeric() || c == '_'))
        {
            errs.push(format!("{id}: name must be a flat identifier [A-Za-z0-9_]"));
        }
        if v.description.is_empty() {
            errs.push(format!("{id}: missing description"));
        }
        if let Some(u) = &v.unit {
            if v.ty != VarType::Float64 {
                errs.push(format!("{id}: only Float64 variables carry a unit"));
            }
            if let Err(e) = crate::units::parse_unit(u) {
                errs.push(format!("{id}: unit {u:?}: {e}"));
            }
        }
        for (what, val) in [("start", v.start), ("min", v.min), ("max", v.max)] {
            if let Some(val) = val {
                if val.var_type() != v.ty {
                    errs.push(format!(
                        "{id}: {what} has type {:?}, variable is {:?}",
                        val.var_type(),
                        v.ty
                    ));
                }
            }
        }
        if let (Some(lo), Some(hi)) = (v.min, v.max) {
            if lo.as_f64() > hi.as_f64() {
                errs.push(format!("{id}: min > max"));
            }
        }
        if let Some(s) = v.start {
            if v.min.is_some_and(|lo| s.as_f64() < lo.as_f64())
                || v.max.is_some_and(|hi| s.as_f64() > hi.as_f64())
            {
                errs.push(format!("{id}: start outside [min, max]"));
            }
        }
        let needs_start = matches!(v.causality, Causality::Parameter | Causality::Input)
            || matches!(
                v.effective_initial(),
                Some(Initial::Exact | Initial::Approx)
            );
        if needs_start && v.start.is_none() {
            errs.push(format!("{id}: needs a start value"));
        }
        if !needs_start && v.start.is_some() {
            errs.push(format!(
                "{id}: must not have a start value (initial = calculated)"
            ));
        }
        match v.causality {
            Causality::Independent => {
                independents += 1;
                if v.ty != VarType::Float64 || v.variability != Variability::Continuous {
                    errs.push(format!(
                        "{id}: the independent variable is a continuous Float64"
                    ));
                }
            }
            Causality::Parameter | Causality::CalculatedParameter => {
                if !matches!(v.variability, Variability::Fixed | Variability::Tunable) {
                    errs.push(format!("{id}: parameters are fixed or tunable"));
                }
            }
            Causality::Input | Causality::Output | Causality::Local => {
                if matches!(v.variability, Variability::Fixed | Variability::Tunable) {
                    errs.push(format!(
                        "{id}: {} cannot be fixed or tunable",
                        v.causality.as_str()
                    ));
                }
                if v.variability == Variability::Continuous && v.ty != VarType::Float64 {
                    errs.push(format!("{id}: only Float64 variables can be continuous"));
                }
            }
        }
        if v.causality != Causality::Output && !v.dependencies.is_empty() {
            errs.push(format!("{id}: only outputs declare dependencies"));
        }
    }
    for v in vars {
        for d in &v.dependencies {
            match vars.iter().find(|w| w.vr == *d) {
                Some(w) if w.causality == Causality::Input => {}
                _ => errs.push(format!("`{}`: dependency {d} is not an input", v.name)),
            }
        }
        for d in v.initial_dependencies.iter().flatten() {
            match vars.iter().find(|w| w.vr == *d) {
                Some(w)
                    if matches!(
                        w.causality,
                        Causality::Input | Causality::Parameter | Causality::Independent
                    ) => {}
                _ => errs.push(format!(
                    "`{}`: initial dependency {d} is not a known (input, parameter)",
                    v.name
                )),
            }
        }
    }
    if independents != 1 {
        errs.push(format!(
            "the table needs exactly one independent variable (has {independents})"
        ));
    }
    errs
}
