//! Wind: full-field representation (and, with the simulator, its generation).
pub mod field;
pub use field::WindField;
