//! Seeded random split of sample indices into training, validation and test sets.

use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::TrainError;

/// Index sets of a split, each sorted increasingly.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Split {
    /// Training indices.
    pub train: Vec<usize>,
    /// Validation indices (early stopping).
    pub val: Vec<usize>,
    /// Test indices (reported only).
    pub test: Vec<usize>,
}

impl Split {
    /// Shuffle `0..n` with ChaCha8 seeded by `seed`, then take `round(n·val_fraction)`
    /// validation and `round(n·test_fraction)` test indices; the rest train. A positive
    /// fraction always gets at least one index.
    pub fn random(
        n: usize,
        val_fraction: f64,
        test_fraction: f64,
        seed: u64,
    ) -> Result<Split, TrainError> {
        for (name, f) in [
            ("val_fraction", val_fraction),
            ("test_fraction", test_fraction),
        ] {
            if !(0.0..1.0).contains(&f) {
                return Err(TrainError::BadOption {
                    name,
                    value: f.to_string(),
                    reason: "must be in [0, 1)",
                });
            }
        }
        let count = |f: f64| {
            if f > 0.0 {
                ((n as f64 * f).round() as usize).max(1)
            } else {
                0
            }
        };
        let (n_val, n_test) = (count(val_fraction), count(test_fraction));
        if n_val + n_test >= n {
            return Err(TrainError::TooFewSamples {
                n,
                val: val_fraction,
                test: test_fraction,
            });
        }
        let mut idx: Vec<usize> = (0..n).collect();
        idx.shuffle(&mut ChaCha8Rng::seed_from_u64(seed));
        let mut val = idx[..n_val].to_vec();
        let mut test = idx[n_val..n_val + n_test].to_vec();
        let mut train = idx[n_val + n_test..].to_vec();
        val.sort_unstable();
        test.sort_unstable();
        train.sort_unstable();
        Ok(Split { train, val, test })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn partitions_and_is_seeded() {
        let s = Split::random(1000, 0.15, 0.15, 7).unwrap();
        assert_eq!((s.train.len(), s.val.len(), s.test.len()), (700, 150, 150));
        let mut all: Vec<usize> = s
            .train
            .iter()
            .chain(&s.val)
            .chain(&s.test)
            .copied()
            .collect();
        all.sort_unstable();
        assert_eq!(all, (0..1000).collect::<Vec<_>>());
        assert_eq!(s, Split::random(1000, 0.15, 0.15, 7).unwrap());
        assert_ne!(s, Split::random(1000, 0.15, 0.15, 8).unwrap());
        assert!(Split::random(2, 0.5, 0.5, 0).is_err());
        assert!(Split::random(10, 1.0, 0.0, 0).is_err());
    }
}
