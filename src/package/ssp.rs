//! The closed loop as an SSP 1.0 file (`towerwse build-ssp`): the plant FMU and the
//! estimator FMU in `resources/`, and `SystemStructure.ssd` with the instances `plant` and
//! `estimator`, the plant's outputs connected to the estimator's inputs of the same name,
//! the plant's parameters bound inline, and the default experiment (with the Open
//! Simulation Platform's fixed-step annotation, which libcosim reads).
//!
//! ```text
//! closed-loop.ssp
//! ├── SystemStructure.ssd
//! └── resources/
//!     ├── TowerPlant.fmu
//!     └── TowerWSE.fmu
//! ```

use crate::fmu::plant::variables as plant;
use crate::fmu::variables as estimator;
use crate::fmu::variables::{Causality, Kind};
use crate::package::fmu::PackageError;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;

/// Instance name of the plant in the SSD.
pub const PLANT: &str = "plant";
/// Instance name of the estimator in the SSD.
pub const ESTIMATOR: &str = "estimator";

/// What the SSD sets: the plant's wind and the experiment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Experiment {
    /// Mean hub-height wind speed [m/s].
    pub mean_wind_speed_m_s: f64,
    /// Turbulence intensity [1].
    pub turbulence_intensity: f64,
    /// Power-law shear exponent [1].
    pub shear_exponent: f64,
    /// Turbulence seed.
    pub seed: i32,
    /// Stop time of the default experiment, also the wind field's length [s].
    pub duration_s: f64,
    /// Communication step [s]: a multiple of both FMUs' steps.
    pub step_size_s: f64,
}

/// The connections: every plant output that is an estimator input of the same name, as
/// `(plant output, estimator input)`; the unit is the same on both sides.
pub fn connections() -> Vec<&'static str> {
    plant::VARIABLES
        .iter()
        .filter(|p| p.causality == Causality::Output)
        .filter(|p| {
            estimator::VARIABLES.iter().any(|e| {
                e.causality == Causality::Input && e.kind == Kind::Real && e.name == p.name
            })
        })
        .map(|p| p.name)
        .collect()
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// `SystemStructure.ssd` for FMUs stored as `resources/<plant_fmu>` and
/// `resources/<estimator_fmu>`.
pub fn system_structure(e: &Experiment, plant_fmu: &str, estimator_fmu: &str) -> String {
    let conns = connections();
    let mut x = String::new();
    writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#).unwrap();
    writeln!(
        x,
        r#"<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" xmlns:osp="http://opensimulationplatform.com/SSP/OSPAnnotations" version="1.0" name="closed-loop" generationTool="towerwse {}">"#,
        env!("CARGO_PKG_VERSION")
    )
    .unwrap();
    writeln!(
        x,
        r#"  <ssd:System name="closed-loop" description="The towerwse plant (turbine simulator) feeding the TowerWSE estimator">"#
    )
    .unwrap();
    writeln!(x, "    <ssd:Elements>").unwrap();
    // The plant: its outputs, and its wind parameters bound inline.
    writeln!(
        x,
        r#"      <ssd:Component name="{PLANT}" type="application/x-fmu-sharedlibrary" source="resources/{}">"#,
        esc(plant_fmu)
    )
    .unwrap();
    writeln!(x, "        <ssd:Connectors>").unwrap();
    for v in plant::VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Output)
    {
        writeln!(
            x,
            r#"          <ssd:Connector name="{}" kind="output"><ssc:Real/></ssd:Connector>"#,
            v.name
        )
        .unwrap();
    }
    writeln!(x, "        </ssd:Connectors>").unwrap();
    writeln!(x, "        <ssd:ParameterBindings>").unwrap();
    writeln!(x, "          <ssd:ParameterBinding>").unwrap();
    writeln!(x, "            <ssd:ParameterValues>").unwrap();
    writeln!(
        x,
        r#"              <ssv:ParameterSet version="1.0" name="wind">"#
    )
    .unwrap();
    writeln!(x, "                <ssv:Parameters>").unwrap();
    let reals = [
        ("mean_wind_speed", e.mean_wind_speed_m_s),
        ("turbulence_intensity", e.turbulence_intensity),
        ("shear_exponent", e.shear_exponent),
        ("wind_duration", e.duration_s),
    ];
    for (name, value) in reals {
        writeln!(
            x,
            r#"                  <ssv:Parameter name="{name}"><ssv:Real value="{value:?}"/></ssv:Parameter>"#
        )
        .unwrap();
    }
    writeln!(
        x,
        r#"                  <ssv:Parameter name="seed"><ssv:Integer value="{}"/></ssv:Parameter>"#,
        e.seed
    )
    .unwrap();
    writeln!(x, "                </ssv:Parameters>").unwrap();
    writeln!(x, "              </ssv:ParameterSet>").unwrap();
    writeln!(x, "            </ssd:ParameterValues>").unwrap();
    writeln!(x, "          </ssd:ParameterBinding>").unwrap();
    writeln!(x, "        </ssd:ParameterBindings>").unwrap();
    writeln!(x, "      </ssd:Component>").unwrap();
    // The estimator: the connected inputs and its outputs.
    writeln!(
        x,
        r#"      <ssd:Component name="{ESTIMATOR}" type="application/x-fmu-sharedlibrary" source="resources/{}">"#,
        esc(estimator_fmu)
    )
    .unwrap();
    writeln!(x, "        <ssd:Connectors>").unwrap();
    for v in estimator::VARIABLES.iter().filter(|v| {
        v.kind == Kind::Real && (v.causality == Causality::Output || conns.contains(&v.name))
    }) {
        let kind = if v.causality == Causality::Output {
            "output"
        } else {
            "input"
        };
        writeln!(
            x,
            r#"          <ssd:Connector name="{}" kind="{kind}"><ssc:Real/></ssd:Connector>"#,
            v.name
        )
        .unwrap();
    }
    writeln!(x, "        </ssd:Connectors>").unwrap();
    writeln!(x, "      </ssd:Component>").unwrap();
    writeln!(x, "    </ssd:Elements>").unwrap();
    writeln!(x, "    <ssd:Connections>").unwrap();
    for c in &conns {
        writeln!(
            x,
            r#"      <ssd:Connection startElement="{PLANT}" startConnector="{c}" endElement="{ESTIMATOR}" endConnector="{c}"/>"#
        )
        .unwrap();
    }
    writeln!(x, "    </ssd:Connections>").unwrap();
    writeln!(x, "  </ssd:System>").unwrap();
    writeln!(
        x,
        r#"  <ssd:DefaultExperiment startTime="0" stopTime="{:?}">"#,
        e.duration_s
    )
    .unwrap();
    writeln!(x, "    <ssd:Annotations>").unwrap();
    writeln!(
        x,
        r#"      <ssc:Annotation type="com.opensimulationplatform">"#
    )
    .unwrap();
    writeln!(
        x,
        r#"        <osp:Algorithm><osp:FixedStepAlgorithm baseStepSize="{:?}"/></osp:Algorithm>"#,
        e.step_size_s
    )
    .unwrap();
    writeln!(x, "      </ssc:Annotation>").unwrap();
    writeln!(x, "    </ssd:Annotations>").unwrap();
    writeln!(x, "  </ssd:DefaultExperiment>").unwrap();
    writeln!(x, "</ssd:SystemStructureDescription>").unwrap();
    x
}

/// Write the SSP file `out` holding the two FMU files given.
pub fn write_ssp(
    e: &Experiment,
    plant_fmu: &Path,
    estimator_fmu: &Path,
    out: &Path,
) -> Result<(), PackageError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |err: std::io::Error| PackageError::Io {
            path: path.clone(),
            message: err.to_string(),
        }
    };
    let plant_name = format!("{}.fmu", plant::MODEL_IDENTIFIER);
    let estimator_name = format!("{}.fmu", estimator::MODEL_IDENTIFIER);
    let entries = [
        (
            "SystemStructure.ssd".to_string(),
            system_structure(e, &plant_name, &estimator_name).into_bytes(),
        ),
        (
            format!("resources/{plant_name}"),
            std::fs::read(plant_fmu).map_err(io(plant_fmu))?,
        ),
        (
            format!("resources/{estimator_name}"),
            std::fs::read(estimator_fmu).map_err(io(estimator_fmu))?,
        ),
    ];
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io(dir))?;
    }
    let file = std::fs::File::create(out).map_err(io(out))?;
    let mut zip = zip::ZipWriter::new(file);
    let zerr = |err: zip::result::ZipError| PackageError::Io {
        path: out.to_path_buf(),
        message: err.to_string(),
    };
    for (name, bytes) in entries {
        // The FMUs are zips already: store them.
        let method = if name.ends_with(".fmu") {
            zip::CompressionMethod::Stored
        } else {
            zip::CompressionMethod::Deflated
        };
        let opts = zip::write::SimpleFileOptions::default()
            .compression_method(method)
            .unix_permissions(0o644);
        zip.start_file(name, opts).map_err(zerr)?;
        zip.write_all(&bytes).map_err(io(out))?;
    }
    zip.finish().map_err(zerr)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn connects_every_plant_output_the_estimator_reads() {
        let c = connections();
        for name in [
            "tower_top_deflection",
            "tower_top_acceleration",
            "tower_base_moment",
            "rotor_speed",
            "blade_pitch",
            "generator_torque",
            "air_density",
        ] {
            assert!(c.contains(&name), "{name} is not connected: {c:?}");
        }
        assert!(!c.contains(&"thrust"), "thrust is an estimator output");
        let e = Experiment {
            mean_wind_speed_m_s: 14.0,
            turbulence_intensity: 0.1,
            shear_exponent: 0.2,
            seed: 3,
            duration_s: 300.0,
            step_size_s: 0.0125,
        };
        let x = system_structure(&e, "P.fmu", "E.fmu");
        assert_eq!(x.matches("<ssd:Connection ").count(), c.len());
        assert!(x.contains(r#"<ssv:Parameter name="seed"><ssv:Integer value="3"/>"#));
        assert!(x.contains(r#"stopTime="300.0""#));
    }
}
