//! The plant FMU: the built-in simulator ([`crate::sim::cosim`]) as a second model of
//! the same library, chosen at instantiation by its GUID.
//!
//! - [`variables`]: its variables, generated from `modelDescription/plant.json` (always
//!   compiled: tables only, for packaging);
//! - [`instance`] (feature `plant`): one instance's FMI semantics in safe Rust;
//! - [`snapshot`] (feature `plant`): saved and serialised states.
//!
//! Packaging is offline: [`crate::package::plant`].

#[cfg(feature = "plant")]
pub mod instance;
#[cfg(feature = "plant")]
pub mod snapshot;
pub mod variables;
