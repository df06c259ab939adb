//! Packaging: the FMU zip (`towerwse build-fmu`), FMI 2.0 or FMI 3.0.
//!
//! ```text
//! TowerWSE.fmu
//! ├── modelDescription.xml              (the build.rs template, filled from the calibration)
//! ├── binaries/linux64/TowerWSE.so      (this crate's cdylib, built without `offline`;
//! │                                      binaries/x86_64-linux/ in FMI 3.0)
//! ├── resources/calibration.json
//! └── documentation/index.html
//! ```
//!
//! Both versions package the same library: it exports the `fmi2*` and the `fmi3*`
//! functions.

use crate::calibration::Calibration;
use crate::fmu::admission::{self, AdmissionError};
use crate::fmu::variables::{
    Accessors, Kind, Table, View, MODEL_DESCRIPTION_TEMPLATE, MODEL_DESCRIPTION_TEMPLATE_FMI3,
    MODEL_IDENTIFIER, VARIABLES,
};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Why packaging failed.
#[derive(Debug, thiserror::Error)]
pub enum PackageError {
    /// The shared library was not found.
    #[error("the FMU's shared library was not found (looked for {looked}); build it with `cargo build --profile fmu --lib --no-default-features` (the plant's: `cargo build --profile fmu-plant --lib --no-default-features --features plant`) or pass --library")]
    LibraryNotFound {
        /// The paths tried.
        looked: String,
    },
    /// A file could not be read or written.
    #[error("{}: {message}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// The FMU would refuse the calibration.
    #[error("the FMU would refuse this calibration: {0}")]
    Refused(#[from] AdmissionError),
}

/// The FMI version of an FMU.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FmiVersion {
    /// FMI 2.0 co-simulation.
    #[default]
    Fmi2,
    /// FMI 3.0 co-simulation.
    Fmi3,
}

impl FmiVersion {
    /// The version's number, as in `fmiVersion`.
    pub fn number(self) -> &'static str {
        match self {
            FmiVersion::Fmi2 => "2.0",
            FmiVersion::Fmi3 => "3.0",
        }
    }

    /// The folder of the binary under `binaries/`: the FMI 2.0 platform name or the
    /// FMI 3.0 platform tuple.
    pub fn platform(self) -> &'static str {
        match self {
            FmiVersion::Fmi2 => PLATFORM,
            FmiVersion::Fmi3 => PLATFORM_TUPLE,
        }
    }

    fn template(self) -> &'static str {
        match self {
            FmiVersion::Fmi2 => MODEL_DESCRIPTION_TEMPLATE,
            FmiVersion::Fmi3 => MODEL_DESCRIPTION_TEMPLATE_FMI3,
        }
    }
}

/// FMI 3.0 platform tuple of the FMU's binary (`<arch>-<os>`).
pub const PLATFORM_TUPLE: &str = if cfg!(target_os = "windows") {
    if cfg!(target_arch = "aarch64") {
        "aarch64-windows"
    } else {
        "x86_64-windows"
    }
} else if cfg!(target_os = "macos") {
    if cfg!(target_arch = "aarch64") {
        "aarch64-darwin"
    } else {
        "x86_64-darwin"
    }
} else if cfg!(target_arch = "aarch64") {
    "aarch64-linux"
} else {
    "x86_64-linux"
};

/// FMI 2.0 platform folder of the FMU's binary.
pub const PLATFORM: &str = if cfg!(target_os = "windows") {
    "win64"
} else if cfg!(target_os = "macos") {
    "darwin64"
} else {
    "linux64"
};

/// File name of the shared library as cargo writes it.
pub const LIBRARY_FILE: &str = if cfg!(target_os = "windows") {
    "towerwse.dll"
} else if cfg!(target_os = "macos") {
    "libtowerwse.dylib"
} else {
    "libtowerwse.so"
};

fn library_extension() -> &'static str {
    Path::new(LIBRARY_FILE)
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("so")
}

/// The model description for a calibration: the template of `version` with the default
/// step size (the model's sample time) and the start values of the parameters marked
/// `from-calibration` in `variables.json`, read through the same accessors as
/// `fmi2Get*`/`fmi3Get*` with every parameter at its default.
pub fn model_description(cal: &Calibration, version: FmiVersion) -> String {
    let (inputs, estimates, overrides) = Default::default();
    let view = View {
        inputs: &inputs,
        estimates: &estimates,
        overrides: &overrides,
        calibration: cal,
    };
    let mut xml = version
        .template()
        .replace("@stepSize@", &fmt(cal.tower_model.sample_time_s));
    for v in VARIABLES.iter().filter(|v| v.start_from_calibration) {
        let value = match v.kind {
            Kind::Real => Table::get_real(&view, v.vr),
            Kind::Integer => Table::get_integer(&view, v.vr).map(f64::from),
            Kind::Boolean => Table::get_boolean(&view, v.vr).map(|b| f64::from(u8::from(b))),
            Kind::String => None,
        };
        let value =
            value.unwrap_or_else(|| panic!("{}: start from-calibration needs a getter", v.name));
        xml = xml.replace(&format!("@start:{}@", v.name), &fmt(value));
    }
    debug_assert!(!xml.contains('@'), "every placeholder is filled");
    xml
}

/// Shortest round-trip decimal form of a float, as XML wants it.
fn fmt(v: f64) -> String {
    if v == v.trunc() && v.abs() < 1e15 {
        format!("{}", v as i64)
    } else {
        format!("{v:e}")
    }
}

/// The cargo profile that builds the FMU's runtime library (see `Cargo.toml`).
pub const FMU_PROFILE: &str = "fmu";

/// The cargo profile that builds the plant FMU's library (the runtime plus the `plant`
/// feature; see `Cargo.toml`).
pub const PLANT_PROFILE: &str = "fmu-plant";

/// Find the FMU's runtime library, the crate built without the `offline` feature:
/// `$TOWERWSE_LIBRARY`, else `<target>/fmu/libtowerwse.so` in the cargo target folder that
/// holds the running executable (`towerwse` in `target/release`, tests in
/// `target/*/deps`). In a cargo checkout (the crate's sources are there) it is first
/// brought up to date with `cargo build --profile fmu --lib --no-default-features` (a
/// no-op when it is), so that a library left by older sources is never packaged.
pub fn find_library() -> Result<PathBuf, PackageError> {
    find_built("TOWERWSE_LIBRARY", FMU_PROFILE, &[])
}

/// Find the plant FMU's library as [`find_library`] finds the estimator's:
/// `$TOWERWSE_PLANT_LIBRARY`, else, in a cargo checkout, brought up to date with
/// `cargo build --profile fmu-plant --lib --no-default-features --features plant`, else
/// `<target>/fmu-plant/libtowerwse.so`.
pub fn find_plant_library() -> Result<PathBuf, PackageError> {
    find_built(
        "TOWERWSE_PLANT_LIBRARY",
        PLANT_PROFILE,
        &["--features", "plant"],
    )
}

fn find_built(env: &str, profile: &str, features: &[&str]) -> Result<PathBuf, PackageError> {
    let mut looked = Vec::new();
    if let Ok(p) = std::env::var(env) {
        let p = PathBuf::from(p);
        if p.is_file() {
            return Ok(p);
        }
        looked.push(p);
    }
    let target = target_dir();
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml");
    if manifest.is_file() {
        let target = target
            .clone()
            .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("target"));
        let status =
            std::process::Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
                .args([
                    "build",
                    "--quiet",
                    "--profile",
                    profile,
                    "--lib",
                    "--no-default-features",
                ])
                .args(features)
                .arg("--manifest-path")
                .arg(&manifest)
                .arg("--target-dir")
                .arg(&target)
                .status();
        let p = target.join(profile).join(LIBRARY_FILE);
        if matches!(status, Ok(s) if s.success()) && p.is_file() {
            return Ok(p);
        }
    }
    if let Some(t) = &target {
        let p = t.join(profile).join(LIBRARY_FILE);
        if p.is_file() {
            return Ok(p);
        }
        looked.push(p);
    }
    Err(PackageError::LibraryNotFound {
        looked: looked
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", "),
    })
}

/// The cargo target folder that holds the running executable (the first ancestor with
/// cargo's `CACHEDIR.TAG`).
fn target_dir() -> Option<PathBuf> {
    let exe = std::env::current_exe().ok()?;
    exe.ancestors()
        .skip(1)
        .take(4)
        .find(|d| d.join("CACHEDIR.TAG").is_file())
        .map(Path::to_path_buf)
}

fn documentation(cal: &Calibration, version: FmiVersion) -> String {
    let mut rows = String::new();
    for v in VARIABLES {
        rows.push_str(&format!(
            "<tr><td><code>{}</code></td><td>{}</td><td>{:?}</td><td>{:?}</td></tr>\n",
            v.name, v.vr, v.kind, v.causality
        ));
    }
    let modes: Vec<String> = cal
        .tower_model
        .modes()
        .iter()
        .map(|m| {
            format!(
                "{:.4} Hz ({:.2} % damping)",
                m.frequency_hz,
                100.0 * m.damping_ratio
            )
        })
        .collect();
    format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>TowerWSE</title></head><body>\n\
         <h1>TowerWSE: rotor-effective wind speed from tower deflection</h1>\n\
         <p>FMI {fmi} co-simulation FMU made by towerwse {ver}. Turbine <b>{turbine}</b> (rotor radius {r} m); tower model of order {n} \
         at Ts = {ts} s, modes: {modes}; default thrust estimator <code>{method}</code>.</p>\n\
         <p>Each communication step must be an integer multiple of Ts; the inputs are held over the step. \
         <code>valid</code> is false below <code>min_rotor_speed</code> (wind held) and outside the inverter's \
         domain (inputs clamped).</p>\n\
         <table border=\"1\"><tr><th>variable</th><th>value reference</th><th>type</th><th>causality</th></tr>\n{rows}</table>\n\
         <h2>Inputs this calibration reads</h2><p>{inputs}. The FMU ignores its other inputs. If one of these \
         was never set after instantiation, the FMU logs a warning once naming it and reports <code>valid</code> = false \
         until it is set.</p>\n\
         <h2>Calibration provenance</h2><pre>{prov}</pre>\n</body></html>\n",
        ver = env!("CARGO_PKG_VERSION"),
        fmi = version.number(),
        turbine = html_escape(&cal.turbine.name),
        r = cal.turbine.rotor_radius_m,
        n = cal.tower_model.order(),
        ts = cal.tower_model.sample_time_s,
        modes = modes.join(", "),
        method = cal.thrust_estimator.method.name(),
        inputs = cal
            .inputs()
            .iter()
            .map(|i| format!("<code>{i}</code>"))
            .collect::<Vec<_>>()
            .join(", "),
        prov = html_escape(&serde_json::to_string_pretty(&cal.provenance).unwrap_or_default()),
    )
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Write the FMI 2.0 FMU for `cal` to `out`, with the shared library at `library`.
pub fn build_fmu(cal: &Calibration, library: &Path, out: &Path) -> Result<(), PackageError> {
    build_fmu_version(cal, library, out, FmiVersion::Fmi2)
}

/// Write the FMU of FMI version `version` for `cal` to `out`, with the shared library at
/// `library` (the same library serves both versions).
pub fn build_fmu_version(
    cal: &Calibration,
    library: &Path,
    out: &Path,
    version: FmiVersion,
) -> Result<(), PackageError> {
    let cal = &admission::admit(cal)?;
    let lib = std::fs::read(library).map_err(io_error(library))?;
    let entries: [(String, Vec<u8>); 4] = [
        (
            "modelDescription.xml".into(),
            model_description(cal, version).into_bytes(),
        ),
        (
            format!(
                "binaries/{}/{MODEL_IDENTIFIER}.{}",
                version.platform(),
                library_extension()
            ),
            lib,
        ),
        (
            "resources/calibration.json".into(),
            cal.to_json().into_bytes(),
        ),
        (
            "documentation/index.html".into(),
            documentation(cal, version).into_bytes(),
        ),
    ];
    write_zip(out, entries)
}

/// The error of an I/O call on `path`.
pub(crate) fn io_error(path: &Path) -> impl Fn(std::io::Error) -> PackageError {
    let path = path.to_path_buf();
    move |e| PackageError::Io {
        path: path.clone(),
        message: e.to_string(),
    }
}

/// Writes the zip `out` (its folder made if missing) from `entries`: each a path inside
/// the archive and its bytes, deflated, mode 0644.
pub(crate) fn write_zip(out: &Path, entries: [(String, Vec<u8>); 4]) -> Result<(), PackageError> {
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io_error(dir))?;
    }
    let file = std::fs::File::create(out).map_err(io_error(out))?;
    let mut zip = zip::ZipWriter::new(file);
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);
    let zerr = |e: zip::result::ZipError| PackageError::Io {
        path: out.to_path_buf(),
        message: e.to_string(),
    };
    for (name, bytes) in entries {
        zip.start_file(name, opts).map_err(zerr)?;
        zip.write_all(&bytes).map_err(io_error(out))?;
    }
    zip.finish().map_err(zerr)?;
    Ok(())
}
