//! How the shipped turbines (`turbines/*.json`) are made from the shared OpenFAST decks.
//!
//! The test in this module re-imports both decks and checks the result equals the shipped
//! file, byte for byte. With `TOWERWSE_REGEN_TURBINES=1` it writes the files instead:
//!
//! ```text
//! TOWERWSE_REGEN_TURBINES=1 cargo test --lib aero::openfast::shipped
//! ```

use super::ImportOptions;
use crate::aero::turbine::SourceRef;

/// r-test-5 commit the decks were converted from.
const R_TEST_5: &str = "cc0bb3bcb6f1f81322a73cdb2abe0821b5947217";
/// OpenFAST commit (v5.0.0 build) that ran the decks and defines their input format.
const OPENFAST: &str = "2895884d2be01862173c88d70f86b358d2f1a50a";

/// Deck path relative to the shared folder (`/work/shared`, `../shared` from the main
/// checkout), and the import options, for a shipped turbine.
pub fn shipped(name: &str) -> Option<(&'static str, ImportOptions)> {
    match name {
        "nrel-5mw" => Some((
            "reference/openfast-runs/NREL5MW/U08_B_s1001/U08_B_s1001.fst",
            ImportOptions {
                name: "nrel-5mw".into(),
                description: "NREL 5 MW reference turbine, onshore (Jonkman et al. 2009, NREL/TP-500-38060), \
                              from the towerwse shared OpenFAST v5 deck openfast-runs/NREL5MW/U08_B_s1001 with \
                              ROSCO 2.10.6"
                    .into(),
                sources: vec![
                    SourceRef {
                        repo: "OpenFAST/r-test-5".into(),
                        commit: R_TEST_5.into(),
                        what: "5MW_Baseline / 5MW_Land_DLL_WTurb inputs (ElastoDyn, blade, tower, AeroDyn 15, airfoils), \
                               converted to the OpenFAST v5 input format"
                            .into(),
                    },
                    SourceRef {
                        repo: "OpenFAST/openfast".into(),
                        commit: OPENFAST.into(),
                        what: "OpenFAST v5.0.0 build that ran the deck (input format)".into(),
                    },
                    SourceRef {
                        repo: "NREL/ROSCO".into(),
                        commit: "v2.10.6 (tag; commit not recorded in the shared reference)".into(),
                        what: "DISCON.IN and Cp_Ct_Cq.NREL5MW.txt (Examples/Test_Cases/NREL-5MW)".into(),
                    },
                ],
                cut_in_wind_m_s: 3.0,
                cut_out_wind_m_s: 25.0,
                notes: vec!["cut-in 3 m/s, cut-out 25 m/s: Jonkman et al. 2009, NREL/TP-500-38060, Table 1-1".into()],
                unsteady_aero: true,
            },
        )),
        "windpact-1.5mw" => Some((
            "reference/openfast-runs/WP1.5MW/U08_B_s2001/U08_B_s2001.fst",
            ImportOptions {
                name: "windpact-1.5mw".into(),
                description: "WindPACT 1.5 MW baseline (Malcolm and Hansen), OpenFAST r-test WP_VSP_WTurb model, \
                              from the towerwse shared OpenFAST v5 deck openfast-runs/WP1.5MW/U08_B_s2001"
                    .into(),
                sources: vec![
                    SourceRef {
                        repo: "OpenFAST/r-test-5".into(),
                        commit: R_TEST_5.into(),
                        what: "WP_Baseline / WP_VSP_WTurb inputs (ElastoDyn, blade, tower, AeroDyn 15, airfoils, \
                               ServoDyn, pitch.ipt), converted to the OpenFAST v5 input format"
                            .into(),
                    },
                    SourceRef {
                        repo: "OpenFAST/openfast".into(),
                        commit: OPENFAST.into(),
                        what: "OpenFAST v5.0.0 build that ran the deck; modules/servodyn/src/PitchCntrl_ACH.f90 \
                               (meaning of pitch.ipt)"
                            .into(),
                    },
                ],
                cut_in_wind_m_s: 3.0,
                cut_out_wind_m_s: 25.0,
                notes: vec![
                    "cut-in 3 m/s, cut-out 25 m/s: assumed (not in the deck, not checked against the WindPACT reports)"
                        .into(),
                ],
                unsteady_aero: false,
            },
        )),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aero::openfast::import_openfast;
    use crate::aero::Turbine;
    use std::path::Path;

    #[test]
    fn reimport_equals_shipped_files() {
        let root = env!("CARGO_MANIFEST_DIR");
        let regen = std::env::var("TOWERWSE_REGEN_TURBINES").is_ok_and(|v| v == "1");
        for name in Turbine::builtin_names() {
            let (deck, opts) = shipped(name).expect("shipped options");
            let t = import_openfast(&crate::aero::shared_path(deck), &opts).expect("import");
            let text = t.to_json_string();
            let out = Path::new(root)
                .join("turbines")
                .join(format!("{name}.json"));
            if regen {
                std::fs::write(&out, &text).expect("write turbine");
                continue;
            }
            let shipped_text = std::fs::read_to_string(&out).expect("read shipped");
            assert!(
                text == shipped_text,
                "{name}: re-import differs from {}",
                out.display()
            );
            assert_eq!(t, Turbine::builtin(name).expect("builtin"));
        }
    }
}
