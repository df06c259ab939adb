//! Generates, from each model's variable table (the single source of truth:
//! `modelDescription/variables.json` for the estimator, `modelDescription/plant.json`
//! for the plant), with one generator:
//! - `$OUT_DIR/{prefix}variables.rs`: value references, the variable table, the GUID and
//!   the accessors behind `fmu::variables::Accessors` (which field each value reference
//!   reads and writes, the range a set value must be in);
//! - `$OUT_DIR/{prefix}modelDescription.xml.in` and `{prefix}modelDescription3.xml.in`:
//!   the FMI 2.0 and FMI 3.0 model descriptions, with `@stepSize@` and `@start:NAME@`
//!   placeholders that `towerwse build-fmu` fills from the calibration where the table
//!   says so (the plant's are complete);
//! - `$OUT_DIR/snapshot_fields.rs`: the estimator's settable variables in a saved state.

#[path = "build/xml.rs"]
mod xml;

use serde::Deserialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::PathBuf;
use xml::{esc, fnv};

#[derive(Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
struct Spec {
    #[serde(rename = "_comment")]
    _comment: String,
    model_name: String,
    model_identifier: String,
    description: String,
    /// `DefaultExperiment/@stepSize` [s]; without it the placeholder `@stepSize@`.
    step_size: Option<String>,
    variables: Vec<Var>,
    #[serde(default)]
    enumerations: BTreeMap<String, Enumeration>,
    log_categories: Vec<Category>,
}

/// One model of the library and where its generated code binds.
struct Model {
    /// Its variable table.
    json: &'static str,
    /// The generated files' prefix.
    prefix: &'static str,
    /// Seeds of the GUID's hash, and a key mixed into it.
    guid_seeds: (u64, u64),
    guid_key: &'static str,
    /// Seed of the layout hash of saved states.
    layout_seed: u64,
    /// The `View` field the outputs read.
    outputs: &'static str,
    /// The `View`/`Settable` field of the parameters (`Option` fields over the
    /// calibration where a parameter names its `calibration` field).
    parameters: &'static str,
    /// Write `impl Default for Parameters` from the start values.
    parameter_defaults: bool,
    /// Write `snapshot_fields.rs`.
    snapshot: bool,
}

const MODELS: [Model; 2] = [
    Model {
        json: "modelDescription/variables.json",
        prefix: "",
        guid_seeds: (1, 2),
        guid_key: "",
        layout_seed: 3,
        outputs: "estimates",
        parameters: "overrides",
        parameter_defaults: false,
        snapshot: true,
    },
    Model {
        json: "modelDescription/plant.json",
        prefix: "plant_",
        guid_seeds: (11, 12),
        guid_key: "plant",
        layout_seed: 13,
        outputs: "outputs",
        parameters: "parameters",
        parameter_defaults: true,
        snapshot: false,
    },
];

#[derive(Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
struct Enumeration {
    /// The Rust enum the items map to.
    rust_type: String,
    items: Vec<Item>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Item {
    name: String,
    value: i64,
    description: String,
    /// The Rust variant.
    rust: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Category {
    name: String,
    description: String,
}

#[derive(Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
struct Var {
    name: String,
    vr: u32,
    #[serde(rename = "type")]
    ty: String,
    causality: String,
    variability: String,
    /// The bound field: of `Measurements` (input), `Estimates` (output), `Overrides`
    /// (parameter).
    field: Option<String>,
    /// The calibration field a parameter defaults to, or a calculated parameter reads.
    calibration: Option<String>,
    unit: Option<String>,
    display_unit: Option<String>,
    declared_type: Option<String>,
    start: Option<String>,
    min: Option<String>,
    max: Option<String>,
    #[serde(default)]
    min_exclusive: bool,
    #[serde(default)]
    max_exclusive: bool,
    description: String,
}

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=build/xml.rs");
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    fmu_link_args(&out);
    let version = std::env::var("CARGO_PKG_VERSION").unwrap_or_default();
    for m in &MODELS {
        println!("cargo:rerun-if-changed={}", m.json);
        let text = std::fs::read_to_string(m.json)
            .unwrap_or_else(|e| panic!("{} is not readable: {e}", m.json));
        let spec: Spec =
            serde_json::from_str(&text).unwrap_or_else(|e| panic!("{} is not valid: {e}", m.json));
        let guid = xml::guid(m.guid_seeds, &format!("{}{text}{version}", m.guid_key));
        let layout = fnv(m.layout_seed, text.as_bytes());
        let write = |name: &str, body: String| {
            std::fs::write(out.join(format!("{}{name}", m.prefix)), body)
                .expect("OUT_DIR is writable")
        };
        write("variables.rs", rust_table(&spec, m, &guid, layout));
        write(
            "modelDescription.xml.in",
            fmi2_model_description(&spec, &guid, &version),
        );
        write(
            "modelDescription3.xml.in",
            fmi3_model_description(&spec, &guid, &version),
        );
        if m.snapshot {
            write("snapshot_fields.rs", snapshot_code(&spec, m));
        }
    }
}

/// The FMU libraries' link (profiles `fmu` and `fmu-plant`, found from `OUT_DIR`,
/// `<target>/<profile>/build/<package>/out`): identical code folding (`--icf=all`, LLD's
/// merging of functions whose machine code and relocations are the same, such as the
/// monomorphisations of a generic that do not depend on their type). Other profiles
/// link as cargo does.
fn fmu_link_args(out: &std::path::Path) {
    let profile = out.ancestors().nth(3).and_then(|p| p.file_name());
    if profile.is_some_and(|p| p == "fmu" || p == "fmu-plant") {
        println!("cargo:rustc-cdylib-link-arg=-Wl,--icf=all");
    }
}

/// `DefaultExperiment/@stepSize`: the table's, or the placeholder.
fn step_size(spec: &Spec) -> &str {
    spec.step_size.as_deref().unwrap_or("@stepSize@")
}

/// A start value as the model description writes it (a placeholder where it comes
/// from the calibration).
fn start(v: &Var) -> Option<String> {
    match v.start.as_deref() {
        Some("from-calibration") => Some(format!("@start:{}@", v.name)),
        Some(s) => Some(esc(s)),
        None => None,
    }
}

/// The `initial` attribute of a variable, and whether it is an output and an initial
/// unknown.
fn initial(v: &Var) -> (&'static str, bool, bool) {
    match v.causality.as_str() {
        "output" => (r#" initial="calculated""#, true, true),
        "calculatedParameter" => (r#" initial="calculated""#, false, true),
        "parameter" => (r#" initial="exact""#, false, false),
        _ => ("", false, false),
    }
}

/// An enumeration's `<Item>` elements (the same in FMI 2.0 and 3.0), indented.
fn items(x: &mut String, e: &Enumeration, indent: &str) {
    for it in &e.items {
        writeln!(
            x,
            r#"{indent}<Item name="{}" value="{}" description="{}"/>"#,
            esc(&it.name),
            it.value,
            esc(&it.description)
        )
        .unwrap();
    }
}

/// The FMI 2.0 co-simulation model description.
fn fmi2_model_description(spec: &Spec, guid: &str, version: &str) -> String {
    let mut x = String::new();
    xml::fmi2_header(
        &mut x,
        &xml::Model {
            name: &spec.model_name,
            identifier: &spec.model_identifier,
            description: &spec.description,
            guid,
            version,
        },
    );
    unit_definitions(spec, &mut x);
    if !spec.enumerations.is_empty() {
        writeln!(x, "  <TypeDefinitions>").unwrap();
        for (name, e) in &spec.enumerations {
            writeln!(x, r#"    <SimpleType name="{}">"#, esc(name)).unwrap();
            writeln!(x, "      <Enumeration>").unwrap();
            items(&mut x, e, "        ");
            writeln!(x, "      </Enumeration>").unwrap();
            writeln!(x, "    </SimpleType>").unwrap();
        }
        writeln!(x, "  </TypeDefinitions>").unwrap();
    }
    log_categories(spec, &mut x);
    writeln!(
        x,
        r#"  <DefaultExperiment startTime="0" stepSize="{}"/>"#,
        step_size(spec)
    )
    .unwrap();
    writeln!(x, "  <ModelVariables>").unwrap();
    let mut outputs = Vec::new();
    let mut initial_unknowns = Vec::new();
    for (i, v) in spec.variables.iter().enumerate() {
        let index = i + 1;
        let (initial, output, unknown) = initial(v);
        if output {
            outputs.push(index);
        }
        if unknown {
            initial_unknowns.push(index);
        }
        let mut attrs = String::new();
        if let Some(t) = &v.declared_type {
            write!(attrs, r#" declaredType="{}""#, esc(t)).unwrap();
        }
        attrs += &xml::quantity_attributes(
            &v.name,
            v.unit.as_deref(),
            v.display_unit.as_deref(),
            v.min.as_deref(),
            v.max.as_deref(),
        );
        if let Some(s) = start(v) {
            write!(attrs, r#" start="{s}""#).unwrap();
        }
        xml::scalar_variable(
            &mut x,
            &v.name,
            v.vr,
            &v.description,
            &v.causality,
            &v.variability,
            initial,
            &v.ty,
            &attrs,
        );
    }
    writeln!(x, "  </ModelVariables>").unwrap();
    xml::model_structure(&mut x, &outputs, &initial_unknowns);
    writeln!(x, "</fmiModelDescription>").unwrap();
    x
}

/// `<UnitDefinitions>`: the known units the variables use (the same in FMI 2.0 and 3.0).
fn unit_definitions(spec: &Spec, x: &mut String) {
    let used: Vec<Option<&str>> = spec.variables.iter().map(|v| v.unit.as_deref()).collect();
    xml::unit_definitions(x, &used);
}

/// `<LogCategories>` (the same in FMI 2.0 and 3.0).
fn log_categories(spec: &Spec, x: &mut String) {
    let categories = spec.log_categories.iter();
    xml::log_categories(
        x,
        categories.map(|c| (c.name.as_str(), c.description.as_str())),
    );
}

/// Value reference of the FMI 3.0 independent variable `time` (not in `variables.json`:
/// FMI 2.0 has none; `fmi3GetFloat64` reads it, it cannot be set).
const TIME_VR: u32 = 0;

/// The FMI 3.0 co-simulation model description, from the same spec, with the same
/// placeholders as the FMI 2.0 one (`@stepSize@`, `@start:NAME@`). What differs from
/// FMI 2.0: `instantiationToken` for the GUID, typed variable elements (`Float64`,
/// `Boolean`, `Enumeration`, `String` with a `<Start>` child) instead of
/// `ScalarVariable`, `EnumerationType`, the model structure by value reference, and the
/// co-simulation capability flags of FMI 3.0 (no event mode, no early return, the
/// model's sample time as `fixedInternalStepSize`).
fn fmi3_model_description(spec: &Spec, guid: &str, version: &str) -> String {
    let mut x = String::new();
    writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#).unwrap();
    writeln!(
        x,
        r#"<fmiModelDescription fmiVersion="3.0" modelName="{}" instantiationToken="{guid}" description="{}" generationTool="towerwse {version}" version="{version}" variableNamingConvention="flat">"#,
        esc(&spec.model_name),
        esc(&spec.description)
    )
    .unwrap();
    writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{}" canHandleVariableCommunicationStepSize="true" fixedInternalStepSize="{step}" maxOutputDerivativeOrder="0" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" hasEventMode="false" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" providesEvaluateDiscreteStates="false"/>"#,
        spec.model_identifier,
        step = step_size(spec)
    )
    .unwrap();
    unit_definitions(spec, &mut x);
    if !spec.enumerations.is_empty() {
        writeln!(x, "  <TypeDefinitions>").unwrap();
    }
    for (name, e) in &spec.enumerations {
        writeln!(x, r#"    <EnumerationType name="{}">"#, esc(name)).unwrap();
        items(&mut x, e, "      ");
        writeln!(x, "    </EnumerationType>").unwrap();
    }
    if !spec.enumerations.is_empty() {
        writeln!(x, "  </TypeDefinitions>").unwrap();
    }
    log_categories(spec, &mut x);
    writeln!(
        x,
        r#"  <DefaultExperiment startTime="0" stepSize="{}"/>"#,
        step_size(spec)
    )
    .unwrap();
    writeln!(x, "  <ModelVariables>").unwrap();
    // FMI 3.0 wants exactly one independent variable; FMI 2.0 has none.
    assert!(
        spec.variables.iter().all(|v| v.vr != TIME_VR),
        "value reference {TIME_VR} is the FMI 3.0 independent variable `time`"
    );
    assert!(
        spec.variables
            .iter()
            .any(|v| v.unit.as_deref() == Some("s")),
        "the FMI 3.0 `time` needs the unit s among the units used"
    );
    writeln!(
        x,
        r#"    <Float64 name="time" valueReference="{TIME_VR}" description="Simulation time" causality="independent" variability="continuous" unit="s"/>"#
    )
    .unwrap();
    let mut outputs = Vec::new();
    let mut initial_unknowns = Vec::new();
    for v in &spec.variables {
        let (initial, output, unknown) = initial(v);
        if output {
            outputs.push(v.vr);
        }
        if unknown {
            initial_unknowns.push(v.vr);
        }
        let element = match v.ty.as_str() {
            "Real" => "Float64",
            // As the C API reads it (`fmi3GetInt64`, like the enumerations): every
            // Integer of the tables fits.
            "Integer" => "Int64",
            "Boolean" | "Enumeration" | "String" => v.ty.as_str(),
            other => panic!("variable {}: unsupported type {other}", v.name),
        };
        let mut attrs = format!(
            r#"name="{}" valueReference="{}" description="{}" causality="{}" variability="{}"{initial}"#,
            esc(&v.name),
            v.vr,
            esc(&v.description),
            v.causality,
            v.variability
        );
        if let Some(t) = &v.declared_type {
            write!(attrs, r#" declaredType="{}""#, esc(t)).unwrap();
        }
        if let Some(u) = &v.unit {
            write!(attrs, r#" unit="{}""#, esc(u)).unwrap();
        }
        if let Some(u) = &v.display_unit {
            write!(attrs, r#" displayUnit="{}""#, esc(u)).unwrap();
        }
        if let Some(m) = &v.min {
            write!(attrs, r#" min="{m}""#).unwrap();
        }
        if let Some(m) = &v.max {
            write!(attrs, r#" max="{m}""#).unwrap();
        }
        match (element, start(v)) {
            ("String", Some(s)) => {
                writeln!(x, "    <String {attrs}>").unwrap();
                writeln!(x, r#"      <Start value="{s}"/>"#).unwrap();
                writeln!(x, "    </String>").unwrap();
            }
            (_, Some(s)) => writeln!(x, r#"    <{element} {attrs} start="{s}"/>"#).unwrap(),
            (_, None) => writeln!(x, "    <{element} {attrs}/>").unwrap(),
        }
    }
    writeln!(x, "  </ModelVariables>").unwrap();
    writeln!(x, "  <ModelStructure>").unwrap();
    for vr in &outputs {
        writeln!(x, r#"    <Output valueReference="{vr}"/>"#).unwrap();
    }
    for vr in &initial_unknowns {
        writeln!(x, r#"    <InitialUnknown valueReference="{vr}"/>"#).unwrap();
    }
    writeln!(x, "  </ModelStructure>").unwrap();
    writeln!(x, "</fmiModelDescription>").unwrap();
    x
}

/// `ThrustEstimator` -> `thrust_estimator`.
fn snake(name: &str) -> String {
    let mut out = String::new();
    for (i, ch) in name.chars().enumerate() {
        if ch.is_ascii_uppercase() {
            if i > 0 {
                out.push('_');
            }
            out.push(ch.to_ascii_lowercase());
        } else {
            out.push(ch);
        }
    }
    out
}

/// The Rust value kind of a variable: `Real`, `Integer`, `Boolean`, `String`.
fn kind(v: &Var) -> &'static str {
    match v.ty.as_str() {
        "Real" => "Real",
        "Boolean" => "Boolean",
        "String" => "String",
        "Integer" | "Enumeration" => "Integer",
        other => panic!("variable {}: unsupported type {other}", v.name),
    }
}

fn field(v: &Var) -> &str {
    v.field
        .as_deref()
        .unwrap_or_else(|| panic!("variable {}: a {} needs `field`", v.name, v.causality))
}

fn calibration(v: &Var) -> &str {
    v.calibration
        .as_deref()
        .unwrap_or_else(|| panic!("variable {}: a {} needs `calibration`", v.name, v.causality))
}

/// The enumeration module of an Enumeration variable.
fn enum_module(spec: &Spec, v: &Var) -> Option<String> {
    if v.ty != "Enumeration" {
        return None;
    }
    let t = v
        .declared_type
        .as_deref()
        .unwrap_or_else(|| panic!("variable {}: an Enumeration needs declaredType", v.name));
    assert!(
        spec.enumerations.contains_key(t),
        "variable {}: unknown enumeration {t}",
        v.name
    );
    Some(format!("enumerations::{}", snake(t)))
}

fn settable(v: &Var) -> bool {
    matches!(v.causality.as_str(), "input" | "parameter")
}

/// The range a settable variable's values must be in, as a sentence (the setters'
/// error messages).
fn range(spec: &Spec, v: &Var) -> String {
    if enum_module(spec, v).is_some() {
        let e = &spec.enumerations[v.declared_type.as_deref().unwrap()];
        let items: Vec<String> = e
            .items
            .iter()
            .map(|it| format!("{} ({})", it.value, it.name))
            .collect();
        return match items.len() {
            1 => format!("must be {}", items[0]),
            _ => format!(
                "must be {} or {}",
                items[..items.len() - 1].join(", "),
                items[items.len() - 1]
            ),
        };
    }
    let unit = v
        .unit
        .as_deref()
        .filter(|u| *u != "1")
        .map(|u| format!(" {u}"))
        .unwrap_or_default();
    let mut words = Vec::new();
    if v.ty == "Real" {
        words.push("finite".to_string());
    }
    if let Some(m) = &v.min {
        let word = if v.min_exclusive {
            "more than"
        } else {
            "at least"
        };
        words.push(format!("{word} {m}{unit}"));
    }
    if let Some(m) = &v.max {
        let word = if v.max_exclusive {
            "less than"
        } else {
            "at most"
        };
        words.push(format!("{word} {m}{unit}"));
    }
    if words.is_empty() {
        "any value".to_string()
    } else {
        format!("expected {}", words.join(", "))
    }
}

/// The closed range `[lo, hi]` of a type without bounds, as Rust literals (a Real must
/// be finite).
fn bounds_none(ty: &str) -> (String, String) {
    match ty {
        "f64" => ("f64::MIN".into(), "f64::MAX".into()),
        "i32" => ("i32::MIN".into(), "i32::MAX".into()),
        "bool" => ("false".into(), "true".into()),
        other => panic!("no bounds for {other}"),
    }
}

/// The closed range `[lo, hi]` a settable variable's values must be in, as Rust literals
/// of type `ty`: an exclusive bound becomes the next representable value inside it (for
/// a Real, `x > m` is `x >= m.next_up()` exactly), an enumeration the span of its items
/// (which must be consecutive).
fn bounds(spec: &Spec, v: &Var, ty: &str) -> (String, String) {
    if enum_module(spec, v).is_some() {
        let e = &spec.enumerations[v.declared_type.as_deref().unwrap()];
        let mut values: Vec<i64> = e.items.iter().map(|i| i.value).collect();
        values.sort_unstable();
        assert!(
            values.windows(2).all(|w| w[1] == w[0] + 1),
            "variable {}: the items of an enumeration must have consecutive values (the setter checks a range)",
            v.name
        );
        return (values[0].to_string(), values[values.len() - 1].to_string());
    }
    let (mut lo, mut hi) = bounds_none(ty);
    let num = |s: &str| -> f64 {
        s.parse()
            .unwrap_or_else(|_| panic!("variable {}: bound `{s}` is not a number", v.name))
    };
    match ty {
        "f64" => {
            if let Some(m) = &v.min {
                let x = num(m);
                lo = format!("{:?}", if v.min_exclusive { x.next_up() } else { x });
            }
            if let Some(m) = &v.max {
                let x = num(m);
                hi = format!("{:?}", if v.max_exclusive { x.next_down() } else { x });
            }
        }
        "i32" => {
            if let Some(m) = &v.min {
                let x = num(m) as i64 + i64::from(v.min_exclusive);
                lo = x.to_string();
            }
            if let Some(m) = &v.max {
                let x = num(m) as i64 - i64::from(v.max_exclusive);
                hi = x.to_string();
            }
        }
        _ => assert!(
            v.min.is_none() && v.max.is_none(),
            "variable {}: a {ty} has no bounds",
            v.name
        ),
    }
    (lo, hi)
}

/// The Rust expression that reads a variable from `v: &View`.
fn getter(spec: &Spec, m: &Model, v: &Var) -> String {
    let raw = match (v.causality.as_str(), &v.calibration) {
        ("input", _) => format!("v.inputs.{}", field(v)),
        ("output", _) => format!("v.{}.{}", m.outputs, field(v)),
        ("parameter", Some(c)) => format!(
            "v.{}.{}.unwrap_or(v.calibration.{c})",
            m.parameters,
            field(v)
        ),
        ("parameter", None) => format!("v.{}.{}", m.parameters, field(v)),
        ("calculatedParameter", _) => format!("v.calibration.{}", calibration(v)),
        (other, _) => panic!("variable {}: unsupported causality {other}", v.name),
    };
    match enum_module(spec, v) {
        Some(e) => format!("{e}::value({raw})"),
        None => raw,
    }
}

/// The Rust statement that writes `x` into `s: &mut Settable`.
fn setter(spec: &Spec, m: &Model, v: &Var) -> String {
    let target = match v.causality.as_str() {
        "input" => format!("s.inputs.{}", field(v)),
        "parameter" => format!("s.{}.{}", m.parameters, field(v)),
        _ => unreachable!("only inputs and parameters are settable"),
    };
    // A parameter over the calibration is an override: `Some` once set.
    let wrap = |x: &str| match (v.causality.as_str(), &v.calibration) {
        ("parameter", Some(_)) => format!("Some({x})"),
        _ => x.to_string(),
    };
    match enum_module(spec, v) {
        Some(e) => format!(
            "if let Some(e) = {e}::from_value(x) {{ {target} = {} }}",
            wrap("e")
        ),
        None => format!("{target} = {}", wrap("x")),
    }
}

/// `$OUT_DIR/variables.rs`: value references, the table, the accessors.
fn rust_table(spec: &Spec, m: &Model, guid: &str, layout: u64) -> String {
    let mut rs = String::new();
    let w = &mut rs;
    writeln!(w, "// Generated by build.rs from {}: do not edit.", m.json).unwrap();
    writeln!(w, "/// GUID of this build's model description.").unwrap();
    writeln!(w, "pub const GUID: &str = \"{guid}\";").unwrap();
    writeln!(
        w,
        "/// Hash of the variable table: the layout of serialised states."
    )
    .unwrap();
    writeln!(w, "pub const LAYOUT: u64 = {layout:#x};").unwrap();
    writeln!(
        w,
        "/// Value reference of FMI 3.0's independent variable `time` [s] (read-only; not in\n/// [`VARIABLES`]: FMI 2.0 has no such variable)."
    )
    .unwrap();
    writeln!(w, "pub const TIME_VR: u32 = {TIME_VR};").unwrap();
    writeln!(
        w,
        "/// The FMU's model identifier (name of the shared library)."
    )
    .unwrap();
    writeln!(
        w,
        "pub const MODEL_IDENTIFIER: &str = \"{}\";",
        spec.model_identifier
    )
    .unwrap();
    writeln!(
        w,
        "/// The model's `modelName`.\npub const MODEL_NAME: &str = {:?};",
        spec.model_name
    )
    .unwrap();
    if let Some(h) = &spec.step_size {
        let h: f64 = h.parse().expect("stepSize is a number");
        writeln!(
            w,
            "/// `DefaultExperiment/@stepSize` [s].\npub const DEFAULT_STEP_SIZE_S: f64 = {h:?};"
        )
        .unwrap();
    }
    writeln!(w, "/// Log categories, in the model description's order.").unwrap();
    let cats: Vec<String> = spec
        .log_categories
        .iter()
        .map(|c| format!("{:?}", c.name))
        .collect();
    writeln!(w, "pub const CATEGORIES: &[&str] = &[{}];", cats.join(", ")).unwrap();
    writeln!(w, "/// Value references.").unwrap();
    writeln!(w, "pub mod vr {{").unwrap();
    for v in &spec.variables {
        writeln!(w, "    /// `{}`: {}", v.name, v.description).unwrap();
        writeln!(
            w,
            "    pub const {}: u32 = {};",
            v.name.to_uppercase(),
            v.vr
        )
        .unwrap();
    }
    writeln!(w, "}}").unwrap();

    let mut seen = std::collections::BTreeSet::new();
    for v in &spec.variables {
        assert!(
            seen.insert(v.vr),
            "variable {}: value reference {} is used twice",
            v.name,
            v.vr
        );
        if v.ty == "String" {
            assert_eq!(
                v.name, "calibration",
                "the only String variable is `calibration` (it loads a file)"
            );
        }
        assert!(
            v.vr != TIME_VR,
            "variable {}: value reference {TIME_VR} is the FMI 3.0 independent variable `time`",
            v.name
        );
    }

    writeln!(
        w,
        "/// Every variable of the model description, in its order."
    )
    .unwrap();
    writeln!(w, "pub const VARIABLES: &[Variable] = &[").unwrap();
    for v in &spec.variables {
        let causality = match v.causality.as_str() {
            "input" => "Input",
            "output" => "Output",
            "parameter" => "Parameter",
            "calculatedParameter" => "CalculatedParameter",
            other => panic!("variable {}: unsupported causality {other}", v.name),
        };
        let range = if settable(v) && v.ty != "String" {
            range(spec, v)
        } else {
            String::new()
        };
        let cal = match &v.calibration {
            Some(c) => format!("Some({c:?})"),
            None => "None".into(),
        };
        writeln!(
            w,
            "    Variable {{ name: {:?}, vr: {}, kind: Kind::{}, causality: Causality::{causality}, range: {range:?}, calibration_field: {cal}, start_from_calibration: {} }},",
            v.name,
            v.vr,
            kind(v),
            v.start.as_deref() == Some("from-calibration")
        )
        .unwrap();
    }
    writeln!(w, "];").unwrap();

    writeln!(w, "/// The index in [`VARIABLES`] of a value reference.").unwrap();
    writeln!(
        w,
        "#[inline]\npub const fn index(vr: u32) -> Option<usize> {{"
    )
    .unwrap();
    writeln!(w, "    match vr {{").unwrap();
    for (i, v) in spec.variables.iter().enumerate() {
        writeln!(w, "        {} => Some({i}),", v.vr).unwrap();
    }
    writeln!(w, "        _ => None,").unwrap();
    writeln!(w, "    }}\n}}").unwrap();
    writeln!(
        w,
        "/// Look a variable up by value reference and base type.\n#[inline]\npub fn by_vr(vr: u32, kind: Kind) -> Option<&'static Variable> {{\n    index(vr).map(|i| &VARIABLES[i]).filter(|v| v.kind == kind)\n}}"
    )
    .unwrap();
    if m.parameter_defaults {
        writeln!(w, "impl Default for Parameters {{\n    /// The start values of {}.\n    fn default() -> Self {{\n        Parameters {{", m.json).unwrap();
        for v in spec.variables.iter().filter(|v| v.causality == "parameter") {
            let s = v
                .start
                .as_deref()
                .unwrap_or_else(|| panic!("parameter {} needs a start", v.name));
            let x = if v.ty == "Real" {
                format!("{:?}", s.parse::<f64>().expect("a number"))
            } else {
                format!("{}", s.parse::<i32>().expect("an integer"))
            };
            writeln!(w, "            {}: {x},", field(v)).unwrap();
        }
        writeln!(w, "        }}\n    }}\n}}").unwrap();
    }

    // The slot tables per value kind, indexed by value reference.
    writeln!(
        w,
        "/// This model's accessors: for each value type, the slot of each value reference\n/// (which field it reads and writes, the range a set value must be in).\n#[derive(Debug, Clone, Copy)]\npub struct Table;"
    )
    .unwrap();
    writeln!(
        w,
        "impl crate::fmu::variables::Accessors for Table {{\n    type View<'a> = View<'a>;\n    type Settable<'a> = Settable<'a>;"
    )
    .unwrap();
    for (k, ty, konst) in [
        ("Real", "f64", "REAL"),
        ("Integer", "i32", "INTEGER"),
        ("Boolean", "bool", "BOOLEAN"),
    ] {
        let vars: Vec<(usize, &Var)> = spec
            .variables
            .iter()
            .enumerate()
            .filter(|(_, v)| kind(v) == k)
            .collect();
        let len = vars
            .iter()
            .map(|(_, v)| v.vr as usize + 1)
            .max()
            .unwrap_or(0);
        writeln!(
            w,
            "    const {konst}: &'static [Option<crate::fmu::variables::Slot<{ty}, Table>>] = &["
        )
        .unwrap();
        for r in 0..len {
            let Some(&(i, v)) = vars.iter().find(|(_, v)| v.vr as usize == r) else {
                writeln!(w, "        None,").unwrap();
                continue;
            };
            let (set, lo, hi) = if settable(v) {
                let (lo, hi) = bounds(spec, v, ty);
                (format!("Some(|s, x| {})", setter(spec, m, v)), lo, hi)
            } else {
                let (lo, hi) = bounds_none(ty);
                ("None".to_string(), lo, hi)
            };
            writeln!(
                w,
                "        // `{}` (value reference {r})\n        Some(crate::fmu::variables::Slot {{ var: &VARIABLES[{i}], get: |v| {}, set: {set}, lo: {lo}, hi: {hi} }}),",
                v.name,
                getter(spec, m, v)
            )
            .unwrap();
        }
        writeln!(w, "    ];").unwrap();
    }
    writeln!(w, "}}").unwrap();

    // Enumerations.
    writeln!(
        w,
        "/// The model description's enumerations and the Rust enums they map to."
    )
    .unwrap();
    writeln!(w, "pub mod enumerations {{").unwrap();
    for (name, e) in &spec.enumerations {
        let t = &e.rust_type;
        writeln!(w, "    /// `{name}` <-> [`{t}`].").unwrap();
        writeln!(w, "    pub mod {} {{", snake(name)).unwrap();
        writeln!(w, "        /// Items: name and value.").unwrap();
        let items: Vec<String> = e
            .items
            .iter()
            .map(|i| format!("({:?}, {})", i.name, i.value))
            .collect();
        writeln!(
            w,
            "        pub const ITEMS: &[(&str, i32)] = &[{}];",
            items.join(", ")
        )
        .unwrap();
        writeln!(w, "        /// The item of a value.").unwrap();
        writeln!(w, "        pub fn from_value(x: i32) -> Option<{t}> {{").unwrap();
        writeln!(w, "            match x {{").unwrap();
        for i in &e.items {
            writeln!(w, "                {} => Some({t}::{}),", i.value, i.rust).unwrap();
        }
        writeln!(w, "                _ => None,\n            }}\n        }}").unwrap();
        writeln!(w, "        /// The value of an item.").unwrap();
        writeln!(w, "        pub fn value(x: {t}) -> i32 {{").unwrap();
        writeln!(w, "            match x {{").unwrap();
        for i in &e.items {
            writeln!(w, "                {t}::{} => {},", i.rust, i.value).unwrap();
        }
        writeln!(w, "            }}\n        }}\n    }}").unwrap();
    }
    writeln!(w, "}}").unwrap();
    rs
}

/// `$OUT_DIR/snapshot_fields.rs`: the settable variables in a serialised state.
fn snapshot_code(spec: &Spec, m: &Model) -> String {
    let mut enc = String::new();
    let mut dec = String::new();
    for v in spec
        .variables
        .iter()
        .filter(|v| settable(v) && v.ty != "String")
    {
        let e = enum_module(spec, v);
        match (v.causality.as_str(), v.ty.as_str()) {
            ("input", "Real") => {
                writeln!(enc, "    put_f64(b, i.{});", field(v)).unwrap();
                writeln!(dec, "    i.{} = r.f64()?;", field(v)).unwrap();
            }
            ("parameter", "Real") => {
                writeln!(enc, "    put_opt_f64(b, o.{});", field(v)).unwrap();
                writeln!(dec, "    o.{} = r.opt_f64()?;", field(v)).unwrap();
            }
            ("parameter", "Enumeration") => {
                let m = e.unwrap();
                writeln!(enc, "    put_opt_i32(b, o.{}.map({m}::value));", field(v)).unwrap();
                writeln!(
                    dec,
                    "    o.{f} = match r.opt_i32()? {{ None => None, Some(x) => Some({m}::from_value(x).ok_or(SnapshotError::Value {{ name: {n:?}, value: x }})?) }};",
                    f = field(v),
                    n = v.name
                )
                .unwrap();
            }
            (c, t) => panic!(
                "variable {}: a {t} {c} is not supported in saved states yet (add it to build.rs's snapshot_code)",
                v.name
            ),
        }
    }
    format!(
        "// Generated by build.rs from {}: do not edit.\n\
         use crate::fmu::variables::enumerations;\n\
         /// Write the inputs and the parameters' overrides, in the table's order.\n\
         fn encode_settable(i: &Measurements, o: &Overrides, b: &mut Vec<u8>) {{\n{enc}}}\n\
         /// Read what [`encode_settable`] wrote.\n\
         fn decode_settable(r: &mut Reader<'_>) -> Result<(Measurements, Overrides), SnapshotError> {{\n\
         \x20   let mut i = Measurements::default();\n\
         \x20   let mut o = Overrides::default();\n{dec}\
         \x20   Ok((i, o))\n}}\n",
        m.json
    )
}
