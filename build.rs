//! Generates, from `modelDescription/variables.json` (the single source of truth):
//! - `$OUT_DIR/variables.rs`: value references, the variable table and the GUID;
//! - `$OUT_DIR/modelDescription.xml.in`: the model description, with `@stepSize@` and
//!   `@start:NAME@` placeholders that `towerwse build-fmu` fills from the calibration.

use serde::Deserialize;
use std::fmt::Write as _;
use std::path::PathBuf;

#[derive(Deserialize)]
#[serde(rename_all = "camelCase")]
struct Spec {
    #[serde(rename = "_comment")]
    _comment: String,
    model_name: String,
    model_identifier: String,
    description: String,
    variables: Vec<Var>,
    enumerations: std::collections::BTreeMap<String, Vec<Item>>,
}

#[derive(Deserialize)]
struct Item {
    name: String,
    value: i64,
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
    unit: Option<String>,
    display_unit: Option<String>,
    declared_type: Option<String>,
    start: Option<String>,
    min: Option<String>,
    max: Option<String>,
    description: String,
}

/// A unit: name, base-unit exponents, display units (name, factor).
type Unit = (&'static str, &'static str, &'static [(&'static str, f64)]);

/// Known units.
const UNITS: &[Unit] = &[
    ("1", "", &[]),
    ("m", r#"m="1""#, &[]),
    ("m/s", r#"m="1" s="-1""#, &[]),
    ("N", r#"kg="1" m="1" s="-2""#, &[]),
    ("N2/s", r#"kg="2" m="2" s="-5""#, &[]),
    ("rad", r#"rad="1""#, &[("deg", 57.29577951308232)]),
    ("rad/s", r#"s="-1" rad="1""#, &[("rpm", 9.549296585513721)]),
    ("kg/m3", r#"kg="1" m="-3""#, &[]),
    ("s", r#"s="1""#, &[]),
];

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// FNV-1a, 64 bit, with a seed.
fn fnv(seed: u64, bytes: &[u8]) -> u64 {
    let mut h = 0xcbf29ce484222325u64 ^ seed;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x100000001b3);
    }
    h
}

fn main() {
    let src = PathBuf::from("modelDescription/variables.json");
    println!("cargo:rerun-if-changed={}", src.display());
    println!("cargo:rerun-if-changed=build.rs");
    let text = std::fs::read_to_string(&src).expect("modelDescription/variables.json is readable");
    let spec: Spec = serde_json::from_str(&text).expect("modelDescription/variables.json is valid");
    let version = std::env::var("CARGO_PKG_VERSION").unwrap_or_default();

    let key = format!("{text}{version}");
    let (h1, h2) = (fnv(1, key.as_bytes()), fnv(2, key.as_bytes()));
    let guid = format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        h1 >> 32,
        (h1 >> 16) & 0xffff,
        h1 & 0xffff,
        h2 >> 48,
        h2 & 0xffff_ffff_ffff
    );

    // Value references and the table.
    let mut rs = String::new();
    writeln!(rs, "/// GUID of this build's model description.").unwrap();
    writeln!(rs, "pub const GUID: &str = \"{guid}\";").unwrap();
    writeln!(
        rs,
        "/// The FMU's model identifier (name of the shared library)."
    )
    .unwrap();
    writeln!(
        rs,
        "pub const MODEL_IDENTIFIER: &str = \"{}\";",
        spec.model_identifier
    )
    .unwrap();
    writeln!(rs, "/// Value references.").unwrap();
    writeln!(rs, "pub mod vr {{").unwrap();
    for v in &spec.variables {
        writeln!(rs, "    /// `{}`: {}", v.name, v.description).unwrap();
        writeln!(
            rs,
            "    pub const {}: u32 = {};",
            v.name.to_uppercase(),
            v.vr
        )
        .unwrap();
    }
    writeln!(rs, "}}").unwrap();
    writeln!(
        rs,
        "/// Every variable of the model description, in its order."
    )
    .unwrap();
    writeln!(rs, "pub const VARIABLES: &[Variable] = &[").unwrap();
    for v in &spec.variables {
        let kind = match v.ty.as_str() {
            "Real" => "Real",
            "Boolean" => "Boolean",
            "String" => "String",
            "Integer" | "Enumeration" => "Integer",
            other => panic!("variable {}: unsupported type {other}", v.name),
        };
        let causality = match v.causality.as_str() {
            "input" => "Input",
            "output" => "Output",
            "parameter" => "Parameter",
            "calculatedParameter" => "CalculatedParameter",
            other => panic!("variable {}: unsupported causality {other}", v.name),
        };
        writeln!(
            rs,
            "    Variable {{ name: \"{}\", vr: {}, kind: Kind::{kind}, causality: Causality::{causality} }},",
            v.name, v.vr
        )
        .unwrap();
    }
    writeln!(rs, "];").unwrap();

    // The model description.
    let mut x = String::new();
    writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#).unwrap();
    writeln!(
        x,
        r#"<fmiModelDescription fmiVersion="2.0" modelName="{}" guid="{guid}" description="{}" generationTool="towerwse {version}" version="{version}" variableNamingConvention="flat" numberOfEventIndicators="0">"#,
        esc(&spec.model_name),
        esc(&spec.description)
    )
    .unwrap();
    writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{}" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>"#,
        spec.model_identifier
    )
    .unwrap();
    writeln!(x, "  <UnitDefinitions>").unwrap();
    for (name, base, displays) in UNITS {
        if !spec
            .variables
            .iter()
            .any(|v| v.unit.as_deref() == Some(name))
        {
            continue;
        }
        writeln!(x, r#"    <Unit name="{}">"#, esc(name)).unwrap();
        writeln!(x, "      <BaseUnit {base}/>").unwrap();
        for (d, f) in *displays {
            writeln!(x, r#"      <DisplayUnit name="{d}" factor="{f}"/>"#).unwrap();
        }
        writeln!(x, "    </Unit>").unwrap();
    }
    writeln!(x, "  </UnitDefinitions>").unwrap();
    writeln!(x, "  <TypeDefinitions>").unwrap();
    for (name, items) in &spec.enumerations {
        writeln!(x, r#"    <SimpleType name="{}">"#, esc(name)).unwrap();
        writeln!(x, "      <Enumeration>").unwrap();
        for it in items {
            writeln!(
                x,
                r#"        <Item name="{}" value="{}" description="{}"/>"#,
                esc(&it.name),
                it.value,
                esc(&it.description)
            )
            .unwrap();
        }
        writeln!(x, "      </Enumeration>").unwrap();
        writeln!(x, "    </SimpleType>").unwrap();
    }
    writeln!(x, "  </TypeDefinitions>").unwrap();
    writeln!(x, "  <LogCategories>").unwrap();
    for (c, d) in [
        (
            "logEvents",
            "Initialisation, resets, state save and restore",
        ),
        ("logStatusWarning", "Calls that return fmi2Warning"),
        ("logStatusDiscard", "Calls that return fmi2Discard"),
        ("logStatusError", "Calls that return fmi2Error"),
        ("logStatusFatal", "Calls that return fmi2Fatal"),
        ("logAll", "Everything"),
    ] {
        writeln!(x, r#"    <Category name="{c}" description="{d}"/>"#).unwrap();
    }
    writeln!(x, "  </LogCategories>").unwrap();
    writeln!(
        x,
        r#"  <DefaultExperiment startTime="0" stepSize="@stepSize@"/>"#
    )
    .unwrap();
    writeln!(x, "  <ModelVariables>").unwrap();
    let mut outputs = Vec::new();
    let mut initial_unknowns = Vec::new();
    for (i, v) in spec.variables.iter().enumerate() {
        let index = i + 1;
        let initial = match v.causality.as_str() {
            "output" => {
                outputs.push(index);
                initial_unknowns.push(index);
                r#" initial="calculated""#
            }
            "calculatedParameter" => {
                initial_unknowns.push(index);
                r#" initial="calculated""#
            }
            "parameter" => r#" initial="exact""#,
            _ => "",
        };
        writeln!(
            x,
            r#"    <ScalarVariable name="{}" valueReference="{}" description="{}" causality="{}" variability="{}"{initial}>"#,
            esc(&v.name),
            v.vr,
            esc(&v.description),
            v.causality,
            v.variability
        )
        .unwrap();
        let mut attrs = String::new();
        if let Some(t) = &v.declared_type {
            write!(attrs, r#" declaredType="{}""#, esc(t)).unwrap();
        }
        if let Some(u) = &v.unit {
            assert!(
                UNITS.iter().any(|(n, _, _)| n == u),
                "variable {}: unknown unit {u}",
                v.name
            );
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
        match v.start.as_deref() {
            Some("from-calibration") => write!(attrs, r#" start="@start:{}@""#, v.name).unwrap(),
            Some(s) => write!(attrs, r#" start="{}""#, esc(s)).unwrap(),
            None => {}
        }
        writeln!(x, "      <{}{attrs}/>", v.ty).unwrap();
        writeln!(x, "    </ScalarVariable>").unwrap();
    }
    writeln!(x, "  </ModelVariables>").unwrap();
    writeln!(x, "  <ModelStructure>").unwrap();
    writeln!(x, "    <Outputs>").unwrap();
    for i in &outputs {
        writeln!(x, r#"      <Unknown index="{i}"/>"#).unwrap();
    }
    writeln!(x, "    </Outputs>").unwrap();
    writeln!(x, "    <InitialUnknowns>").unwrap();
    for i in &initial_unknowns {
        writeln!(x, r#"      <Unknown index="{i}"/>"#).unwrap();
    }
    writeln!(x, "    </InitialUnknowns>").unwrap();
    writeln!(x, "  </ModelStructure>").unwrap();
    writeln!(x, "</fmiModelDescription>").unwrap();

    let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    std::fs::write(out.join("variables.rs"), rs).expect("OUT_DIR is writable");
    std::fs::write(out.join("modelDescription.xml.in"), x).expect("OUT_DIR is writable");
}
