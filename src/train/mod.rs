//! Offline training of thrust inverters: `(r, β) -> λ` with `r = T / (½ρπR⁴ω²) = Ct(λ, β)/λ²`.
//!
//! - [`dataset`]: samples `(r, β, λ)` from a [`RotorTable`](crate::aero::RotorTable) (restricted
//!   to the monotonic branch and an operating region, with the [`Domain`](crate::inverter::Domain) they
//!   cover) or from simulation records `(T, ω, β, v)`, and weighted combinations of both;
//! - [`levenberg_marquardt`]: the paper's MLP trained like MATLAB's `trainlm`;
//! - [`rbf`]: a Gaussian radial basis function network (k-means centres, ridge output layer);
//! - [`compare`](mod@compare): wind-speed MSE / MAE of several inverters on records (the paper's Table 4).
//!
//! Every learned model maps the same scaled inputs: each input and the output are mapped
//! linearly to [-1, 1] over the training data's range, as in [`Mlp`](crate::inverter::Mlp).

pub mod dataset;
pub mod error;
#[cfg(test)]
pub(crate) mod fixtures;
pub mod inverter_comparison;
pub mod levenberg_marquardt;
pub mod rbf;
pub mod report;
pub mod scaling;
pub mod split;

pub use dataset::{
    dataset_from_records, dataset_from_table, domain_of_samples, Dataset, DatasetOptions,
    OperatingRegion, RecordFilter, RecordStats, Records, Sample,
};
pub use error::TrainError;
pub use inverter_comparison::{compare, Comparison, ComparisonRow, TsrModel};
pub use levenberg_marquardt::{
    train_mlp, train_mlp_inverter, EpochRecord, Init, StopReason, TrainOptions, TrainReport,
};
pub use rbf::{train_rbf, RbfNetwork, RbfOptions};
pub use report::{FitReport, SetErrors};
pub use scaling::Scaling;
pub use split::Split;
