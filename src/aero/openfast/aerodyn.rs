//! AeroDyn 15 main file, blade file and AirfoilInfo polar files.

use std::f64::consts::PI;
use std::path::Path;

use super::text::{display_dir, join_display, DeckFile};
use super::ImportWarning;
use crate::aero::dynamic_inflow::DynamicInflow;
use crate::aero::error::AeroError;
use crate::aero::polar::Polar;
use crate::aero::unsteady::{UaCoefficients, UnsteadyAero};

/// What the importer takes from AeroDyn.
#[derive(Debug, Clone)]
pub struct AeroDynData {
    /// `AirDens` (when it is a number) [kg/m^3].
    pub air_density_kg_m3: Option<f64>,
    /// Blade nodes: `(BlSpn [m], chord [m], twist [rad], airfoil index 0-based,
    /// BlCrvAC [m])`.
    pub nodes: Vec<(f64, f64, f64, usize, f64)>,
    /// Polars in `AFNames` order.
    pub airfoils: Vec<Polar>,
    /// The unsteady airfoil model, when `UA_Mod` asks for one the simulator has and every
    /// airfoil has its coefficients.
    pub unsteady_aero: Option<UnsteadyAero>,
    /// The dynamic BEM, when the deck runs one the simulator has.
    pub dynamic_inflow: Option<DynamicInflow>,
    /// Why the deck's unsteady airfoil model or dynamic BEM is not used, when it is not.
    pub notes: Vec<String>,
}

/// The dynamic BEM the deck runs: `Wake_Mod` 1 (BEMT) with `DBEMT_Mod` 1 or 2, as
/// OpenFAST v4 and later read it (a legacy `WakeMod` 2 means BEMT with `DBEMT_Mod`,
/// `WakeMod` 1 turns it off), with `tau1_const`. `DBEMT_Mod` 0 and −1 (frozen wake, for
/// linearisation) are quasi-steady; 3 (the continuous formulation) is not implemented and
/// gets a note.
fn read_dynamic_inflow(
    ad: &DeckFile,
    notes: &mut Vec<String>,
) -> Result<Option<DynamicInflow>, AeroError> {
    let bemt = match ad.i64("Wake_Mod") {
        Ok(w) => w == 1,
        Err(_) => match ad.i64("WakeMod") {
            Ok(w) => w == 2,
            Err(_) => false,
        },
    };
    if !bemt {
        return Ok(None);
    }
    let mode = match ad.i64("DBEMT_Mod") {
        Ok(m) => m,
        Err(_) => return Ok(None),
    };
    match mode {
        1 | 2 => Ok(Some(DynamicInflow {
            dbemt_mod: mode as u32,
            tau1_const_s: if mode == 1 {
                ad.f64("tau1_const")?
            } else {
                ad.f64("tau1_const").unwrap_or(0.0)
            },
        })),
        3 => {
            notes.push(format!(
                "{}: DBEMT_Mod = 3 (continuous formulation) is not implemented; the simulator's \
                 induction is quasi-steady",
                ad.display
            ));
            Ok(None)
        }
        _ => Ok(None),
    }
}

/// The wake model: BEM (with or without DBEMT) is what the simulator has; OLAF (free vortex
/// wake) and no induction get a warning (the simulator runs its BEM), any other value an error.
/// v4/v5 `Wake_Mod` {0 none, 1 BEMT, 3 OLAF}; v3 `WakeMod` {0, 1 BEMT, 2 DBEMT, 3 OLAF}.
fn check_wake(ad: &DeckFile, warnings: &mut Vec<ImportWarning>) -> Result<(), AeroError> {
    let (key, i, v) = ad.find_any(&["Wake_Mod", "WakeMod"])?;
    let w = ad.i64(key)?;
    let known: &[i64] = if key == "Wake_Mod" {
        &[0, 1, 3]
    } else {
        &[0, 1, 2, 3]
    };
    if !known.contains(&w) {
        return Err(ad.unsupported_at(
            i,
            key,
            &v,
            &format!("not a wake model of this OpenFAST generation ({known:?})"),
        ));
    }
    let instead = match w {
        3 => "the free vortex wake (OLAF) is not represented: the simulator and the rotor table use BEM",
        0 => "the deck runs without induction; the simulator and the rotor table use BEM induction",
        _ => return Ok(()),
    };
    warnings.push(ImportWarning::new(ad.at_display(i), key, &v, instead));
    Ok(())
}

/// The unsteady airfoil model number: v4/v5 `UA_Mod`; v3 `AFAeroMod` (1 steady, 2
/// Beddoes-Leishman) with `UAMod`.
fn unsteady_switch(ad: &DeckFile) -> Result<usize, AeroError> {
    if ad.find("UA_Mod").is_ok() {
        return ad.usize("UA_Mod");
    }
    let (i, v) = ad.find("AFAeroMod")?;
    match v.as_str() {
        "1" => Ok(0),
        "2" => ad.usize("UAMod"),
        _ => Err(ad.unsupported_at(
            i,
            "AFAeroMod",
            &v,
            "AFAeroMod is 1 (steady) or 2 (Beddoes-Leishman unsteady)",
        )),
    }
}

/// AeroDyn's `SpdSound` default [m/s].
const DEFAULT_SPEED_OF_SOUND_M_S: f64 = 335.0;

/// The unsteady-airfoil coefficients of the first table (`InclUAdata = True`), with
/// AirfoilInfo's defaults where the file says `default`; `None` without them.
fn read_unsteady(af: &DeckFile) -> Result<Option<UaCoefficients>, AeroError> {
    let included = af.string("InclUAdata")?;
    if !matches!(
        included.to_ascii_lowercase().as_str(),
        "true" | "t" | ".true."
    ) {
        return Ok(None);
    }
    let deg = PI / 180.0;
    let c = UaCoefficients {
        alpha0_rad: af.f64("alpha0")? * deg,
        cn_alpha_per_rad: af.f64("C_nalpha")?,
        t_f0: af.f64_or_default("T_f0", 3.0)?,
        t_v0: af.f64_or_default("T_V0", 6.0)?,
        t_p: af.f64_or_default("T_p", 1.7)?,
        t_vl: af.f64_or_default("T_VL", 11.0)?,
        b1: af.f64_or_default("b1", 0.14)?,
        b2: af.f64_or_default("b2", 0.53)?,
        a1: af.f64_or_default("A1", 0.3)?,
        a2: af.f64_or_default("A2", 0.7)?,
        cn1: af.f64("Cn1")?,
        cn2: af.f64("Cn2")?,
        st_sh: af.f64_or_default("St_sh", 0.19)?,
        cd0: af.f64("Cd0")?,
        cutout_rad: af.f64_or_default("UACutout", 45.0)? * deg,
        filter_cutoff: af.f64_or_default("filtCutOff", UaCoefficients::DEFAULT_FILTER_CUTOFF)?,
    };
    if let Some((field, value, reason)) = c.invalid() {
        return Err(af.bad(field, &value.to_string(), reason));
    }
    Ok(Some(c))
}

fn column(file: &DeckFile, header_line: usize, name: &str) -> Result<usize, AeroError> {
    file.lines
        .get(header_line)
        .and_then(|l| l.split_whitespace().position(|c| c == name))
        .ok_or_else(|| file.missing(&format!("blade table column {name}")))
}

/// Read an AirfoilInfo file (first table only, as AeroDyn does with `AFTabMod = 1`).
/// `cols` are the 1-based `InCol_Alfa`, `InCol_Cl`, `InCol_Cd`, `InCol_Cm` (0 = no Cm).
pub fn read_airfoil(
    path: &Path,
    display: String,
    cols: [usize; 4],
    files: &mut Vec<String>,
) -> Result<Polar, AeroError> {
    let af = DeckFile::read(path, display)?;
    files.push(af.display.clone());
    let num_tabs = af.usize("NumTabs")?;
    if num_tabs == 0 {
        return Err(af.bad("NumTabs", "0", "needs at least one table"));
    }
    let (i, n) = af.find("NumAlf")?;
    let n: usize = n
        .parse()
        .map_err(|_| af.bad("NumAlf", &n, "not a non-negative integer"))?;
    if n < 2 {
        return Err(af.bad("NumAlf", &n.to_string(), "needs at least 2 rows"));
    }
    let need = cols.iter().copied().max().unwrap_or(3);
    let rows = af.table(i, 0, n, need, "polar table")?;
    let pick = |c: usize| -> Vec<f64> { rows.iter().map(|r| r[c - 1]).collect() };
    let alpha_rad: Vec<f64> = pick(cols[0]).iter().map(|a| a * PI / 180.0).collect();
    if let Some(k) = (1..n).find(|&k| alpha_rad[k] <= alpha_rad[k - 1]) {
        return Err(af.bad(
            &format!("polar table row {} (alpha)", k + 1),
            &format!("{}", rows[k][cols[0] - 1]),
            "angles of attack must increase",
        ));
    }
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let polar = Polar {
        name,
        alpha_rad,
        cl: pick(cols[1]),
        cd: pick(cols[2]),
        cm: if cols[3] > 0 {
            Some(pick(cols[3]))
        } else {
            None
        },
        unsteady: read_unsteady(&af)?,
    };
    polar
        .validate()
        .map_err(|reason| af.bad("polar table", "", &reason.to_string()))?;
    Ok(polar)
}

/// Read the AeroDyn 15 file, its blade-1 file and all airfoil files.
pub fn read(
    ad_path: &Path,
    display: String,
    files: &mut Vec<String>,
    warnings: &mut Vec<ImportWarning>,
) -> Result<AeroDynData, AeroError> {
    let ad = DeckFile::read(ad_path, display)?;
    files.push(ad.display.clone());
    let dir = ad_path.parent().unwrap_or(Path::new("."));
    let ddir = display_dir(&ad.display);

    let air_density_kg_m3 = ad
        .string("AirDens")
        .ok()
        .and_then(|v| super::text::parse_f64(&v));
    let tab_mod = ad.usize("AFTabMod")?;
    if tab_mod != 1 {
        return Err(AeroError::Unsupported {
            file: ad.path.clone(),
            field: "AFTabMod".into(),
            value: tab_mod.to_string(),
            reason: "only 1 (first table, interpolation in AoA) is read".into(),
        });
    }
    let cols = [
        ad.usize("InCol_Alfa")?,
        ad.usize("InCol_Cl")?,
        ad.usize("InCol_Cd")?,
        ad.usize("InCol_Cm")?,
    ];
    if cols[..3].contains(&0) {
        return Err(ad.bad(
            "InCol_Alfa/Cl/Cd",
            &format!("{cols:?}"),
            "columns must be >= 1",
        ));
    }
    let n_af = ad.usize("NumAFfiles")?;
    let (i_af, first) = ad.find("AFNames")?;
    let mut names = vec![first];
    for k in 1..n_af {
        let line = ad
            .lines
            .get(i_af + k)
            .ok_or_else(|| ad.missing(&format!("AFNames entry {}", k + 1)))?;
        let t = line.trim();
        let name = t
            .strip_prefix('"')
            .and_then(|s| s.split('"').next())
            .unwrap_or_else(|| t.split_whitespace().next().unwrap_or(""));
        if name.is_empty() {
            return Err(ad.bad(&format!("AFNames entry {}", k + 1), t, "no file name"));
        }
        names.push(name.to_string());
    }
    let airfoils = names
        .iter()
        .map(|n| read_airfoil(&dir.join(n), join_display(&ddir, n), cols, files))
        .collect::<Result<Vec<_>, _>>()?;

    let mut notes = Vec::new();
    check_wake(&ad, warnings)?;
    let ua_mod = unsteady_switch(&ad)?;
    let unsteady_aero = if ua_mod == 0 {
        None
    } else {
        let flookup = ad.string("FLookup")?.to_ascii_lowercase();
        let missing = airfoils.iter().find(|p| p.unsteady.is_none());
        let why = if ua_mod != 3 {
            Some(format!(
                "UA_Mod = {ua_mod} is not implemented (only 3, Beddoes-Leishman Minnema/Pierce)"
            ))
        } else if !matches!(flookup.as_str(), "true" | "t" | ".true.") {
            Some("FLookup = False (the S1-S4 fits) is not implemented".to_string())
        } else {
            missing.map(|p| {
                format!(
                    "UA_Mod = 3 asks for the unsteady airfoil model, but airfoil {} has no UA coefficients (InclUAdata)",
                    p.name
                )
            })
        };
        match why {
            Some(why) => {
                notes.push(format!(
                    "{}: {why}; the simulator uses the quasi-steady polars",
                    ad.display
                ));
                None
            }
            None => Some(UnsteadyAero {
                ua_mod: 3,
                speed_of_sound_m_s: ad.f64_or_default("SpdSound", DEFAULT_SPEED_OF_SOUND_M_S)?,
            }),
        }
    };

    let dynamic_inflow = read_dynamic_inflow(&ad, &mut notes)?;

    let bl_name = ad.string("ADBlFile(1)")?;
    let bl = DeckFile::read(&dir.join(&bl_name), join_display(&ddir, &bl_name))?;
    files.push(bl.display.clone());
    let (i, n) = bl.find("NumBlNds")?;
    let n: usize = n
        .parse()
        .map_err(|_| bl.bad("NumBlNds", &n, "not a non-negative integer"))?;
    let hdr = i + 1;
    let c_span = column(&bl, hdr, "BlSpn")?;
    let c_tw = column(&bl, hdr, "BlTwist")?;
    let c_ch = column(&bl, hdr, "BlChord")?;
    let c_af = column(&bl, hdr, "BlAFID")?;
    let c_crv = column(&bl, hdr, "BlCrvAC")?;
    let need = c_span.max(c_tw).max(c_ch).max(c_af).max(c_crv) + 1;
    let rows = bl.table(hdr, 1, n, need, "blade table")?;
    let mut nodes = Vec::with_capacity(n);
    for (k, r) in rows.iter().enumerate() {
        let id = r[c_af];
        if id.fract() != 0.0 || id < 1.0 || id as usize > airfoils.len() {
            return Err(bl.bad(
                &format!("blade table row {} BlAFID", k + 1),
                &id.to_string(),
                &format!("must be an integer in 1..={}", airfoils.len()),
            ));
        }
        if r[c_ch] <= 0.0 {
            return Err(bl.bad(
                &format!("blade table row {} BlChord", k + 1),
                &r[c_ch].to_string(),
                "must be > 0",
            ));
        }
        if k > 0 && r[c_span] <= rows[k - 1][c_span] {
            return Err(bl.bad(
                &format!("blade table row {} BlSpn", k + 1),
                &r[c_span].to_string(),
                "must increase",
            ));
        }
        nodes.push((
            r[c_span],
            r[c_ch],
            r[c_tw] * PI / 180.0,
            id as usize - 1,
            r[c_crv],
        ));
    }
    Ok(AeroDynData {
        air_density_kg_m3,
        nodes,
        airfoils,
        unsteady_aero,
        dynamic_inflow,
        notes,
    })
}
