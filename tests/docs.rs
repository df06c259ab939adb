//! The documentation cannot drift: `docs/fmu.md`'s tables are the generated ones, every
//! variable the shipped FMUs declare is documented with its unit, and every relative link
//! in README.md and docs/ resolves (file and, for Markdown targets, heading anchor).
//!
//! `TOWERWSE_BLESS=1 cargo test --release --test docs` rewrites docs/fmu.md's generated
//! tables after a change to modelDescription/*.json or the default calibrations.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use towerwse::defaults;
use towerwse::fmu::plant::variables as plant_vars;
use towerwse::package::fmu::{model_description, FmiVersion};
use towerwse::package::reference;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The Markdown files the checks cover: README.md and every `.md` under docs/.
fn markdown_files() -> Vec<PathBuf> {
    let mut files = vec![root().join("README.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root().join("docs"))
        .expect("docs/ exists")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .collect();
    docs.sort();
    files.extend(docs);
    files
}

#[test]
fn fmu_md_tables_are_the_generated_ones() {
    let path = root().join("docs/fmu.md");
    let doc = read(&path);
    let new = reference::update(&doc).unwrap_or_else(|e| panic!("{e}"));
    if new == doc {
        return;
    }
    if std::env::var_os("TOWERWSE_BLESS").is_some_and(|v| v == "1") {
        std::fs::write(&path, new).unwrap();
        return;
    }
    let first = doc
        .lines()
        .zip(new.lines())
        .position(|(a, b)| a != b)
        .unwrap_or(doc.lines().count().min(new.lines().count()));
    panic!(
        "docs/fmu.md differs from the tables generated from modelDescription/*.json at line {}:\n  now:       {}\n  generated: {}\nrun `TOWERWSE_BLESS=1 cargo test --release --test docs` to rewrite it",
        first + 1,
        doc.lines().nth(first).unwrap_or("(end)"),
        new.lines().nth(first).unwrap_or("(end)")
    );
}

/// `(name, unit)` of every variable in a model description (FMI 2.0 or 3.0).
fn declared(xml: &str) -> Vec<(String, Option<String>)> {
    let body = xml
        .split_once("<ModelVariables>")
        .and_then(|(_, rest)| rest.split_once("</ModelVariables>"))
        .expect("a ModelVariables element")
        .0;
    let attr = |chunk: &str, key: &str| -> Option<String> {
        let at = chunk.find(&format!(" {key}=\""))? + key.len() + 3;
        Some(chunk[at..at + chunk[at..].find('"')?].to_string())
    };
    let mut out = Vec::new();
    let mut rest = body;
    while let Some(at) = rest.find(" name=\"") {
        let chunk = &rest[at..];
        let next = chunk[1..].find(" name=\"").map_or(chunk.len(), |n| n + 1);
        let chunk = &chunk[..next];
        out.push((attr(chunk, "name").unwrap(), attr(chunk, "unit")));
        rest = &rest[at + next..];
    }
    out
}

/// True if `unit` stands on `line` as a token (not inside another word or unit).
fn has_token(line: &str, unit: &str) -> bool {
    let part = |c: char| c.is_alphanumeric() || matches!(c, '/' | '.' | '_');
    line.match_indices(unit).any(|(i, _)| {
        let before = line[..i].chars().next_back();
        let mut after = line[i + unit.len()..].chars();
        // A full stop ends a sentence; `N.m` goes on.
        let continues = match after.next() {
            Some('.') => after.next().is_some_and(char::is_alphanumeric),
            Some(c) => part(c),
            None => false,
        };
        !before.is_some_and(part) && !continues
    })
}

#[test]
fn every_declared_variable_is_documented_on_a_line_with_its_unit() {
    let lines: Vec<(PathBuf, String)> = markdown_files()
        .into_iter()
        .filter(|p| p.starts_with(root().join("docs")))
        .flat_map(|p| {
            read(&p)
                .lines()
                .map(|l| (p.clone(), l.to_string()))
                .collect::<Vec<_>>()
        })
        .collect();
    let cal = defaults::calibration(defaults::TURBINES[0]).unwrap();
    let sources = [
        ("FMI 2.0", model_description(&cal, FmiVersion::Fmi2)),
        ("FMI 3.0", model_description(&cal, FmiVersion::Fmi3)),
        ("plant", plant_vars::MODEL_DESCRIPTION.to_string()),
    ];
    let mut missing = Vec::new();
    let mut count = 0;
    for (what, xml) in &sources {
        let vars = declared(xml);
        assert!(
            vars.len() > 10,
            "{what}: only {} variables parsed",
            vars.len()
        );
        for (name, unit) in vars {
            count += 1;
            let quoted = format!("`{name}`");
            let ok = lines.iter().any(|(_, l)| {
                l.contains(&quoted) && unit.as_deref().is_none_or(|u| has_token(l, u))
            });
            if !ok {
                missing.push(format!("{what}: `{name}` [{}]", unit.unwrap_or_default()));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "not documented in docs/ on a line with the unit: {missing:?}"
    );
    assert!(count > 40, "{count}");
}

/// GitHub's anchor for a heading.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || matches!(c, ' ' | '-' | '_'))
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// The anchors of a Markdown file's headings (outside code blocks).
fn anchors(text: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let mut fenced = false;
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
        } else if !fenced && line.starts_with('#') {
            let h = line.trim_start_matches('#').replace('`', "");
            let mut s = slug(&h);
            let base = s.clone();
            let mut n = 1;
            while out.contains(&s) {
                s = format!("{base}-{n}");
                n += 1;
            }
            out.insert(s);
        }
    }
    out
}

/// The link targets of a Markdown text: `[..](target)`, outside code spans and blocks.
fn links(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut fenced = false;
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if fenced {
            continue;
        }
        // Drop code spans.
        let plain: String = line
            .split('`')
            .enumerate()
            .filter(|(i, _)| i % 2 == 0)
            .map(|(_, s)| s)
            .collect::<Vec<_>>()
            .join(" ");
        let mut rest = plain.as_str();
        while let Some(at) = rest.find("](") {
            let tail = &rest[at + 2..];
            let Some(end) = tail.find(')') else { break };
            out.push(
                tail[..end]
                    .split_whitespace()
                    .next()
                    .unwrap_or("")
                    .to_string(),
            );
            rest = &tail[end..];
        }
    }
    out
}

#[test]
fn every_relative_link_resolves() {
    let mut broken = Vec::new();
    let mut checked = 0;
    for file in markdown_files() {
        let text = read(&file);
        for target in links(&text) {
            if target.is_empty() || target.contains("://") || target.starts_with("mailto:") {
                continue;
            }
            checked += 1;
            let (path, anchor) = match target.split_once('#') {
                Some((p, a)) => (p, Some(a)),
                None => (target.as_str(), None),
            };
            let dest = if path.is_empty() {
                file.clone()
            } else {
                file.parent().unwrap().join(path)
            };
            if !dest.exists() {
                broken.push(format!("{}: {target} (no file)", file.display()));
                continue;
            }
            if let Some(a) = anchor {
                if dest.extension().is_some_and(|x| x == "md") && !anchors(&read(&dest)).contains(a)
                {
                    broken.push(format!("{}: {target} (no heading)", file.display()));
                }
            }
        }
    }
    assert!(broken.is_empty(), "broken links: {broken:#?}");
    assert!(checked > 20, "only {checked} relative links found");
}

#[test]
fn the_checks_themselves_catch_what_they_look_for() {
    assert_eq!(
        slug("The closed loop (plant FMU + estimator FMU, libcosim)"),
        "the-closed-loop-plant-fmu--estimator-fmu-libcosim"
    );
    assert_eq!(
        links("see [a](b.md#c) and `[x](y)` and [d](http://e)"),
        vec!["b.md#c", "http://e"]
    );
    assert!(has_token("| `thrust` | N |", "N"));
    assert!(!has_token("| `thrust` | N.m |", "N"));
    assert!(has_token("time (unit s)", "s"));
    assert!(!has_token("steps", "s"));
    let vars = declared(
        "<ModelVariables>\n<ScalarVariable name=\"a\" x=\"1\">\n<Real unit=\"m\"/>\n</ScalarVariable>\n<ScalarVariable name=\"b\">\n<Boolean/>\n</ScalarVariable>\n</ModelVariables>",
    );
    assert_eq!(
        vars,
        vec![
            ("a".to_string(), Some("m".to_string())),
            ("b".to_string(), None)
        ]
    );
}
