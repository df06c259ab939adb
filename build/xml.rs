//! What the estimator's and the plant's model-description generators share: XML
//! escaping, the GUID hash, the known units, and the FMI 2.0 elements both write the
//! same way (header and capabilities, unit definitions, log categories, the attributes
//! of a variable's type element, the model structure).

use std::fmt::Write as _;

/// A unit: name, base-unit exponents, display units (name, factor).
pub type Unit = (&'static str, &'static str, &'static [(&'static str, f64)]);

/// Known units.
pub const UNITS: &[Unit] = &[
    ("1", "", &[]),
    ("m", r#"m="1""#, &[]),
    ("m/s", r#"m="1" s="-1""#, &[]),
    ("m/s2", r#"m="1" s="-2""#, &[]),
    ("N.m", r#"kg="1" m="2" s="-2""#, &[]),
    ("N", r#"kg="1" m="1" s="-2""#, &[]),
    ("N2/s", r#"kg="2" m="2" s="-5""#, &[]),
    ("rad", r#"rad="1""#, &[("deg", 57.29577951308232)]),
    ("rad/s", r#"s="-1" rad="1""#, &[("rpm", 9.549296585513721)]),
    ("kg/m3", r#"kg="1" m="-3""#, &[]),
    ("s", r#"s="1""#, &[]),
];

/// `s` escaped for an XML attribute.
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// FNV-1a, 64 bit, with a seed.
pub fn fnv(seed: u64, bytes: &[u8]) -> u64 {
    let mut h = 0xcbf29ce484222325u64 ^ seed;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x100000001b3);
    }
    h
}

/// A GUID in registry form, hashed from `key` with the seeds `seeds`.
pub fn guid(seeds: (u64, u64), key: &str) -> String {
    let (h1, h2) = (fnv(seeds.0, key.as_bytes()), fnv(seeds.1, key.as_bytes()));
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        h1 >> 32,
        (h1 >> 16) & 0xffff,
        h1 & 0xffff,
        h2 >> 48,
        h2 & 0xffff_ffff_ffff
    )
}

/// The identity of a model: what its header says.
pub struct Model<'a> {
    /// `modelName`.
    pub name: &'a str,
    /// `modelIdentifier` (the binary's name).
    pub identifier: &'a str,
    /// `description`.
    pub description: &'a str,
    /// The GUID.
    pub guid: &'a str,
    /// The crate version (`version`, `generationTool`).
    pub version: &'a str,
}

/// The XML declaration, `<fmiModelDescription>` and the co-simulation capabilities
/// (both FMUs: one fixed step, state save and restore, no memory callbacks).
pub fn fmi2_header(x: &mut String, m: &Model<'_>) {
    writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#).unwrap();
    writeln!(
        x,
        r#"<fmiModelDescription fmiVersion="2.0" modelName="{}" guid="{}" description="{}" generationTool="towerwse {v}" version="{v}" variableNamingConvention="flat" numberOfEventIndicators="0">"#,
        esc(m.name),
        m.guid,
        esc(m.description),
        v = m.version
    )
    .unwrap();
    writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{}" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>"#,
        m.identifier
    )
    .unwrap();
}

/// `<UnitDefinitions>`: the known units that `used` holds (the same in FMI 2.0 and 3.0).
pub fn unit_definitions(x: &mut String, used: &[Option<&str>]) {
    writeln!(x, "  <UnitDefinitions>").unwrap();
    for (name, base, displays) in UNITS {
        if !used.contains(&Some(name)) {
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
}

/// `<LogCategories>` from (name, description) pairs (the same in FMI 2.0 and 3.0).
pub fn log_categories<'a>(x: &mut String, categories: impl Iterator<Item = (&'a str, &'a str)>) {
    writeln!(x, "  <LogCategories>").unwrap();
    for (name, description) in categories {
        writeln!(
            x,
            r#"    <Category name="{}" description="{}"/>"#,
            esc(name),
            esc(description)
        )
        .unwrap();
    }
    writeln!(x, "  </LogCategories>").unwrap();
}

/// The unit, display-unit, min and max attributes of variable `owner`'s type element
/// (a unit must be one of [`UNITS`]).
pub fn quantity_attributes(
    owner: &str,
    unit: Option<&str>,
    display_unit: Option<&str>,
    min: Option<&str>,
    max: Option<&str>,
) -> String {
    let mut attrs = String::new();
    if let Some(u) = unit {
        assert!(
            UNITS.iter().any(|(n, _, _)| *n == u),
            "variable {owner}: unknown unit {u}"
        );
        write!(attrs, r#" unit="{}""#, esc(u)).unwrap();
    }
    if let Some(u) = display_unit {
        write!(attrs, r#" displayUnit="{}""#, esc(u)).unwrap();
    }
    if let Some(m) = min {
        write!(attrs, r#" min="{m}""#).unwrap();
    }
    if let Some(m) = max {
        write!(attrs, r#" max="{m}""#).unwrap();
    }
    attrs
}

/// `<ScalarVariable ...>` with its type element `<{ty}{attrs}/>`.
#[allow(clippy::too_many_arguments)]
pub fn scalar_variable(
    x: &mut String,
    name: &str,
    vr: u32,
    description: &str,
    causality: &str,
    variability: &str,
    initial: &str,
    ty: &str,
    attrs: &str,
) {
    writeln!(
        x,
        r#"    <ScalarVariable name="{}" valueReference="{vr}" description="{}" causality="{causality}" variability="{variability}"{initial}>"#,
        esc(name),
        esc(description),
    )
    .unwrap();
    writeln!(x, "      <{ty}{attrs}/>").unwrap();
    writeln!(x, "    </ScalarVariable>").unwrap();
}

/// `<ModelStructure>` with its outputs and initial unknowns (1-based indices).
pub fn model_structure(x: &mut String, outputs: &[usize], initial_unknowns: &[usize]) {
    writeln!(x, "  <ModelStructure>").unwrap();
    for (section, indices) in [("Outputs", outputs), ("InitialUnknowns", initial_unknowns)] {
        writeln!(x, "    <{section}>").unwrap();
        for i in indices {
            writeln!(x, r#"      <Unknown index="{i}"/>"#).unwrap();
        }
        writeln!(x, "    </{section}>").unwrap();
    }
    writeln!(x, "  </ModelStructure>").unwrap();
}
