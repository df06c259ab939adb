//! The plant FMU's generated code, from `modelDescription/plant.json` (its single source
//! of truth):
//! - `$OUT_DIR/plant_variables.rs`: GUID, value references, the variable table, the
//!   parameters' defaults and the accessors (included by `src/fmu/plant/variables.rs`);
//! - `$OUT_DIR/plant_modelDescription.xml`: the model description, complete.

use super::xml::{self, esc, fnv};
use serde::Deserialize;
use std::fmt::Write as _;
use std::path::Path;

#[derive(Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
struct Spec {
    #[serde(rename = "_comment")]
    _comment: String,
    model_name: String,
    model_identifier: String,
    description: String,
    step_size: String,
    variables: Vec<Var>,
    log_categories: Vec<Category>,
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
    /// The field of `Outputs` (output) or `Parameters` (parameter).
    field: String,
    unit: Option<String>,
    display_unit: Option<String>,
    start: Option<String>,
    min: Option<String>,
    max: Option<String>,
    #[serde(default)]
    min_exclusive: bool,
    #[serde(default)]
    max_exclusive: bool,
    description: String,
}

/// Generate both files into `out`.
pub fn generate(out: &Path) {
    let src = Path::new("modelDescription/plant.json");
    println!("cargo:rerun-if-changed={}", src.display());
    println!("cargo:rerun-if-changed=build/plant.rs");
    let text = std::fs::read_to_string(src).expect("modelDescription/plant.json is readable");
    let spec: Spec = serde_json::from_str(&text).expect("modelDescription/plant.json is valid");
    let version = std::env::var("CARGO_PKG_VERSION").unwrap_or_default();
    let guid = xml::guid((11, 12), &format!("plant{text}{version}"));
    for v in &spec.variables {
        assert!(
            matches!(v.ty.as_str(), "Real" | "Integer"),
            "plant variable {}: type {} (Real or Integer)",
            v.name,
            v.ty
        );
        assert!(
            matches!(v.causality.as_str(), "output" | "parameter"),
            "plant variable {}: causality {} (output or parameter)",
            v.name,
            v.causality
        );
        assert!(
            v.causality != "parameter" || v.start.is_some(),
            "plant parameter {} needs a start",
            v.name
        );
    }
    std::fs::write(
        out.join("plant_variables.rs"),
        rust(&spec, &guid, fnv(13, text.as_bytes())),
    )
    .expect("OUT_DIR is writable");
    std::fs::write(
        out.join("plant_modelDescription.xml"),
        xml(&spec, &guid, &version),
    )
    .expect("OUT_DIR is writable");
}

fn rust_ty(v: &Var) -> &'static str {
    if v.ty == "Real" {
        "f64"
    } else {
        "i32"
    }
}

fn literal(v: &Var, s: &str) -> String {
    if v.ty == "Real" {
        let x: f64 = s.parse().expect("a number");
        format!("{x:?}_f64")
    } else {
        let x: i32 = s.parse().expect("an integer");
        format!("{x}_i32")
    }
}

/// The range check of a parameter, and its sentence.
fn range(v: &Var) -> (String, String) {
    let mut cond = if v.ty == "Real" {
        vec!["x.is_finite()".to_string()]
    } else {
        vec![]
    };
    let unit = v
        .unit
        .as_deref()
        .filter(|u| *u != "1")
        .map(|u| format!(" {u}"))
        .unwrap_or_default();
    let mut words = Vec::new();
    if let Some(m) = &v.min {
        let op = if v.min_exclusive { ">" } else { ">=" };
        cond.push(format!("x {op} {}", literal(v, m)));
        words.push(format!(
            "{} {m}{unit}",
            if v.min_exclusive {
                "more than"
            } else {
                "at least"
            }
        ));
    }
    if let Some(m) = &v.max {
        let op = if v.max_exclusive { "<" } else { "<=" };
        cond.push(format!("x {op} {}", literal(v, m)));
        words.push(format!(
            "{} {m}{unit}",
            if v.max_exclusive {
                "less than"
            } else {
                "at most"
            }
        ));
    }
    if v.ty == "Real" {
        words.insert(0, "finite".into());
    }
    let sentence = if words.is_empty() {
        "any value".to_string()
    } else {
        format!("expected {}", words.join(", "))
    };
    let cond = if cond.is_empty() {
        "true".to_string()
    } else {
        cond.join(" && ")
    };
    (cond, sentence)
}

fn rust(spec: &Spec, guid: &str, layout: u64) -> String {
    let mut w = String::new();
    writeln!(w, "/// The plant FMU's GUID (a hash of plant.json and the crate version).\npub const GUID: &str = \"{guid}\";").unwrap();
    writeln!(w, "/// The plant FMU's `modelIdentifier` (the name of its binary).\npub const MODEL_IDENTIFIER: &str = \"{}\";", spec.model_identifier).unwrap();
    writeln!(
        w,
        "/// The plant FMU's `modelName`.\npub const MODEL_NAME: &str = \"{}\";",
        spec.model_name
    )
    .unwrap();
    let step: f64 = spec.step_size.parse().expect("stepSize is a number");
    writeln!(
        w,
        "/// `DefaultExperiment/@stepSize` [s].\npub const DEFAULT_STEP_SIZE_S: f64 = {step:?};"
    )
    .unwrap();
    writeln!(w, "/// Hash of plant.json: serialised states of another layout are refused.\npub const LAYOUT: u64 = {layout:#x};").unwrap();
    let cats: Vec<String> = spec
        .log_categories
        .iter()
        .map(|c| format!("{:?}", c.name))
        .collect();
    writeln!(
        w,
        "/// Log categories.\npub const CATEGORIES: [&str; {}] = [{}];",
        cats.len(),
        cats.join(", ")
    )
    .unwrap();
    writeln!(w, "/// Value references.\npub mod vr {{").unwrap();
    for v in &spec.variables {
        writeln!(
            w,
            "    /// `{}`.\n    pub const {}: u32 = {};",
            v.name,
            v.name.to_uppercase(),
            v.vr
        )
        .unwrap();
    }
    writeln!(w, "}}").unwrap();
    writeln!(
        w,
        "/// Every variable, in model-description order.\npub static VARIABLES: [Variable; {}] = [",
        spec.variables.len()
    )
    .unwrap();
    for v in &spec.variables {
        let (_, sentence) = range(v);
        writeln!(
            w,
            "    Variable {{ name: {:?}, vr: {}, kind: Kind::{}, causality: Causality::{}, range: {:?}, calibration_field: None, start_from_calibration: false }},",
            v.name,
            v.vr,
            v.ty,
            if v.causality == "output" { "Output" } else { "Parameter" },
            if v.causality == "parameter" { sentence } else { String::new() }
        )
        .unwrap();
    }
    writeln!(w, "];").unwrap();
    writeln!(w, "/// Position of a value reference in [`VARIABLES`].\npub const fn index(vr: u32) -> Option<usize> {{\n    match vr {{").unwrap();
    for (i, v) in spec.variables.iter().enumerate() {
        writeln!(w, "        {} => Some({i}),", v.vr).unwrap();
    }
    writeln!(w, "        _ => None,\n    }}\n}}").unwrap();
    // Defaults.
    writeln!(w, "impl Default for Parameters {{\n    /// The start values of plant.json.\n    fn default() -> Self {{\n        Parameters {{").unwrap();
    for v in spec.variables.iter().filter(|v| v.causality == "parameter") {
        let s = v.start.as_deref().expect("checked");
        writeln!(w, "            {}: {},", v.field, literal(v, s)).unwrap();
    }
    writeln!(w, "        }}\n    }}\n}}").unwrap();
    for (ty, lower) in [("f64", "real"), ("i32", "integer")] {
        let of_ty: Vec<&Var> = spec.variables.iter().filter(|v| rust_ty(v) == ty).collect();
        writeln!(w, "/// Read a {lower} variable.\n#[allow(clippy::match_single_binding)]\npub fn get_{lower}(o: &Outputs, p: &Parameters, vr: u32) -> Option<{ty}> {{\n    let _ = (o, p);\n    match vr {{").unwrap();
        for v in &of_ty {
            let src = if v.causality == "output" { "o" } else { "p" };
            writeln!(w, "        {} => Some({src}.{}),", v.vr, v.field).unwrap();
        }
        writeln!(w, "        _ => None,\n    }}\n}}").unwrap();
        writeln!(w, "/// Check a value for {lower} parameter `vr`; `Err` is the allowed range.\n#[allow(clippy::match_single_binding, clippy::manual_range_contains)]\npub fn check_{lower}(vr: u32, x: {ty}) -> Result<(), &'static str> {{\n    let _ = x;\n    match vr {{").unwrap();
        for v in of_ty.iter().filter(|v| v.causality == "parameter") {
            let (cond, sentence) = range(v);
            writeln!(
                w,
                "        {} => if {cond} {{ Ok(()) }} else {{ Err({sentence:?}) }},",
                v.vr
            )
            .unwrap();
        }
        writeln!(w, "        _ => Ok(()),\n    }}\n}}").unwrap();
        writeln!(w, "/// Write a checked value into {lower} parameter `vr`.\n#[allow(clippy::match_single_binding)]\npub fn set_{lower}(p: &mut Parameters, vr: u32, x: {ty}) {{\n    let _ = (&p, x);\n    match vr {{").unwrap();
        for v in of_ty.iter().filter(|v| v.causality == "parameter") {
            writeln!(w, "        {} => p.{} = x,", v.vr, v.field).unwrap();
        }
        writeln!(w, "        _ => {{}}\n    }}\n}}").unwrap();
    }
    w
}

fn xml(spec: &Spec, guid: &str, version: &str) -> String {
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
    let used: Vec<Option<&str>> = spec.variables.iter().map(|v| v.unit.as_deref()).collect();
    xml::unit_definitions(&mut x, &used);
    let categories = spec.log_categories.iter();
    xml::log_categories(
        &mut x,
        categories.map(|c| (c.name.as_str(), c.description.as_str())),
    );
    writeln!(
        x,
        r#"  <DefaultExperiment startTime="0" stepSize="{}"/>"#,
        spec.step_size
    )
    .unwrap();
    writeln!(x, "  <ModelVariables>").unwrap();
    let mut outputs = Vec::new();
    for (i, v) in spec.variables.iter().enumerate() {
        let initial = if v.causality == "output" {
            outputs.push(i + 1);
            r#" initial="calculated""#
        } else {
            r#" initial="exact""#
        };
        let mut attrs = xml::quantity_attributes(
            &format!("plant {}", v.name),
            v.unit.as_deref(),
            v.display_unit.as_deref(),
            v.min.as_deref(),
            v.max.as_deref(),
        );
        if let Some(s) = &v.start {
            write!(attrs, r#" start="{}""#, esc(s)).unwrap();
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
    xml::model_structure(&mut x, &outputs, &outputs);
    writeln!(x, "</fmiModelDescription>").unwrap();
    x
}
