//! Malformed and unsupported OpenFAST decks: every one gets an error (or, for what the
//! turbine cannot represent, a warning) naming the file, the line and the field; no deck
//! panics the importer. On a scratch copy of the IEA-3.4-130-RWT deck (v3.4 format).

mod support;

use std::path::{Path, PathBuf};
use towerwse::aero::error::AeroError;
use towerwse::aero::openfast::{import_deck, ImportOptions, Imported};

/// A scratch copy of the IEA-3.4 deck (without the TurbSim inputs and airfoil coordinates).
fn deck_copy() -> Option<(tempfile::TempDir, PathBuf)> {
    let src = support::shared("reference/iea-3.4-130-rwt/openfast")?;
    let dir = tempfile::tempdir().unwrap();
    let copy = |from: &Path, to: &Path| {
        std::fs::create_dir_all(to).unwrap();
        for e in std::fs::read_dir(from).unwrap() {
            let p = e.unwrap().path();
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            if p.is_file() && !name.contains("Coords") {
                std::fs::copy(&p, to.join(&name)).unwrap();
            }
        }
    };
    copy(&src, dir.path());
    copy(&src.join("Airfoils"), &dir.path().join("Airfoils"));
    let fst = dir.path().join("IEA-3.4-130-RWT.fst");
    Some((dir, fst))
}

fn import(fst: &Path) -> Result<Imported, AeroError> {
    import_deck(fst, &ImportOptions::for_deck(fst, None))
}

fn edit(path: &Path, f: impl Fn(&str) -> String) {
    let s = std::fs::read_to_string(path).unwrap();
    std::fs::write(path, f(&s)).unwrap();
}

/// Replace the value of the module-input line whose keyword is `key`.
fn set(path: &Path, key: &str, value: &str) {
    edit(path, |s| {
        s.lines()
            .map(|l| {
                let mut w = l.split_whitespace();
                match (w.next(), w.next()) {
                    (Some(_), Some(k)) if k == key => format!("{value}   {key}   - edited"),
                    _ => l.to_string(),
                }
            })
            .collect::<Vec<_>>()
            .join("\n")
    })
}

/// The 1-based line of `key` in `path`.
fn line_of(path: &Path, key: &str) -> usize {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .position(|l| l.split_whitespace().nth(1) == Some(key))
        .unwrap()
        + 1
}

#[test]
fn the_unedited_deck_imports_without_warnings() {
    let Some((_d, fst)) = deck_copy() else { return };
    let i = import(&fst).expect("import");
    assert!(i.warnings.is_empty(), "{:?}", i.warnings);
}

/// A switch value no OpenFAST generation has: an error at its file and line.
#[test]
fn unknown_switches_name_file_and_line() {
    let Some((d, fst)) = deck_copy() else { return };
    let ad = d.path().join("IEA-3.4-130-RWT_AeroDyn15.dat");
    set(&ad, "WakeMod", "7");
    let e = import(&fst).unwrap_err();
    let msg = e.to_string();
    let at = format!("IEA-3.4-130-RWT_AeroDyn15.dat:{}", line_of(&ad, "WakeMod"));
    assert!(matches!(e, AeroError::Unsupported { .. }), "{msg}");
    assert!(msg.contains(&at) && msg.contains("WakeMod"), "{msg}");

    let Some((d, fst)) = deck_copy() else { return };
    set(&fst, "CompElast", "9");
    let msg = import(&fst).unwrap_err().to_string();
    let at = format!("IEA-3.4-130-RWT.fst:{}", line_of(&fst, "CompElast"));
    assert!(msg.contains(&at) && msg.contains("CompElast"), "{msg}");

    let sd = d.path().join("IEA-3.4-130-RWT_ServoDyn.dat");
    set(&fst, "CompElast", "1");
    set(&sd, "PCMode", "4");
    let msg = import(&fst).unwrap_err().to_string();
    assert!(
        msg.contains("ServoDyn.dat") && msg.contains("PCMode"),
        "{msg}"
    );
}

/// A value that is not a number, in a table: the file, the line and the row.
#[test]
fn bad_values_name_file_and_line() {
    let Some((d, fst)) = deck_copy() else { return };
    let bl = d.path().join("IEA-3.4-130-RWT_ElastoDyn_blade.dat");
    let text = std::fs::read_to_string(&bl).unwrap();
    let hdr = text
        .lines()
        .position(|l| l.contains("DISTRIBUTED BLADE PROPERTIES"))
        .unwrap();
    // The third data row (header line + 2 unit/name lines + 3 rows): its first number.
    let k = hdr + 5;
    let lines: Vec<String> = text
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i == k {
                l.replacen(|c: char| c.is_ascii_digit(), "x", 1)
            } else {
                l.into()
            }
        })
        .collect();
    std::fs::write(&bl, lines.join("\n")).unwrap();
    let msg = import(&fst).unwrap_err().to_string();
    assert!(
        msg.contains(&format!("IEA-3.4-130-RWT_ElastoDyn_blade.dat:{}", k + 1))
            && msg.contains("row 3"),
        "{msg}"
    );
}

/// A file cut short: the table that runs off its end names the file, its last line and
/// how many rows it found.
#[test]
fn truncated_files_name_file_and_line() {
    let Some((d, fst)) = deck_copy() else { return };
    let twr = d.path().join("IEA-3.4-130-RWT_ElastoDyn_tower.dat");
    let text = std::fs::read_to_string(&twr).unwrap();
    let hdr = text
        .lines()
        .position(|l| l.contains("DISTRIBUTED TOWER PROPERTIES"))
        .unwrap();
    let kept: Vec<&str> = text.lines().take(hdr + 6).collect();
    std::fs::write(&twr, kept.join("\n")).unwrap();
    let msg = import(&fst).unwrap_err().to_string();
    assert!(
        msg.contains(&format!(
            "IEA-3.4-130-RWT_ElastoDyn_tower.dat:{}",
            kept.len()
        )) && msg.contains("3 rows")
            && msg.contains("file ends"),
        "{msg}"
    );
}

/// Every file of the deck cut at a quarter, half and three quarters of its lines: never a
/// panic, and either an error naming that file or, where the cut kept all the importer
/// reads (tails of output, linearisation and visualisation settings, as in the `.fst`,
/// ElastoDyn's OutList and `DISCON.IN`), exactly the whole deck's turbine.
#[test]
fn no_truncation_panics_the_importer() {
    let Some((d, fst)) = deck_copy() else { return };
    let whole = import(&fst)
        .expect("the whole deck imports")
        .turbine
        .to_json_string();
    let names = [
        "IEA-3.4-130-RWT.fst",
        "IEA-3.4-130-RWT_ElastoDyn.dat",
        "IEA-3.4-130-RWT_ElastoDyn_blade.dat",
        "IEA-3.4-130-RWT_ElastoDyn_tower.dat",
        "IEA-3.4-130-RWT_AeroDyn15.dat",
        "IEA-3.4-130-RWT_AeroDyn15_blade.dat",
        "IEA-3.4-130-RWT_ServoDyn.dat",
        "IEA-3.4-130-RWT_DISCON.IN",
        "Airfoils/IEA-3.4-130-RWT_AeroDyn15_Polar_10.dat",
    ];
    for name in names {
        let p = d.path().join(name);
        let orig = std::fs::read_to_string(&p).unwrap();
        let n = orig.lines().count();
        for cut in [n / 4, n / 2, 3 * n / 4] {
            let kept: Vec<&str> = orig.lines().take(cut).collect();
            std::fs::write(&p, kept.join("\n")).unwrap();
            let r = std::panic::catch_unwind(|| import(&fst));
            let r = r.unwrap_or_else(|_| panic!("{name} cut at line {cut}: the importer panicked"));
            let file = Path::new(name)
                .file_name()
                .unwrap()
                .to_string_lossy()
                .into_owned();
            match r {
                // A cut that kept all the importer reads (a tail of output, linearisation
                // or visualisation settings) gives the whole deck's turbine, never another.
                Ok(t) => assert!(
                    t.turbine.to_json_string() == whole,
                    "{name} cut at line {cut} of {n}: imported, and not as the whole deck"
                ),
                Err(e) => assert!(e.to_string().contains(&file), "{name} cut at {cut}: {e}"),
            }
        }
        std::fs::write(&p, orig).unwrap();
    }
}

/// A referenced file that is not there: the error names it.
#[test]
fn missing_referenced_files_are_named() {
    let Some((d, fst)) = deck_copy() else { return };
    std::fs::remove_file(
        d.path()
            .join("Airfoils/IEA-3.4-130-RWT_AeroDyn15_Polar_12.dat"),
    )
    .unwrap();
    let e = import(&fst).unwrap_err();
    let msg = e.to_string();
    assert!(
        matches!(e, AeroError::Io { .. }) && msg.contains("Polar_12.dat"),
        "{msg}"
    );
}

/// Other generations: a FAST v7 `.fst` and AeroDyn v14 (`CompAero` 1) are refused with
/// what to do; the v4/v5 spellings (`Wake_Mod`, `UA_Mod`, `BldFile(1)`) read as v3's do.
#[test]
fn format_generations() {
    let Some((d, fst)) = deck_copy() else { return };
    let v3 = import(&fst).expect("v3").turbine;
    // v4/v5 spellings of the same deck.
    let ad = d.path().join("IEA-3.4-130-RWT_AeroDyn15.dat");
    edit(&ad, |s| {
        s.replacen(" WakeMod ", " Wake_Mod ", 1).replacen(
            "2                      AFAeroMod",
            "0                      UA_Mod",
            1,
        )
    });
    let ed = d.path().join("IEA-3.4-130-RWT_ElastoDyn.dat");
    edit(&ed, |s| s.replacen(" BldFile1 ", " BldFile(1) ", 1));
    let v5 = import(&fst).expect("v5 spellings").turbine;
    assert_eq!(v3.rotor, v5.rotor);
    assert_eq!(v3.tower, v5.tower);

    set(&fst, "CompAero", "1");
    let msg = import(&fst).unwrap_err().to_string();
    assert!(
        msg.contains("CompAero") && msg.contains("AeroDyn 15"),
        "{msg}"
    );

    let fast7 = d.path().join("fast7.fst");
    std::fs::write(
        &fast7,
        "--------------------------------------------------------------------------------\n\
         ------- FAST INPUT FILE --------------------------------------------------------\n\
         NREL 5.0 MW Baseline Wind Turbine\n\
         False       Echo        - Echo input data to \"echo.out\" (flag)\n\
         1           ADAMSPrep   - ADAMS preprocessor mode (switch)\n\
         \"tower.dat\"  TwrFile     - Name of the file containing tower properties\n",
    )
    .unwrap();
    let msg = import(&fast7).unwrap_err().to_string();
    assert!(
        msg.contains("fast7.fst:1") && msg.contains("FAST v7"),
        "{msg}"
    );
}

/// What the turbine cannot represent gets a warning naming file, line and field, with
/// what is done instead; BeamDyn blades without an ElastoDyn blade file are an error.
#[test]
fn unrepresentable_features_warn_or_fail() {
    let Some((d, fst)) = deck_copy() else { return };
    let ed = d.path().join("IEA-3.4-130-RWT_ElastoDyn.dat");
    let ad = d.path().join("IEA-3.4-130-RWT_AeroDyn15.dat");
    set(&fst, "CompSub", "1");
    set(&fst, "CompHydro", "1");
    set(&fst, "CompElast", "2");
    set(&ed, "PtfmPDOF", "True");
    set(&ed, "YawDOF", "True");
    set(&ad, "WakeMod", "3");
    let i = import(&fst).expect("imports with warnings");
    let w: Vec<String> = i.warnings.iter().map(|w| w.to_string()).collect();
    let has = |file: &str, key: &str, what: &str| {
        let at = format!("{file}:{}", line_of(&d.path().join(file), key));
        assert!(
            w.iter()
                .any(|m| m.contains(&at) && m.contains(key) && m.contains(what)),
            "no warning at {at} on {key} ({what}): {w:#?}"
        );
    };
    has(
        "IEA-3.4-130-RWT.fst",
        "CompSub",
        "clamped at ElastoDyn's TowerBsHt",
    );
    has("IEA-3.4-130-RWT.fst", "CompHydro", "not represented");
    has("IEA-3.4-130-RWT_ElastoDyn.dat", "PtfmPDOF", "held fixed");
    has("IEA-3.4-130-RWT_ElastoDyn.dat", "YawDOF", "NacYaw");
    has("IEA-3.4-130-RWT_ElastoDyn.dat", "BldFile1", "BeamDyn");
    has("IEA-3.4-130-RWT_AeroDyn15.dat", "WakeMod", "OLAF");
    assert_eq!(w.len(), 6, "{w:#?}");
    // The warnings are in the provenance too.
    let notes = i.turbine.provenance.notes.join("\n");
    assert!(
        notes.contains("import warning") && notes.contains("OLAF"),
        "{notes}"
    );

    // BeamDyn only: no ElastoDyn blade file.
    std::fs::remove_file(d.path().join("IEA-3.4-130-RWT_ElastoDyn_blade.dat")).unwrap();
    let e = import(&fst).unwrap_err();
    let msg = e.to_string();
    assert!(
        matches!(e, AeroError::Unsupported { .. })
            && msg.contains("IEA-3.4-130-RWT_ElastoDyn.dat:")
            && msg.contains("BeamDyn")
            && msg.contains("needs an ElastoDyn blade file"),
        "{msg}"
    );
}
