//! Wind inputs for the built-in simulator: full fields (turbulent, IEC Kaimal by the Veers
//! method) and uniform winds that vary in time, sampled through one trait, [`WindSource`].
pub mod error;
pub mod field;
pub mod iec;
pub mod shear;
pub mod source;
pub mod turbulence;
pub mod uniform;

pub use error::WindError;
pub use field::WindField;
pub use iec::{IecTurbulenceClass, KaimalModel};
pub use shear::PowerLawShear;
pub use source::WindSource;
pub use turbulence::{
    CrossPointCoherence, GenerationReport, GridSpec, TurbulenceConfig, TurbulenceLevel,
    VarianceScaling,
};
pub use uniform::UniformWind;
