//! ElastoDyn main, blade and tower files.

use std::f64::consts::PI;
use std::path::Path;

use super::text::{display_dir, join_display, DeckFile};
use crate::aero::error::AeroError;
use crate::aero::turbine::{BladeStructure, Tower};

/// What the importer takes from ElastoDyn.
#[derive(Debug, Clone)]
pub struct ElastoDynData {
    /// `NumBl`.
    pub number_of_blades: usize,
    /// `TipRad` [m].
    pub tip_radius_m: f64,
    /// `HubRad` [m].
    pub hub_radius_m: f64,
    /// `PreCone(1)` [rad].
    pub precone_rad: f64,
    /// `ShftTilt` [rad].
    pub shaft_tilt_rad: f64,
    /// `OverHang` [m].
    pub overhang_m: f64,
    /// `HubMass` [kg].
    pub hub_mass_kg: f64,
    /// `HubIner` [kg m^2].
    pub hub_inertia_kg_m2: f64,
    /// `GenIner` [kg m^2].
    pub generator_inertia_kg_m2: f64,
    /// `GBoxEff` / 100 [1].
    pub gearbox_efficiency: f64,
    /// `GBRatio` [1].
    pub gearbox_ratio: f64,
    /// `DTTorSpr` [N m/rad].
    pub torsional_stiffness: f64,
    /// `DTTorDmp` [N m s/rad].
    pub torsional_damping: f64,
    /// Blade mass (ElastoDyn discretisation) [kg].
    pub blade_mass_kg: f64,
    /// Rotor inertia about the shaft, ElastoDyn `RotIner` [kg m^2].
    pub rotor_inertia_kg_m2: f64,
    /// Hub height [m].
    pub hub_height_m: f64,
    /// Tower data.
    pub tower: Tower,
    /// Blade structure and first flapwise mode.
    pub blade_structure: BladeStructure,
}

fn deg(v: f64) -> f64 {
    v * PI / 180.0
}

/// Column index of a named column in a header line.
fn column(
    file: &DeckFile,
    header_line: usize,
    name: &str,
    table: &str,
) -> Result<usize, AeroError> {
    file.lines
        .get(header_line)
        .and_then(|l| l.split_whitespace().position(|c| c == name))
        .ok_or_else(|| file.missing(&format!("{table} column {name}")))
}

/// Linear interpolation in a sorted table, holding the end values.
fn interp(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    let n = xs.len();
    if x <= xs[0] {
        return ys[0];
    }
    if x >= xs[n - 1] {
        return ys[n - 1];
    }
    let j = xs.partition_point(|&v| v <= x).clamp(1, n - 1);
    let t = (x - xs[j - 1]) / (xs[j] - xs[j - 1]);
    ys[j - 1] + t * (ys[j] - ys[j - 1])
}

/// Require strictly increasing fractions from 0 to 1.
fn check_fractions(file: &DeckFile, field: &str, f: &[f64]) -> Result<(), AeroError> {
    let n = f.len();
    if n < 2 || f[0].abs() > 1e-6 || (f[n - 1] - 1.0).abs() > 1e-6 {
        return Err(file.bad(field, &format!("{:?}", f), "must run from 0 to 1"));
    }
    if let Some(i) = (1..n).find(|&i| f[i] <= f[i - 1]) {
        return Err(file.bad(
            &format!("{field} row {}", i + 1),
            &f[i].to_string(),
            "must increase",
        ));
    }
    Ok(())
}

/// Read the ElastoDyn file `ed_path` and the blade and tower files it names.
pub fn read(
    ed_path: &Path,
    display: String,
    files: &mut Vec<String>,
) -> Result<ElastoDynData, AeroError> {
    let ed = DeckFile::read(ed_path, display)?;
    files.push(ed.display.clone());
    let dir = ed_path.parent().unwrap_or(Path::new("."));
    let ddir = display_dir(&ed.display);

    let number_of_blades = ed.usize("NumBl")?;
    if number_of_blades == 0 {
        return Err(ed.bad("NumBl", "0", "must be at least 1"));
    }
    let tip_radius_m = ed.f64("TipRad")?;
    let hub_radius_m = ed.f64("HubRad")?;
    if !(tip_radius_m > hub_radius_m && hub_radius_m >= 0.0) {
        return Err(ed.bad(
            "TipRad",
            &tip_radius_m.to_string(),
            "must exceed HubRad >= 0",
        ));
    }
    let precone_rad = deg(ed.f64("PreCone(1)")?);
    let shaft_tilt_rad = deg(ed.f64("ShftTilt")?);
    let overhang_m = ed.f64("OverHang")?;
    let twr2shft = ed.f64("Twr2Shft")?;
    let tower_ht = ed.f64("TowerHt")?;
    let tower_bs = ed.f64("TowerBsHt")?;
    let nac_cm = [ed.f64("NacCMxn")?, ed.f64("NacCMyn")?, ed.f64("NacCMzn")?];
    let tip_mass = ed.f64("TipMass(1)")?;
    let hub_cm = ed.f64("HubCM")?;
    let hub_mass_kg = ed.f64("HubMass")?;
    let hub_inertia_kg_m2 = ed.f64("HubIner")?;
    let generator_inertia_kg_m2 = ed.f64("GenIner")?;
    let nac_mass = ed.f64("NacMass")?;
    let yaw_br_mass = ed.f64("YawBrMass")?;
    let gearbox_efficiency = ed.f64("GBoxEff")? / 100.0;
    let gearbox_ratio = ed.f64("GBRatio")?;
    let torsional_stiffness = ed.f64("DTTorSpr")?;
    let torsional_damping = ed.f64("DTTorDmp")?;
    let bld_nodes = ed.usize("BldNodes")?;
    if bld_nodes == 0 {
        return Err(ed.bad("BldNodes", "0", "must be at least 1"));
    }
    let twr_nodes = ed.usize("TwrNodes")?;
    if twr_nodes == 0 {
        return Err(ed.bad("TwrNodes", "0", "must be at least 1"));
    }
    let bld_name = ed.string("BldFile(1)")?;
    let twr_name = ed.string("TwrFile")?;

    // ---- blade file: mass distribution -> blade mass, rotor inertia
    let bld = DeckFile::read(&dir.join(&bld_name), join_display(&ddir, &bld_name))?;
    files.push(bld.display.clone());
    let n_st = bld.usize("NBlInpSt")?;
    let adj_ms = bld.f64("AdjBlMs")?;
    let hdr = bld.line_containing("DISTRIBUTED BLADE PROPERTIES")? + 1;
    let c_fr = column(&bld, hdr, "BlFract", "blade")?;
    let c_m = column(&bld, hdr, "BMassDen", "blade")?;
    let c_fl = column(&bld, hdr, "FlpStff", "blade")?;
    let c_tw = column(&bld, hdr, "StrcTwst", "blade")?;
    let adj_fl = bld.f64("AdjFlSt")?;
    let rows = bld.table(
        hdr,
        1,
        n_st,
        c_fr.max(c_m).max(c_fl).max(c_tw) + 1,
        "DISTRIBUTED BLADE PROPERTIES",
    )?;
    let frac: Vec<f64> = rows.iter().map(|r| r[c_fr]).collect();
    let mden: Vec<f64> = rows.iter().map(|r| r[c_m] * adj_ms).collect();
    check_fractions(&bld, "BlFract", &frac)?;
    let mut flap_mode1_coefficients = [0.0; 5];
    for (k, c) in flap_mode1_coefficients.iter_mut().enumerate() {
        *c = bld.f64(&format!("BldFl1Sh({})", k + 2))?;
    }
    let blade_structure = BladeStructure {
        span_fraction: frac.clone(),
        mass_density_kg_m: mden.clone(),
        flap_stiffness_n_m2: rows.iter().map(|r| r[c_fl] * adj_fl).collect(),
        structural_twist_rad: rows.iter().map(|r| deg(r[c_tw])).collect(),
        flap_mode1_coefficients,
        flap_stiffness_tuner: bld.f64("FlStTunr(1)")?,
        flap_damping_ratio: bld.f64("BldFlDmp(1)")? / 100.0,
        elastodyn_nodes: bld_nodes,
        tip_mass_kg: tip_mass,
    };
    let flex = tip_radius_m - hub_radius_m;
    let dr = flex / bld_nodes as f64;
    let (mut blade_mass_kg, mut first, mut second) = (0.0, 0.0, 0.0);
    for j in 0..bld_nodes {
        let r = (j as f64 + 0.5) * dr;
        let m = interp(&frac, &mden, r / flex) * dr;
        blade_mass_kg += m;
        first += m * (hub_radius_m + r);
        second += m * (hub_radius_m + r).powi(2);
    }
    first += tip_mass * tip_radius_m;
    let cos2 = precone_rad.cos().powi(2);
    let rotor_inertia_kg_m2 =
        number_of_blades as f64 * (second + tip_mass * tip_radius_m * tip_radius_m) * cos2
            + hub_inertia_kg_m2;

    // Rotor CM along the shaft (downwind) from the apex, and its position from the tower top:
    // a point `d` downwind along the shaft from the yaw axis sits at (d cos tilt, Twr2Shft + d sin tilt).
    let b = number_of_blades as f64;
    let rotor_mass = hub_mass_kg + b * (blade_mass_kg + tip_mass);
    let d_rot = overhang_m + (b * first * precone_rad.sin() + hub_mass_kg * hub_cm) / rotor_mass;
    let rotor_cm = [
        d_rot * shaft_tilt_rad.cos(),
        twr2shft + d_rot * shaft_tilt_rad.sin(),
    ];
    let nodding = 0.5 * (rotor_inertia_kg_m2 - hub_inertia_kg_m2);

    // ---- tower file
    let twr = DeckFile::read(&dir.join(&twr_name), join_display(&ddir, &twr_name))?;
    files.push(twr.display.clone());
    let n_tw = twr.usize("NTwInpSt")?;
    let adj_tw_ma = twr.f64("AdjTwMa")?;
    let adj_fa_st = twr.f64("AdjFASt")?;
    let hdr = twr.line_containing("DISTRIBUTED TOWER PROPERTIES")? + 1;
    let c_h = column(&twr, hdr, "HtFract", "tower")?;
    let c_tm = column(&twr, hdr, "TMassDen", "tower")?;
    let c_fa = column(&twr, hdr, "TwFAStif", "tower")?;
    let rows = twr.table(
        hdr,
        1,
        n_tw,
        c_h.max(c_tm).max(c_fa) + 1,
        "DISTRIBUTED TOWER PROPERTIES",
    )?;
    let station_height_fraction: Vec<f64> = rows.iter().map(|r| r[c_h]).collect();
    check_fractions(&twr, "HtFract", &station_height_fraction)?;
    let coeffs = |base: &str| -> Result<[f64; 5], AeroError> {
        let mut c = [0.0; 5];
        for (k, ci) in c.iter_mut().enumerate() {
            *ci = twr.f64(&format!("{base}({})", k + 2))?;
        }
        Ok(c)
    };
    let tower = Tower {
        tower_height_m: tower_ht,
        tower_base_height_m: tower_bs,
        tower_top_to_shaft_m: twr2shft,
        station_height_fraction,
        mass_density_kg_m: rows.iter().map(|r| r[c_tm] * adj_tw_ma).collect(),
        fa_stiffness_n_m2: rows.iter().map(|r| r[c_fa] * adj_fa_st).collect(),
        fa_mode1_coefficients: coeffs("TwFAM1Sh")?,
        fa_mode2_coefficients: coeffs("TwFAM2Sh")?,
        fa_stiffness_tuner: [twr.f64("FAStTunr(1)")?, twr.f64("FAStTunr(2)")?],
        fa_damping_ratio: [
            twr.f64("TwrFADmp(1)")? / 100.0,
            twr.f64("TwrFADmp(2)")? / 100.0,
        ],
        elastodyn_nodes: twr_nodes,
        top_mass_kg: nac_mass
            + hub_mass_kg
            + yaw_br_mass
            + number_of_blades as f64 * (blade_mass_kg + tip_mass),
        rotor_mass_kg: rotor_mass,
        rotor_cm_m: rotor_cm,
        rotor_nodding_inertia_kg_m2: nodding,
        nacelle_mass_kg: nac_mass,
        nacelle_cm_m: nac_cm,
    };
    if tower_ht <= tower_bs {
        return Err(ed.bad("TowerHt", &tower_ht.to_string(), "must exceed TowerBsHt"));
    }
    Ok(ElastoDynData {
        number_of_blades,
        tip_radius_m,
        hub_radius_m,
        precone_rad,
        shaft_tilt_rad,
        overhang_m,
        hub_mass_kg,
        hub_inertia_kg_m2,
        generator_inertia_kg_m2,
        gearbox_efficiency,
        gearbox_ratio,
        torsional_stiffness,
        torsional_damping,
        blade_mass_kg,
        rotor_inertia_kg_m2,
        hub_height_m: tower_ht + twr2shft + overhang_m * shaft_tilt_rad.sin(),
        tower,
        blade_structure,
    })
}
