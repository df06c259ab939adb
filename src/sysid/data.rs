//! Identification data: records of thrust and outputs at one sample time, their checks,
//! the split into identification and validation parts, and scaling.
//!
//! Scaling: over all identification samples of all records (pooled),
//! `u_s = (u - mean(u)) / std(u)`, `y_s[i] = (y[i] - mean(y[i])) / std(y[i])`. The means
//! and standard deviations are stored in the model (`input_offset_n`, `input_scale_n`,
//! `output_offset`, `output_scale`), so the model maps physical to physical.

use super::decimate::decimate;
use super::error::SysIdError;
use super::gram::MimoRecord;

/// Measured records for identifying the tower: one input (thrust) and p >= 1 outputs.
#[derive(Debug, Clone, PartialEq)]
pub struct IdData {
    /// Thrust, one vector per record [N].
    pub u: Vec<Vec<f64>>,
    /// Outputs, `y[record][channel][sample]` [channel unit, m for deflection].
    pub y: Vec<Vec<Vec<f64>>>,
    /// Sample time of every record [s].
    pub ts: f64,
    /// Output channel names, in the order of `y[record]` (for example `["TTDspFA"]`).
    pub output_channels: Vec<String>,
}

impl IdData {
    /// One record with the given outputs.
    pub fn single(u: Vec<f64>, y: Vec<Vec<f64>>, ts: f64, output_channels: Vec<String>) -> Self {
        Self {
            u: vec![u],
            y: vec![y],
            ts,
            output_channels,
        }
    }

    /// Number of outputs p.
    pub fn outputs(&self) -> usize {
        self.output_channels.len()
    }

    /// Total number of samples over all records.
    pub fn samples(&self) -> usize {
        self.u.iter().map(Vec::len).sum()
    }

    /// Check shapes, the sample time and that every value is finite.
    pub fn validate(&self) -> Result<(), SysIdError> {
        if !(self.ts.is_finite() && self.ts > 0.0) {
            return Err(SysIdError::InvalidOption {
                name: "ts",
                value: self.ts.to_string(),
                reason: "sample time must be finite and > 0 [s]",
            });
        }
        if self.u.is_empty() {
            return Err(SysIdError::NoData);
        }
        let p = self.outputs();
        if p == 0 {
            return Err(SysIdError::Inconsistent {
                record: 0,
                what: "no output channels named".into(),
            });
        }
        if self.y.len() != self.u.len() {
            return Err(SysIdError::Inconsistent {
                record: self.y.len().min(self.u.len()),
                what: format!(
                    "{} input records but {} output records",
                    self.u.len(),
                    self.y.len()
                ),
            });
        }
        for (r, (u, ys)) in self.u.iter().zip(&self.y).enumerate() {
            if ys.len() != p {
                return Err(SysIdError::Inconsistent {
                    record: r,
                    what: format!("{} output channels, {p} are named", ys.len()),
                });
            }
            check_finite(r, "input (thrust)", u)?;
            for (c, y) in ys.iter().enumerate() {
                if y.len() != u.len() {
                    return Err(SysIdError::Inconsistent {
                        record: r,
                        what: format!(
                            "output {} has {} samples, the thrust has {}",
                            self.output_channels[c],
                            y.len(),
                            u.len()
                        ),
                    });
                }
                check_finite(r, &self.output_channels[c], y)?;
            }
        }
        Ok(())
    }

    /// The data decimated by `q` (anti-alias filtered), sample time `q ts`.
    pub fn decimated(&self, q: usize) -> Self {
        if q <= 1 {
            return self.clone();
        }
        Self {
            u: self.u.iter().map(|u| decimate(u, q)).collect(),
            y: self
                .y
                .iter()
                .map(|ys| ys.iter().map(|y| decimate(y, q)).collect())
                .collect(),
            ts: self.ts * q as f64,
            output_channels: self.output_channels.clone(),
        }
    }

    /// Split every record into its head (fraction `1 - f`) and its tail (fraction `f`).
    pub fn split_tail(&self, f: f64) -> (Self, Self) {
        let mut head = self.clone();
        let mut tail = self.clone();
        for r in 0..self.u.len() {
            let n = self.u[r].len();
            let cut = n - ((n as f64 * f).round() as usize).min(n);
            head.u[r] = self.u[r][..cut].to_vec();
            tail.u[r] = self.u[r][cut..].to_vec();
            for c in 0..self.y[r].len() {
                head.y[r][c] = self.y[r][c][..cut].to_vec();
                tail.y[r][c] = self.y[r][c][cut..].to_vec();
            }
        }
        (head, tail)
    }
}

fn check_finite(record: usize, channel: &str, x: &[f64]) -> Result<(), SysIdError> {
    match x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        Some((sample, &value)) => Err(SysIdError::NonFinite {
            record,
            channel: channel.to_string(),
            sample,
            value,
        }),
        None => Ok(()),
    }
}

/// Offsets (means) and scales (standard deviations) of the input and the outputs.
#[derive(Debug, Clone, PartialEq)]
pub struct Scaling {
    /// Thrust offset [N].
    pub input_offset: f64,
    /// Thrust scale [N].
    pub input_scale: f64,
    /// Output offsets [channel unit].
    pub output_offset: Vec<f64>,
    /// Output scales [channel unit].
    pub output_scale: Vec<f64>,
}

fn mean_std<'a>(chunks: impl Iterator<Item = &'a Vec<f64>> + Clone) -> (f64, f64) {
    let n: usize = chunks.clone().map(|c| c.len()).sum();
    if n == 0 {
        return (0.0, 0.0);
    }
    let mean = chunks.clone().flatten().sum::<f64>() / n as f64;
    let var = chunks.flatten().map(|v| (v - mean).powi(2)).sum::<f64>() / n as f64;
    (mean, var.sqrt())
}

impl Scaling {
    /// Pooled means and standard deviations over all records of `data`.
    pub fn from_data(data: &IdData) -> Result<Self, SysIdError> {
        let (input_offset, input_scale) = mean_std(data.u.iter());
        if input_scale.is_nan() || input_scale <= 0.0 {
            return Err(SysIdError::ConstantChannel {
                channel: "input (thrust)".into(),
            });
        }
        let mut output_offset = Vec::new();
        let mut output_scale = Vec::new();
        for (c, name) in data.output_channels.iter().enumerate() {
            let (m, s) = mean_std(data.y.iter().map(|ys| &ys[c]));
            if s.is_nan() || s <= 0.0 {
                return Err(SysIdError::ConstantChannel {
                    channel: name.clone(),
                });
            }
            output_offset.push(m);
            output_scale.push(s);
        }
        Ok(Self {
            input_offset,
            input_scale,
            output_offset,
            output_scale,
        })
    }

    /// The records of `data` in scaled units.
    pub fn apply(&self, data: &IdData) -> Vec<MimoRecord> {
        data.u
            .iter()
            .zip(&data.y)
            .map(|(u, ys)| MimoRecord {
                u: vec![u
                    .iter()
                    .map(|v| (v - self.input_offset) / self.input_scale)
                    .collect()],
                y: ys
                    .iter()
                    .enumerate()
                    .map(|(c, y)| {
                        y.iter()
                            .map(|v| (v - self.output_offset[c]) / self.output_scale[c])
                            .collect()
                    })
                    .collect(),
            })
            .collect()
    }
}
