//! ElastoDyn main, blade and tower files.

use std::f64::consts::PI;
use std::path::Path;

use super::text::{display_dir, join_display, DeckFile};
use super::ImportWarning;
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
    /// `Gravity` [m/s^2] when ElastoDyn holds it (OpenFAST up to v3.1).
    pub gravity_m_s2: Option<f64>,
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

/// The scalars of the ElastoDyn main file the importer uses.
struct MainFile {
    number_of_blades: usize,
    tip_radius_m: f64,
    hub_radius_m: f64,
    precone_rad: f64,
    shaft_tilt_rad: f64,
    overhang_m: f64,
    twr2shft: f64,
    tower_ht: f64,
    tower_bs: f64,
    nac_cm: [f64; 3],
    tip_mass: f64,
    hub_cm: f64,
    hub_mass_kg: f64,
    hub_inertia_kg_m2: f64,
    generator_inertia_kg_m2: f64,
    nac_mass: f64,
    yaw_br_mass: f64,
    gearbox_efficiency: f64,
    gearbox_ratio: f64,
    torsional_stiffness: f64,
    torsional_damping: f64,
    bld_nodes: usize,
    twr_nodes: usize,
}

/// A count that must be at least 1.
fn positive(ed: &DeckFile, key: &str) -> Result<usize, AeroError> {
    let n = ed.usize(key)?;
    if n == 0 {
        let (i, v) = ed.find(key)?;
        return Err(ed.bad_at(i, key, &v, "must be at least 1"));
    }
    Ok(n)
}

fn read_main(ed: &DeckFile) -> Result<MainFile, AeroError> {
    let number_of_blades = positive(ed, "NumBl")?;
    let tip_radius_m = ed.f64("TipRad")?;
    let hub_radius_m = ed.f64("HubRad")?;
    if !(tip_radius_m > hub_radius_m && hub_radius_m >= 0.0) {
        let (i, v) = ed.find("TipRad")?;
        return Err(ed.bad_at(i, "TipRad", &v, "must exceed HubRad >= 0"));
    }
    let tower_ht = ed.f64("TowerHt")?;
    let tower_bs = ed.f64("TowerBsHt")?;
    if tower_ht <= tower_bs {
        let (i, v) = ed.find("TowerHt")?;
        return Err(ed.bad_at(i, "TowerHt", &v, "must exceed TowerBsHt"));
    }
    Ok(MainFile {
        number_of_blades,
        tip_radius_m,
        hub_radius_m,
        precone_rad: deg(ed.f64_any(&["PreCone(1)", "PreCone1"])?),
        shaft_tilt_rad: deg(ed.f64("ShftTilt")?),
        overhang_m: ed.f64("OverHang")?,
        twr2shft: ed.f64("Twr2Shft")?,
        tower_ht,
        tower_bs,
        nac_cm: [ed.f64("NacCMxn")?, ed.f64("NacCMyn")?, ed.f64("NacCMzn")?],
        tip_mass: ed.f64_any(&["TipMass(1)", "TipMass1"])?,
        hub_cm: ed.f64("HubCM")?,
        hub_mass_kg: ed.f64("HubMass")?,
        hub_inertia_kg_m2: ed.f64("HubIner")?,
        generator_inertia_kg_m2: ed.f64("GenIner")?,
        nac_mass: ed.f64("NacMass")?,
        yaw_br_mass: ed.f64("YawBrMass")?,
        gearbox_efficiency: ed.f64("GBoxEff")? / 100.0,
        gearbox_ratio: ed.f64("GBRatio")?,
        torsional_stiffness: ed.f64("DTTorSpr")?,
        torsional_damping: ed.f64("DTTorDmp")?,
        bld_nodes: positive(ed, "BldNodes")?,
        twr_nodes: positive(ed, "TwrNodes")?,
    })
}

/// Warnings for the degrees of freedom the towerwse plant does not have.
fn check_dofs(
    ed: &DeckFile,
    blades: usize,
    warnings: &mut Vec<ImportWarning>,
) -> Result<(), AeroError> {
    let mut on = |key: &str, instead: &str| -> Result<(), AeroError> {
        if ed.flag(key)? == Some(true) {
            let (i, v) = ed.find(key)?;
            warnings.push(ImportWarning::new(ed.at_display(i), key, &v, instead));
        }
        Ok(())
    };
    for key in [
        "PtfmSgDOF",
        "PtfmSwDOF",
        "PtfmHvDOF",
        "PtfmRDOF",
        "PtfmPDOF",
        "PtfmYDOF",
    ] {
        on(key, "platform motion is not represented: the platform is held fixed (a floating turbine's tower and rotor motion differ)")?;
    }
    on(
        "YawDOF",
        "the yaw degree of freedom is not represented: the nacelle is held at NacYaw",
    )?;
    if blades == 2 {
        on(
            "TeetDOF",
            "the teeter degree of freedom is not represented: the hub is rigid",
        )?;
    }
    Ok(())
}

/// The blade file ElastoDyn names, or, for BeamDyn blades, an error saying what is missing.
fn blade_file(
    ed: &DeckFile,
    dir: &Path,
    beamdyn: Option<&str>,
    warnings: &mut Vec<ImportWarning>,
) -> Result<DeckFile, AeroError> {
    let found = ed.find_any(&["BldFile(1)", "BldFile1"]);
    let ddir = display_dir(&ed.display);
    let Some(bd) = beamdyn else {
        let (_, _, name) = found?;
        return DeckFile::read(&dir.join(&name), join_display(&ddir, &name));
    };
    let path_ok = |name: &str| {
        let t = name.trim();
        !t.is_empty() && !t.eq_ignore_ascii_case("unused") && dir.join(t).is_file()
    };
    match found {
        Ok((key, i, name)) if path_ok(&name) => {
            warnings.push(ImportWarning::new(
                ed.at_display(i),
                key,
                &name,
                &format!(
                    "the deck runs BeamDyn blades (CompElast = 2, BDBldFile(1) = {bd}); the blade \
                     mass, flap stiffness and mode shape are taken from this ElastoDyn blade file instead"
                ),
            ));
            DeckFile::read(&dir.join(&name), join_display(&ddir, &name))
        }
        other => Err(AeroError::Unsupported {
            file: match &other {
                Ok((_, i, _)) => ed.at(*i),
                Err(_) => ed.path.clone(),
            },
            field: "BldFile(1)".into(),
            value: other.map(|(_, _, n)| n).unwrap_or_default(),
            reason: format!(
                "the deck's blades are BeamDyn's only (CompElast = 2, BDBldFile(1) = {bd}), and \
                 ElastoDyn names no readable blade file: the importer needs an ElastoDyn blade \
                 file (BlFract, BMassDen, FlpStff, StrcTwst, BldFl1Sh) named in BldFile(1)"
            ),
        }),
    }
}

/// The blade file: distributed properties and the first flap mode.
fn read_blade(
    bld: &DeckFile,
    bld_nodes: usize,
    tip_mass_kg: f64,
) -> Result<BladeStructure, AeroError> {
    let n_st = bld.usize("NBlInpSt")?;
    let adj_ms = bld.f64("AdjBlMs")?;
    let hdr = bld.line_containing("DISTRIBUTED BLADE PROPERTIES")? + 1;
    let c_fr = column(bld, hdr, "BlFract", "blade")?;
    let c_m = column(bld, hdr, "BMassDen", "blade")?;
    let c_fl = column(bld, hdr, "FlpStff", "blade")?;
    let c_tw = column(bld, hdr, "StrcTwst", "blade")?;
    let adj_fl = bld.f64("AdjFlSt")?;
    let rows = bld.table(
        hdr,
        1,
        n_st,
        c_fr.max(c_m).max(c_fl).max(c_tw) + 1,
        "DISTRIBUTED BLADE PROPERTIES",
    )?;
    let frac: Vec<f64> = rows.iter().map(|r| r[c_fr]).collect();
    check_fractions(bld, "BlFract", &frac)?;
    let mut flap_mode1_coefficients = [0.0; 5];
    for (k, c) in flap_mode1_coefficients.iter_mut().enumerate() {
        *c = bld.f64(&format!("BldFl1Sh({})", k + 2))?;
    }
    Ok(BladeStructure {
        span_fraction: frac,
        mass_density_kg_m: rows.iter().map(|r| r[c_m] * adj_ms).collect(),
        flap_stiffness_n_m2: rows.iter().map(|r| r[c_fl] * adj_fl).collect(),
        structural_twist_rad: rows.iter().map(|r| deg(r[c_tw])).collect(),
        flap_mode1_coefficients,
        flap_stiffness_tuner: bld.f64_any(&["FlStTunr(1)", "FlStTunr1"])?,
        flap_damping_ratio: bld.f64_any(&["BldFlDmp(1)", "BldFlDmp1"])? / 100.0,
        elastodyn_nodes: bld_nodes,
        tip_mass_kg,
    })
}

/// Rotor mass properties from ElastoDyn's blade discretisation.
struct RotorMass {
    blade_mass_kg: f64,
    rotor_inertia_kg_m2: f64,
    rotor_mass_kg: f64,
    rotor_cm_m: [f64; 2],
    nodding_inertia_kg_m2: f64,
}

fn rotor_mass(m: &MainFile, blade: &BladeStructure) -> RotorMass {
    let flex = m.tip_radius_m - m.hub_radius_m;
    let dr = flex / m.bld_nodes as f64;
    let (mut blade_mass_kg, mut first, mut second) = (0.0, 0.0, 0.0);
    for j in 0..m.bld_nodes {
        let r = (j as f64 + 0.5) * dr;
        let mass = interp(&blade.span_fraction, &blade.mass_density_kg_m, r / flex) * dr;
        blade_mass_kg += mass;
        first += mass * (m.hub_radius_m + r);
        second += mass * (m.hub_radius_m + r).powi(2);
    }
    first += m.tip_mass * m.tip_radius_m;
    let cos2 = m.precone_rad.cos().powi(2);
    let b = m.number_of_blades as f64;
    let rotor_inertia_kg_m2 =
        b * (second + m.tip_mass * m.tip_radius_m * m.tip_radius_m) * cos2 + m.hub_inertia_kg_m2;
    // Rotor CM along the shaft (downwind) from the apex, and its position from the tower top:
    // a point `d` downwind along the shaft from the yaw axis sits at (d cos tilt, Twr2Shft + d sin tilt).
    let rotor_mass_kg = m.hub_mass_kg + b * (blade_mass_kg + m.tip_mass);
    let d_rot =
        m.overhang_m + (b * first * m.precone_rad.sin() + m.hub_mass_kg * m.hub_cm) / rotor_mass_kg;
    RotorMass {
        blade_mass_kg,
        rotor_inertia_kg_m2,
        rotor_mass_kg,
        rotor_cm_m: [
            d_rot * m.shaft_tilt_rad.cos(),
            m.twr2shft + d_rot * m.shaft_tilt_rad.sin(),
        ],
        nodding_inertia_kg_m2: 0.5 * (rotor_inertia_kg_m2 - m.hub_inertia_kg_m2),
    }
}

/// The tower file, with the tower-top masses from the main file and the rotor.
fn read_tower(twr: &DeckFile, m: &MainFile, rotor: &RotorMass) -> Result<Tower, AeroError> {
    let n_tw = twr.usize("NTwInpSt")?;
    let adj_tw_ma = twr.f64("AdjTwMa")?;
    let adj_fa_st = twr.f64("AdjFASt")?;
    let hdr = twr.line_containing("DISTRIBUTED TOWER PROPERTIES")? + 1;
    let c_h = column(twr, hdr, "HtFract", "tower")?;
    let c_tm = column(twr, hdr, "TMassDen", "tower")?;
    let c_fa = column(twr, hdr, "TwFAStif", "tower")?;
    let rows = twr.table(
        hdr,
        1,
        n_tw,
        c_h.max(c_tm).max(c_fa) + 1,
        "DISTRIBUTED TOWER PROPERTIES",
    )?;
    let station_height_fraction: Vec<f64> = rows.iter().map(|r| r[c_h]).collect();
    check_fractions(twr, "HtFract", &station_height_fraction)?;
    let coeffs = |base: &str| -> Result<[f64; 5], AeroError> {
        let mut c = [0.0; 5];
        for (k, ci) in c.iter_mut().enumerate() {
            *ci = twr.f64(&format!("{base}({})", k + 2))?;
        }
        Ok(c)
    };
    Ok(Tower {
        tower_height_m: m.tower_ht,
        tower_base_height_m: m.tower_bs,
        tower_top_to_shaft_m: m.twr2shft,
        station_height_fraction,
        mass_density_kg_m: rows.iter().map(|r| r[c_tm] * adj_tw_ma).collect(),
        fa_stiffness_n_m2: rows.iter().map(|r| r[c_fa] * adj_fa_st).collect(),
        fa_mode1_coefficients: coeffs("TwFAM1Sh")?,
        fa_mode2_coefficients: coeffs("TwFAM2Sh")?,
        fa_stiffness_tuner: [
            twr.f64_any(&["FAStTunr(1)", "FAStTunr1"])?,
            twr.f64_any(&["FAStTunr(2)", "FAStTunr2"])?,
        ],
        fa_damping_ratio: [
            twr.f64_any(&["TwrFADmp(1)", "TwrFADmp1"])? / 100.0,
            twr.f64_any(&["TwrFADmp(2)", "TwrFADmp2"])? / 100.0,
        ],
        elastodyn_nodes: m.twr_nodes,
        top_mass_kg: m.nac_mass
            + m.hub_mass_kg
            + m.yaw_br_mass
            + m.number_of_blades as f64 * (rotor.blade_mass_kg + m.tip_mass),
        rotor_mass_kg: rotor.rotor_mass_kg,
        rotor_cm_m: rotor.rotor_cm_m,
        rotor_nodding_inertia_kg_m2: rotor.nodding_inertia_kg_m2,
        nacelle_mass_kg: m.nac_mass,
        nacelle_cm_m: m.nac_cm,
    })
}

/// Read the ElastoDyn file `ed_path` and the blade and tower files it names. `beamdyn` is
/// the `.fst`'s `BDBldFile(1)` when the deck runs BeamDyn blades.
pub fn read(
    ed_path: &Path,
    display: String,
    beamdyn: Option<&str>,
    files: &mut Vec<String>,
    warnings: &mut Vec<ImportWarning>,
) -> Result<ElastoDynData, AeroError> {
    let ed = DeckFile::read(ed_path, display)?;
    files.push(ed.display.clone());
    let dir = ed_path.parent().unwrap_or(Path::new("."));
    let m = read_main(&ed)?;
    check_dofs(&ed, m.number_of_blades, warnings)?;

    let bld = blade_file(&ed, dir, beamdyn, warnings)?;
    files.push(bld.display.clone());
    let blade_structure = read_blade(&bld, m.bld_nodes, m.tip_mass)?;
    let rotor = rotor_mass(&m, &blade_structure);

    let twr_name = ed.string("TwrFile")?;
    let twr = DeckFile::read(
        &dir.join(&twr_name),
        join_display(&display_dir(&ed.display), &twr_name),
    )?;
    files.push(twr.display.clone());
    let tower = read_tower(&twr, &m, &rotor)?;
    Ok(ElastoDynData {
        number_of_blades: m.number_of_blades,
        tip_radius_m: m.tip_radius_m,
        hub_radius_m: m.hub_radius_m,
        precone_rad: m.precone_rad,
        shaft_tilt_rad: m.shaft_tilt_rad,
        overhang_m: m.overhang_m,
        hub_mass_kg: m.hub_mass_kg,
        hub_inertia_kg_m2: m.hub_inertia_kg_m2,
        generator_inertia_kg_m2: m.generator_inertia_kg_m2,
        gearbox_efficiency: m.gearbox_efficiency,
        gearbox_ratio: m.gearbox_ratio,
        torsional_stiffness: m.torsional_stiffness,
        torsional_damping: m.torsional_damping,
        blade_mass_kg: rotor.blade_mass_kg,
        rotor_inertia_kg_m2: rotor.rotor_inertia_kg_m2,
        hub_height_m: m.tower_ht + m.twr2shft + m.overhang_m * m.shaft_tilt_rad.sin(),
        tower,
        blade_structure,
        gravity_m_s2: ed.f64("Gravity").ok(),
    })
}
