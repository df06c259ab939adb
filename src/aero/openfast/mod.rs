//! Importer from an OpenFAST deck into a [`Turbine`].
//!
//! Follows the deck as OpenFAST does: the `.fst` names ElastoDyn (`EDFile`), AeroDyn 15
//! (`AeroFile`) and ServoDyn (`ServoFile`); ElastoDyn names the blade (`BldFile(1)`) and
//! tower (`TwrFile`) files; AeroDyn names the airfoil files (`AFNames`) and the blade file
//! (`ADBlFile(1)`); ServoDyn names ROSCO's `DISCON.IN` (`DLL_InFile`) or, for
//! `PCMode = 3`, `pitch.ipt` sits beside the `.fst`. Relative names resolve against the
//! directory of the file that names them. A missing file or keyword is an error naming both.
//!
//! What it computes on the way (ElastoDyn's discretisation, `BldNodes` elements of length
//! `(TipRad − HubRad)/BldNodes`, mass density linear in the span fraction, times `AdjBlMs`):
//! blade mass `Σ m_j Δr`, rotor inertia `B Σ m_j Δr (HubRad + r_j)² cos²(PreCone) + HubIner`,
//! tower-top mass `NacMass + HubMass + YawBrMass + B·blade mass`, hub height
//! `TowerHt + Twr2Shft + OverHang sin(ShftTilt)`, rotor CM `d` downwind along the shaft from
//! the yaw axis, `d = OverHang + (B S₁ sin(PreCone) + HubMass HubCM)/rotor mass` (S₁ the
//! blade's first mass moment about the apex), at `(d cos(ShftTilt), Twr2Shft + d sin(ShftTilt))`
//! from the tower top, and rotor nodding inertia `½ (RotIner − HubIner)`.
//!
//! Values an OpenFAST deck does not hold (cut-in and cut-out wind speeds, the source
//! repository and commit) come from [`ImportOptions`], with a note saying where from.

pub mod aerodyn;
pub mod elastodyn;
pub mod fst;
pub mod servodyn;
pub mod shipped;
pub mod text;

use std::path::Path;

use self::text::{join_display, DeckFile};
use super::error::AeroError;
use super::turbine::{
    BladeStation, Drivetrain, Environment, Operation, Provenance, Rotor, SourceRef, Turbine,
    SCHEMA_VERSION,
};

/// What the caller supplies beyond the deck.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportOptions {
    /// Turbine name.
    pub name: String,
    /// One-line description for the provenance.
    pub description: String,
    /// Source repositories and commits.
    pub sources: Vec<SourceRef>,
    /// Cut-in wind speed [m/s].
    pub cut_in_wind_m_s: f64,
    /// Cut-out wind speed [m/s].
    pub cut_out_wind_m_s: f64,
    /// Notes on values set outside the deck (for example where cut-in/out came from).
    pub notes: Vec<String>,
    /// Run the deck's unsteady airfoil model (`UA_Mod` 3) in the simulator; off: the
    /// quasi-steady polars, with the coefficients kept in the polars and a note. The
    /// shipped turbines have it off (README "Simulator fidelity with ROSCO in the loop").
    pub unsteady_aero: bool,
}

/// Something in the deck the towerwse turbine cannot represent, and what the import did
/// instead. Written into the turbine's provenance notes, and printed by the command line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ImportWarning {
    /// File and line, `path:line`, the path relative to the `.fst` directory.
    pub location: String,
    /// The OpenFAST keyword.
    pub field: String,
    /// Its value in the deck.
    pub value: String,
    /// What is not represented and what is done instead.
    pub instead: String,
}

impl ImportWarning {
    /// A warning at `location` (`path:line`) on `field` = `value`.
    pub fn new(location: String, field: &str, value: &str, instead: &str) -> ImportWarning {
        ImportWarning {
            location,
            field: field.to_string(),
            value: value.to_string(),
            instead: instead.to_string(),
        }
    }
}

impl std::fmt::Display for ImportWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}: `{}` = {}: {}",
            self.location, self.field, self.value, self.instead
        )
    }
}

/// An imported turbine and the warnings of its import (also in its provenance notes).
#[derive(Debug, Clone)]
pub struct Imported {
    /// The turbine (validated).
    pub turbine: Turbine,
    /// What the import could not represent.
    pub warnings: Vec<ImportWarning>,
}

/// Cut-in wind speed assumed for a deck that does not say [m/s] (OpenFAST decks do not).
pub const ASSUMED_CUT_IN_M_S: f64 = 3.0;
/// Cut-out wind speed assumed for a deck that does not say [m/s].
pub const ASSUMED_CUT_OUT_M_S: f64 = 25.0;

impl ImportOptions {
    /// Options for a user's deck `fst_path`: the name (default: the `.fst` file stem),
    /// cut-in 3 m/s and cut-out 25 m/s (assumed, with a note saying so: a deck does not hold
    /// them), the deck's path as source, and the quasi-steady polars (as the shipped
    /// WindPACT; `UA_Mod` is kept as a note).
    pub fn for_deck(fst_path: &Path, name: Option<&str>) -> ImportOptions {
        let stem = fst_path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "imported".into());
        ImportOptions {
            name: name.map(str::to_string).unwrap_or(stem),
            description: format!(
                "imported from the OpenFAST deck {} by towerwse import-turbine",
                fst_path.display()
            ),
            sources: vec![SourceRef {
                repo: "(local deck)".into(),
                commit: "(not recorded)".into(),
                what: format!("OpenFAST deck {}", fst_path.display()),
            }],
            cut_in_wind_m_s: ASSUMED_CUT_IN_M_S,
            cut_out_wind_m_s: ASSUMED_CUT_OUT_M_S,
            notes: vec![format!(
                "cut-in {ASSUMED_CUT_IN_M_S} m/s, cut-out {ASSUMED_CUT_OUT_M_S} m/s: assumed by \
                 import-turbine (an OpenFAST deck does not hold them)"
            )],
            unsteady_aero: false,
        }
    }
}

/// Import the deck whose top file is `fst_path` (the warnings are in the provenance notes).
pub fn import_openfast(fst_path: &Path, options: &ImportOptions) -> Result<Turbine, AeroError> {
    import_deck(fst_path, options).map(|i| i.turbine)
}

/// Import the deck whose top file is `fst_path`, with the warnings of the import.
pub fn import_deck(fst_path: &Path, options: &ImportOptions) -> Result<Imported, AeroError> {
    let mut files = Vec::new();
    let mut warnings = Vec::new();
    let fst_name = fst_path
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let fst = DeckFile::read(fst_path, fst_name)?;
    files.push(fst.display.clone());
    let dir = fst_path.parent().unwrap_or(Path::new("."));
    let top = fst::read(&fst, &mut warnings)?;
    let (ed_name, ad_name, sd_name) = (&top.elastodyn, &top.aerodyn, &top.servodyn);

    let ed = elastodyn::read(
        &dir.join(ed_name),
        join_display("", ed_name),
        top.beamdyn_blade.as_deref(),
        &mut files,
        &mut warnings,
    )?;
    let gravity_m_s2 = top
        .gravity_m_s2
        .or(ed.gravity_m_s2)
        .ok_or_else(|| fst.missing("Gravity"))?;
    let ad = aerodyn::read(
        &dir.join(ad_name),
        join_display("", ad_name),
        &mut files,
        &mut warnings,
    )?;
    let sd = servodyn::read(
        &dir.join(sd_name),
        join_display("", sd_name),
        dir,
        ed.gearbox_ratio,
        &mut files,
    )?;

    let air_density_kg_m3 = top
        .air_density_kg_m3
        .or(ad.air_density_kg_m3)
        .ok_or_else(|| fst.missing("AirDens"))?;
    let blade = ad
        .nodes
        .iter()
        .map(|&(span, chord, twist, af, prebend)| BladeStation {
            radius_m: ed.hub_radius_m + span,
            chord_m: chord,
            twist_rad: twist,
            airfoil: af,
            prebend_m: prebend,
        })
        .collect();
    let rated_rotor_speed_rad_s = sd.pitch.reference_generator_speed_rad_s / ed.gearbox_ratio;
    let mut notes = options.notes.clone();
    notes.extend(sd.notes.iter().cloned());
    notes.extend(ad.notes.iter().cloned());
    let unsteady_aero = ad.unsteady_aero.filter(|_| options.unsteady_aero);
    if ad.unsteady_aero.is_some() && unsteady_aero.is_none() {
        notes.push(
            "the deck's unsteady airfoil model (UA_Mod 3) is not run: quasi-steady polars \
             (ImportOptions::unsteady_aero off; its coefficients are in the polars)"
                .into(),
        );
    }
    notes.push(
        "rated_rotor_speed_rad_s = max_rotor_speed_rad_s = pitch-controller reference generator speed / GBRatio".into(),
    );
    notes.extend(warnings.iter().map(|w| format!("import warning: {w}")));
    let turbine = Turbine {
        schema_version: SCHEMA_VERSION,
        name: options.name.clone(),
        provenance: Provenance {
            description: options.description.clone(),
            sources: options.sources.clone(),
            files,
            notes,
        },
        environment: Environment {
            air_density_kg_m3,
            gravity_m_s2,
        },
        rotor: Rotor {
            number_of_blades: ed.number_of_blades,
            rotor_radius_m: ed.tip_radius_m,
            hub_radius_m: ed.hub_radius_m,
            precone_rad: ed.precone_rad,
            shaft_tilt_rad: ed.shaft_tilt_rad,
            overhang_m: ed.overhang_m,
            hub_height_m: ed.hub_height_m,
            blade,
            blade_structure: Some(ed.blade_structure),
        },
        airfoils: ad.airfoils,
        unsteady_aero,
        dynamic_inflow: ad.dynamic_inflow,
        drivetrain: Drivetrain {
            gearbox_ratio: ed.gearbox_ratio,
            gearbox_efficiency: ed.gearbox_efficiency,
            generator_efficiency: sd.generator_efficiency,
            rotor_inertia_kg_m2: ed.rotor_inertia_kg_m2,
            generator_inertia_hss_kg_m2: ed.generator_inertia_kg_m2,
            torsional_stiffness_n_m_per_rad: ed.torsional_stiffness,
            torsional_damping_n_m_s_per_rad: ed.torsional_damping,
            blade_mass_kg: ed.blade_mass_kg,
            hub_mass_kg: ed.hub_mass_kg,
        },
        operation: Operation {
            rated_power_w: sd.rated_power_w,
            rated_rotor_speed_rad_s,
            min_rotor_speed_rad_s: sd.min_rotor_speed_rad_s,
            max_rotor_speed_rad_s: rated_rotor_speed_rad_s,
            cut_in_wind_m_s: options.cut_in_wind_m_s,
            cut_out_wind_m_s: options.cut_out_wind_m_s,
            fine_pitch_rad: sd.fine_pitch_rad,
        },
        torque_controller: sd.torque,
        pitch_controller: sd.pitch,
        tower: ed.tower,
    };
    turbine.validate()?;
    Ok(Imported { turbine, warnings })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aero::shared_path;
    use std::path::PathBuf;

    fn copy_dir(from: &Path, to: &Path) {
        std::fs::create_dir_all(to).expect("mkdir");
        for e in std::fs::read_dir(from).expect("read_dir") {
            let e = e.expect("entry");
            let p = e.path();
            let name = e.file_name();
            if p.is_dir() {
                copy_dir(&p, &to.join(&name));
            } else if !name.to_string_lossy().ends_with(".bts")
                && !name.to_string_lossy().ends_with(".outb")
            {
                std::fs::copy(&p, to.join(&name)).expect("copy");
            }
        }
    }

    /// A scratch copy of the WindPACT deck (without the large binaries).
    fn wp_copy() -> (tempfile::TempDir, PathBuf) {
        let src = shared_path("reference/openfast-runs/WP1.5MW");
        let dir = tempfile::tempdir().expect("tempdir");
        copy_dir(&src.join("common"), &dir.path().join("common"));
        copy_dir(&src.join("U08_B_s2001"), &dir.path().join("U08_B_s2001"));
        let fst = dir.path().join("U08_B_s2001/U08_B_s2001.fst");
        (dir, fst)
    }

    fn edit(path: &Path, f: impl Fn(&str) -> String) {
        let s = std::fs::read_to_string(path).expect("read");
        std::fs::write(path, f(&s)).expect("write");
    }

    #[test]
    fn elastodyn_integrals_match_elastodyn_summary() {
        // ElastoDyn's own .ED.sum values (see the shared reference README, section 4).
        for (name, blade, rot_iner, top) in [
            ("nrel-5mw", 17_536.614, 38_677_040.613, 349_389.842),
            ("windpact-1.5mw", 3_912.59, 2_962_443.885, 78_055.77),
        ] {
            let (deck, opts) = shipped::shipped(name).expect("options");
            let t = import_openfast(&shared_path(deck), &opts).expect("import");
            assert!(
                (t.drivetrain.blade_mass_kg - blade).abs() < 0.01,
                "{name} blade"
            );
            assert!(
                (t.drivetrain.rotor_inertia_kg_m2 - rot_iner).abs() < 1.0,
                "{name} inertia"
            );
            assert!((t.tower.top_mass_kg - top).abs() < 0.01, "{name} top mass");
        }
    }

    /// `UA_Mod` 3 with every airfoil's coefficients: the unsteady model, when asked for;
    /// one airfoil without them: quasi-steady, and the note names that airfoil.
    #[test]
    fn the_unsteady_airfoil_model_needs_every_airfoils_coefficients() {
        let (_d, fst) = wp_copy();
        let opts = ImportOptions {
            unsteady_aero: true,
            ..shipped::shipped("windpact-1.5mw").expect("o").1
        };
        let t = import_openfast(&fst, &opts).expect("import");
        let ua = t.unsteady_aero.expect("UA_Mod 3 in the deck");
        assert_eq!((ua.ua_mod, ua.speed_of_sound_m_s), (3, 335.0));
        let s818 = t
            .airfoils
            .iter()
            .find(|p| p.name == "s818_2703")
            .expect("s818");
        let c = s818.unsteady.expect("coefficients");
        assert_eq!((c.cn_alpha_per_rad, c.b1, c.a1), (6.1084, 0.14, 0.3));
        assert!((c.cutout_rad - 45f64.to_radians()).abs() < 1e-12);
        let shipped_default =
            import_openfast(&fst, &shipped::shipped("windpact-1.5mw").expect("o").1)
                .expect("import");
        assert!(shipped_default.unsteady_aero.is_none());
        let af = fst
            .parent()
            .unwrap()
            .join("../common/Airfoils/s818_2703.dat");
        edit(&af, |s| {
            s.replacen("True          InclUAdata", "False         InclUAdata", 1)
        });
        let t = import_openfast(&fst, &opts).expect("import");
        assert!(t.unsteady_aero.is_none());
        let note = t
            .provenance
            .notes
            .iter()
            .find(|n| n.contains("UA_Mod = 3"))
            .expect("a note on the missing coefficients");
        assert!(
            note.contains("s818_2703") && note.contains("quasi-steady"),
            "{note}"
        );
    }

    /// `Wake_Mod` 1 with `DBEMT_Mod` 1 or 2 runs the dynamic BEM (with `tau1_const`);
    /// `DBEMT_Mod` 0 (the WindPACT deck) does not; 3 is not implemented and gets a note.
    #[test]
    fn the_dynamic_bem_follows_dbemt_mod() {
        let (_d, fst) = wp_copy();
        let opts = shipped::shipped("windpact-1.5mw").expect("o").1;
        let t = import_openfast(&fst, &opts).expect("import");
        assert!(t.dynamic_inflow.is_none());
        let ad = fst
            .parent()
            .unwrap()
            .join("../common/WP_Baseline_AeroDyn.dat");
        let set = |m: &str| {
            edit(&ad, |s| {
                let l = s
                    .lines()
                    .find(|l| l.contains(" DBEMT_Mod "))
                    .unwrap()
                    .to_string();
                s.replacen(&l, &format!("{m}   DBEMT_Mod   - dynamic BEM"), 1)
            })
        };
        set("2");
        let t = import_openfast(&fst, &opts).expect("import");
        let d = t.dynamic_inflow.expect("DBEMT_Mod 2");
        assert_eq!((d.dbemt_mod, d.tau1_const_s), (2, 4.0));
        set("3");
        let t = import_openfast(&fst, &opts).expect("import");
        assert!(t.dynamic_inflow.is_none());
        assert!(t
            .provenance
            .notes
            .iter()
            .any(|n| n.contains("DBEMT_Mod = 3")));
    }

    #[test]
    fn missing_field_names_file_and_field() {
        let (_d, fst) = wp_copy();
        let ed = fst.with_file_name("WP_VSP_WTurb_ElastoDyn.dat");
        edit(&ed, |s| {
            s.lines()
                .filter(|l| !l.contains(" TipRad "))
                .collect::<Vec<_>>()
                .join("\n")
        });
        let e =
            import_openfast(&fst, &shipped::shipped("windpact-1.5mw").expect("o").1).unwrap_err();
        let msg = e.to_string();
        assert!(matches!(e, AeroError::MissingField { .. }), "{msg}");
        assert!(
            msg.contains("WP_VSP_WTurb_ElastoDyn.dat") && msg.contains("TipRad"),
            "{msg}"
        );
    }

    #[test]
    fn missing_file_names_the_file() {
        let (d, fst) = wp_copy();
        std::fs::remove_file(d.path().join("common/Airfoils/s825_2103.dat")).expect("rm");
        let e =
            import_openfast(&fst, &shipped::shipped("windpact-1.5mw").expect("o").1).unwrap_err();
        let msg = e.to_string();
        assert!(
            matches!(e, AeroError::Io { .. }) && msg.contains("s825_2103.dat"),
            "{msg}"
        );
    }

    #[test]
    fn bad_values_are_refused_with_row() {
        let (d, fst) = wp_copy();
        let bl = d.path().join("common/WP_Baseline_AeroDyn_blade.dat");
        // Airfoil id 9 on the third node: only 4 airfoils exist.
        edit(&bl, |s| {
            s.replacen("2.2690000E+00       2", "2.2690000E+00       9", 1)
        });
        let e =
            import_openfast(&fst, &shipped::shipped("windpact-1.5mw").expect("o").1).unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains("row 3 BlAFID") && msg.contains("WP_Baseline_AeroDyn_blade.dat"),
            "{msg}"
        );
        let (_d2, fst2) = wp_copy();
        let sd = fst2.with_file_name("WP_VSP_WTurb_ServoDyn.dat");
        edit(&sd, |s| {
            s.replacen("          3   PCMode", "          0   PCMode", 1)
        });
        let e =
            import_openfast(&fst2, &shipped::shipped("windpact-1.5mw").expect("o").1).unwrap_err();
        assert!(
            matches!(e, AeroError::Unsupported { ref field, .. } if field == "PCMode"),
            "{e}"
        );
    }
}
