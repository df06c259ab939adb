//! Rotor aerodynamics: turbine definitions, BEM and rotor tables.
pub mod rotor_table;
pub use rotor_table::RotorTable;
