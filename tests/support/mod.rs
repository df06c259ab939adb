//! Helpers shared by the integration tests (and, through `#[path]`, the benches).
#![allow(dead_code)]

pub mod synthetic;

use std::path::PathBuf;

/// `rel` under the shared folder (`../shared` beside the repository, or `../../shared`
/// from a worktree), or `None` when it is absent (the test then prints why and passes).
pub fn shared(rel: &str) -> Option<PathBuf> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let found = [root.join("../shared"), root.join("../../shared")]
        .into_iter()
        .map(|d| d.join(rel))
        .find(|p| p.exists());
    if found.is_none() {
        eprintln!("skipped: ../shared/{rel} is absent");
    }
    found
}
