//! Why an inverter's data cannot be used. Every variant names the field at fault (its
//! path inside the calibration file's `inverter` section) and the value found.

/// A problem in an inverter's network, domain or table.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InverterError {
    /// A list has the wrong number of entries.
    #[error("{field} has {found} entries, expected {expected} ({why})")]
    Size {
        /// The field (`network.output_weights`, `table.ct[2]`).
        field: String,
        /// Entries found.
        found: usize,
        /// Entries expected.
        expected: usize,
        /// Where the expected number comes from.
        why: &'static str,
    },
    /// A value is out of range or not finite.
    #[error("{field} = {value}: {why}")]
    Value {
        /// The field (`table.tsr[3]`, `network.hidden_weights[1][0]`).
        field: String,
        /// The value found.
        value: f64,
        /// What is required.
        why: &'static str,
    },
    /// The two ends of an interval are not finite with min below max.
    #[error("{min_field} = {min} and {max_field} = {max}: need finite min {order} max")]
    Interval {
        /// The lower end's field.
        min_field: String,
        /// The lower end.
        min: f64,
        /// The upper end's field.
        max_field: String,
        /// The upper end.
        max: f64,
        /// The order required (`<` or `<=`).
        order: &'static str,
    },
    /// A grid is not strictly increasing.
    #[error("{field} is not increasing at index {index}: {before} -> {after}")]
    NotIncreasing {
        /// The grid (`domain.pitch_rad`, `table.tsr`).
        field: &'static str,
        /// Index of the second value of the offending pair.
        index: usize,
        /// The value before.
        before: f64,
        /// The value at `index`.
        after: f64,
    },
    /// The Ct table cannot be inverted at a pitch.
    #[error(
        "table.ct: Ct/λ² has no decreasing branch at table.pitch_rad[{index}] = {pitch_rad} rad"
    )]
    NoBranch {
        /// Index of the pitch.
        index: usize,
        /// The pitch [rad].
        pitch_rad: f64,
    },
}

impl InverterError {
    /// A [`InverterError::Value`].
    pub(crate) fn value(field: impl Into<String>, value: f64, why: &'static str) -> Self {
        InverterError::Value {
            field: field.into(),
            value,
            why,
        }
    }

    /// A [`InverterError::Size`].
    pub(crate) fn size(
        field: impl Into<String>,
        found: usize,
        expected: usize,
        why: &'static str,
    ) -> Self {
        InverterError::Size {
            field: field.into(),
            found,
            expected,
            why,
        }
    }
}

/// The first pair of `v` that is not strictly increasing, as an error on `field`.
pub(crate) fn increasing(field: &'static str, v: &[f64]) -> Result<(), InverterError> {
    match v
        .windows(2)
        .position(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
    {
        Some(i) => Err(InverterError::NotIncreasing {
            field,
            index: i + 1,
            before: v[i],
            after: v[i + 1],
        }),
        None => Ok(()),
    }
}
