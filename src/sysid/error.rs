//! Errors of subspace identification.

use crate::linalg::RiccatiError;

/// Why an identification failed. Every variant names the record, channel, sample or
/// size involved, so that the caller can fix the data or the options.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SysIdError {
    /// No record was given.
    #[error("no data: at least one record is needed")]
    NoData,
    /// The records do not agree on their shape.
    #[error("record {record}: {what}")]
    Inconsistent {
        /// Index of the offending record (0-based).
        record: usize,
        /// What does not agree.
        what: String,
    },
    /// A record is too short for the chosen horizon (after decimation and the split
    /// into identification and validation parts).
    #[error(
        "record {record} has {available} samples for identification (after decimation by \
         {decimation} and the validation split), but horizon i = {horizon} needs at least \
         {needed} (2 i)"
    )]
    RecordTooShort {
        /// Index of the record (0-based).
        record: usize,
        /// Samples the record needs, 2 i [1].
        needed: usize,
        /// Samples the record has [1].
        available: usize,
        /// Horizon (block rows) i [1].
        horizon: usize,
        /// Decimation factor applied before the check [1].
        decimation: usize,
    },
    /// All records together give fewer Hankel columns than the data matrix has rows.
    #[error(
        "only {available} Hankel columns in all records, but the data matrix has {needed} \
         rows (2 i (m + p)); give more data or a shorter horizon"
    )]
    TooFewColumns {
        /// Columns needed (at least the number of rows) [1].
        needed: usize,
        /// Columns available [1].
        available: usize,
    },
    /// A NaN or infinity in the data.
    #[error("record {record}, {channel}, sample {sample}: non-finite value {value}")]
    NonFinite {
        /// Index of the record (0-based).
        record: usize,
        /// Channel name (`"input"` or the output channel).
        channel: String,
        /// Sample index (0-based).
        sample: usize,
        /// The value found.
        value: f64,
    },
    /// A channel does not vary, so it cannot be scaled or identified.
    #[error("channel {channel} is constant over all records (standard deviation 0)")]
    ConstantChannel {
        /// Channel name.
        channel: String,
    },
    /// The requested order exceeds what the horizon can reveal: `Γ_{i-1}` (p (i - 1) rows)
    /// must have full column rank, so n <= p (i - 1).
    #[error(
        "order {order} is larger than p (i - 1) = {max} (horizon i = {horizon}, p = {outputs} \
         outputs); raise the horizon"
    )]
    OrderTooLarge {
        /// Requested order [1].
        order: usize,
        /// Largest order the horizon allows, p (i - 1) [1].
        max: usize,
        /// Horizon i [1].
        horizon: usize,
        /// Number of outputs p [1].
        outputs: usize,
    },
    /// An option is out of range.
    #[error("invalid option {name} = {value}: {reason}")]
    InvalidOption {
        /// Option name.
        name: &'static str,
        /// Its value, formatted.
        value: String,
        /// Why it is refused.
        reason: &'static str,
    },
    /// The regressors of a least-squares step are (numerically) rank deficient.
    #[error("singular least squares in {step} (reciprocal condition {rcond:.3e})")]
    SingularLeastSquares {
        /// Which step.
        step: &'static str,
        /// Ratio of the smallest to the largest singular value of the regressors [1].
        rcond: f64,
    },
    /// A matrix decomposition did not converge or met non-finite numbers.
    #[error("numerical failure in {0}")]
    Numerical(&'static str),
    /// The identified A has eigenvalues on or outside the unit circle.
    #[error(
        "identified model is unstable: spectral radius {spectral_radius:.6} >= 1 \
         (choose a different order or horizon, or reflect the unstable poles: `--stability reflect`, `Stability::Reflect`)"
    )]
    Unstable {
        /// Spectral radius of A [1].
        spectral_radius: f64,
    },
    /// No order up to the automatic limit gave a stable model without drift modes.
    #[error(
        "no model order up to {max_order} is acceptable ({rejected}); \
         set the order by hand (`--order`), a different horizon (`--horizon`), or reflect the unstable poles (`--stability reflect`, `Stability::Reflect`)"
    )]
    NoAcceptableOrder {
        /// Largest order tried [1].
        max_order: usize,
        /// Each tried order and why it was refused.
        rejected: String,
    },
    /// The Kalman gain could not be computed from the Riccati equation.
    #[error("Kalman gain: {0}")]
    Riccati(#[from] RiccatiError),
}
