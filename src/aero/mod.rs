//! Rotor aerodynamics: turbine definitions, BEM and rotor tables.
//!
//! - [`turbine`]: the project's turbine file format ([`Turbine`]), with the built-in
//!   turbines `nrel-5mw` and `windpact-1.5mw` embedded in the binary;
//! - [`openfast`]: importer from an OpenFAST deck;
//! - [`tower_modes`]: tower fore-aft modal mass, stiffness and frequency (ElastoDyn's way);
//! - [`polar`]: airfoil polars and their interpolation; [`smoothing_spline`]: Dierckx's
//!   smoothing spline (CCBlade's polar smoothing);
//! - [`bem`]: the element-level BEM solve (Ning's residual, bracketed root);
//! - [`unsteady`]: AeroDyn's unsteady airfoil model (`UA_Mod = 3`, Beddoes-Leishman);
//! - [`dynamic_inflow`]: AeroDyn's dynamic BEM (`DBEMT_Mod` 1, 2: Øye's filter of the induction);
//! - [`rotor`]: rotor-level coefficients and tables;
//! - [`rotor_table`]: the [`RotorTable`] type; [`rosco_format`]: ROSCO's `Cp_Ct_Cq` files
//!   and CSV.
pub mod bem;
pub mod dynamic_inflow;
pub mod error;
pub mod openfast;
pub mod polar;
pub mod rosco_format;
pub mod rotor;
pub mod rotor_table;
pub mod smoothing_spline;
pub mod tower_modes;
pub mod turbine;
pub mod unsteady;

pub use bem::{element, BemOptions, BladeElement, ElementLoads, PolarInterpolation, RotorGeometry};
pub use error::AeroError;
pub use polar::Polar;
pub use rotor::{rotor_coefficients, rotor_table, RotorCoefficients, RotorModel};
pub use rotor_table::RotorTable;
pub use tower_modes::TowerMode;
pub use turbine::Turbine;

/// Path of a file under the shared reference folder, for tests: `../shared` beside the crate
/// root (the main checkout), or `../../shared` (a worktree one level further down).
#[cfg(test)]
pub(crate) fn shared_path(rel: &str) -> std::path::PathBuf {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let near = root.join("../shared").join(rel);
    if near.exists() {
        near
    } else {
        root.join("../../shared").join(rel)
    }
}
