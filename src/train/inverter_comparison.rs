//! Wind-speed errors of several inverters on the same records (the paper's Table 4).
//!
//! Each usable record row (see [`RecordFilter`]) gives `r = T/(½ρπR⁴ω²)` and β; an
//! inverter gives λ̂ and the wind estimate `v̂ = ωR/λ̂`, compared with the record's wind v:
//!
//! ```text
//! MSE = mean (v̂ - v)²,   MAE = mean |v̂ - v|,   bias = mean (v̂ - v)
//! ```
//!
//! Rows where an inverter returns a non-positive or non-finite λ̂ are counted as invalid
//! for that inverter and left out of its statistics.

use std::fmt;

use super::dataset::{dataset_from_records, RecordFilter, RecordStats, Records};
use super::{RbfNetwork, TrainError};
use crate::inverter::{Inversion, Inverter, Mlp, TableInverter};

/// Anything that maps `(r, β)` to a tip-speed ratio.
pub trait TsrModel {
    /// λ [1] for normalised thrust `ratio` [1] and pitch [rad], and whether the input was
    /// inside the model's valid domain (always true for models without one).
    fn estimate(&self, ratio: f64, pitch_rad: f64) -> Inversion;
}

impl TsrModel for Inverter {
    fn estimate(&self, ratio: f64, pitch_rad: f64) -> Inversion {
        self.invert(ratio, pitch_rad)
    }
}

impl TsrModel for TableInverter {
    fn estimate(&self, ratio: f64, pitch_rad: f64) -> Inversion {
        let (l, _, inside) = self.invert(ratio, pitch_rad);
        Inversion {
            tip_speed_ratio: l,
            inside,
        }
    }
}

impl TsrModel for Mlp {
    fn estimate(&self, ratio: f64, pitch_rad: f64) -> Inversion {
        Inversion {
            tip_speed_ratio: self.eval(ratio, pitch_rad),
            inside: true,
        }
    }
}

impl TsrModel for RbfNetwork {
    fn estimate(&self, ratio: f64, pitch_rad: f64) -> Inversion {
        Inversion {
            tip_speed_ratio: self.eval(ratio, pitch_rad),
            inside: true,
        }
    }
}

/// Wind-speed errors of one inverter.
#[derive(Debug, Clone, PartialEq)]
pub struct ComparisonRow {
    /// Name given by the caller.
    pub name: String,
    /// Rows in the statistics.
    pub n: usize,
    /// Of those, rows the inverter flagged as outside its domain.
    pub outside: usize,
    /// Rows left out because λ̂ was not finite and positive.
    pub invalid: usize,
    /// Mean square wind-speed error [m²/s²].
    pub mse_m2_s2: f64,
    /// Mean absolute wind-speed error [m/s].
    pub mae_m_s: f64,
    /// Mean wind-speed error (estimate - truth) [m/s].
    pub bias_m_s: f64,
}

/// The comparison table.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// Which record rows were used.
    pub records: RecordStats,
    /// One row per inverter, in the order given.
    pub rows: Vec<ComparisonRow>,
}

/// Feed every usable record row to each inverter and collect wind-speed errors.
pub fn compare(
    rec: &Records,
    filter: &RecordFilter,
    models: &[(&str, &dyn TsrModel)],
) -> Result<Comparison, TrainError> {
    let (ds, stats) = dataset_from_records(rec, filter)?;
    let rows = models
        .iter()
        .map(|&(name, m)| {
            let (mut n, mut outside, mut invalid) = (0usize, 0usize, 0usize);
            let (mut se, mut ae, mut sum) = (0.0, 0.0, 0.0);
            for s in &ds.samples {
                let inv = m.estimate(s.ratio, s.pitch_rad);
                let l = inv.tip_speed_ratio;
                if !(l.is_finite() && l > 0.0) {
                    invalid += 1;
                    continue;
                }
                // Records always carry their tip speed.
                let u = s.tip_speed_m_s.unwrap_or(f64::NAN);
                let e = u / l - u / s.tsr;
                n += 1;
                outside += usize::from(!inv.inside);
                se += e * e;
                ae += e.abs();
                sum += e;
            }
            let mean = |x: f64| if n > 0 { x / n as f64 } else { f64::NAN };
            ComparisonRow {
                name: name.to_string(),
                n,
                outside,
                invalid,
                mse_m2_s2: mean(se),
                mae_m_s: mean(ae),
                bias_m_s: mean(sum),
            }
        })
        .collect();
    Ok(Comparison {
        records: stats,
        rows,
    })
}

impl fmt::Display for Comparison {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let w = self
            .rows
            .iter()
            .map(|r| r.name.len())
            .max()
            .unwrap_or(0)
            .max(9);
        writeln!(
            f,
            "{:<w$}  {:>7}  {:>7}  {:>7}  {:>12}  {:>10}  {:>10}",
            "inverter", "n", "outside", "invalid", "MSE [m²/s²]", "MAE [m/s]", "bias [m/s]"
        )?;
        for r in &self.rows {
            writeln!(
                f,
                "{:<w$}  {:>7}  {:>7}  {:>7}  {:>12.5}  {:>10.5}  {:>10.5}",
                r.name, r.n, r.outside, r.invalid, r.mse_m2_s2, r.mae_m_s, r.bias_m_s
            )?;
        }
        let s = &self.records;
        write!(
            f,
            "records: {} used; dropped {} non-finite, {} slow rotor, {} low wind, {} λ out of range, {} outside domain",
            s.kept, s.non_finite, s.slow_rotor, s.low_wind, s.tsr_out_of_range, s.outside_domain
        )
    }
}

#[cfg(test)]
mod tests {
    use std::f64::consts::PI;

    use super::*;
    use crate::train::fixtures::{operating_curve, operating_region, rosco_nrel5mw, RADIUS_M, RHO};
    use crate::train::{
        dataset_from_table, train_mlp, train_rbf, DatasetOptions, RbfOptions, TrainOptions,
    };

    /// Records made from the ROSCO table itself around the operating curve, so exact table
    /// inversion must recover the wind to round-off; the learned inverters are compared.
    #[test]
    fn table_four_on_nrel5mw_records() {
        let table = rosco_nrel5mw();
        let exact = TableInverter::from_rotor_table(&table).unwrap();
        let curve = operating_curve(&table);
        let mut rec = Records {
            thrust_n: Vec::new(),
            rotor_speed_rad_s: Vec::new(),
            pitch_rad: Vec::new(),
            wind_m_s: Vec::new(),
            air_density_kg_m3: RHO,
            rotor_radius_m: RADIUS_M,
        };
        for (k, &(v, l0, b0)) in curve.iter().enumerate() {
            for m in 0..8 {
                let ph = 0.7 * (8 * k + m) as f64;
                let l = l0 + 0.7 * ph.sin();
                let b = (b0 + 1f64.to_radians() * (1.3 * ph).cos()).max(-2f64.to_radians());
                let w = l * v / RADIUS_M;
                let t = 0.5 * RHO * PI * RADIUS_M.powi(2) * v * v * exact.ct(l, b);
                rec.thrust_n.push(t);
                rec.rotor_speed_rad_s.push(w);
                rec.pitch_rad.push(b);
                rec.wind_m_s.push(v);
            }
        }
        // Two unusable rows.
        rec.thrust_n.push(f64::NAN);
        rec.rotor_speed_rad_s.push(1.0);
        rec.pitch_rad.push(0.0);
        rec.wind_m_s.push(8.0);
        rec.thrust_n.push(1.0e5);
        rec.rotor_speed_rad_s.push(0.0);
        rec.pitch_rad.push(0.0);
        rec.wind_m_s.push(8.0);

        let dopts = DatasetOptions {
            pitch_min_rad: Some(-2f64.to_radians()),
            pitch_max_rad: Some(26f64.to_radians()),
            n_pitch: 57,
            ct_min: None, // ROSCO's Ct is slightly negative on the curve above 22 m/s
            operating: Some(operating_region(&table)),
            ..Default::default()
        };
        let (ds, domain) = dataset_from_table(&table, &dopts).unwrap();
        let (mlp, _) = train_mlp(
            &ds,
            &TrainOptions {
                max_epochs: 400,
                seed: 2,
                ..Default::default()
            },
        )
        .unwrap();
        let (rbf, _) = train_rbf(&ds, &RbfOptions::default()).unwrap();
        let mlp_inv = Inverter::Mlp {
            network: mlp,
            domain,
        };
        let cmp = compare(
            &rec,
            &RecordFilter::default(),
            &[("MLP", &mlp_inv), ("RBF", &rbf), ("table (exact)", &exact)],
        )
        .unwrap();
        eprintln!("{cmp}");
        assert_eq!(cmp.records.kept, 8 * curve.len());
        assert_eq!((cmp.records.non_finite, cmp.records.slow_rotor), (1, 1));
        let row = |name: &str| cmp.rows.iter().find(|r| r.name == name).unwrap();
        let t = row("table (exact)");
        assert!(t.mse_m2_s2 < 1e-12 && t.outside == 0, "{t:?}");
        let m = row("MLP");
        assert!(m.mse_m2_s2 < 2e-3 && m.mae_m_s < 0.03, "{m:?}");
        assert!(m.outside == 0, "{m:?}");
        let r = row("RBF");
        assert!(r.invalid == 0 && r.mse_m2_s2 < 5e-3, "{r:?}");
        let text = cmp.to_string();
        assert!(text.contains("table (exact)") && text.contains("MSE [m²/s²]"));
    }
}

#[cfg(test)]
mod record_tests {
    use std::f64::consts::PI;

    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;
    use crate::aero::RotorTable;
    use crate::train::{
        dataset_from_records, dataset_from_table, domain_of_samples, train_mlp, Dataset,
        DatasetOptions, TrainOptions,
    };

    const R: f64 = 63.0;

    fn ct_table(l: f64, b: f64) -> f64 {
        0.9 * (1.0 - (-0.35 * l).exp()) * (-b / 0.25).exp()
    }

    fn table() -> RotorTable {
        let tsr: Vec<f64> = (0..=60).map(|i| 2.0 + 0.2 * i as f64).collect();
        let pitch_rad: Vec<f64> = (0..=15).map(|i| 0.02 * i as f64).collect();
        let ct: Vec<f64> = pitch_rad
            .iter()
            .flat_map(|&b| tsr.iter().map(move |&l| ct_table(l, b)))
            .collect();
        let n = ct.len();
        RotorTable {
            tsr,
            pitch_rad,
            cp: vec![0.0; n],
            ct,
            cq: vec![0.0; n],
        }
    }

    /// Records of a "plant" whose thrust is 6 % above the static table's, at random
    /// (λ, β) in [4.5, 9.5] × [0.02, 0.18].
    fn plant_records(n: usize, seed: u64) -> Records {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut rec = Records {
            thrust_n: Vec::new(),
            rotor_speed_rad_s: Vec::new(),
            pitch_rad: Vec::new(),
            wind_m_s: Vec::new(),
            air_density_kg_m3: 1.225,
            rotor_radius_m: R,
        };
        for _ in 0..n {
            let l: f64 = rng.gen_range(4.5..9.5);
            let b: f64 = rng.gen_range(0.02..0.18);
            let v: f64 = rng.gen_range(6.0..14.0);
            rec.thrust_n
                .push(0.5 * 1.225 * PI * R * R * v * v * 1.06 * ct_table(l, b));
            rec.rotor_speed_rad_s.push(l * v / R);
            rec.pitch_rad.push(b);
            rec.wind_m_s.push(v);
        }
        rec
    }

    #[test]
    fn training_on_records_removes_the_static_table_bias() {
        let tab = table();
        let exact = TableInverter::from_rotor_table(&tab).unwrap();
        let (rec_ds, _) =
            dataset_from_records(&plant_records(1500, 1), &RecordFilter::default()).unwrap();
        let rec_domain = domain_of_samples(&rec_ds, 0.01).unwrap();
        let opts = TrainOptions {
            max_epochs: 200,
            seed: 4,
            ..Default::default()
        };
        let (net_rec, _) = train_mlp(&rec_ds, &opts).unwrap();
        let (tab_ds, _) = dataset_from_table(
            &tab,
            &DatasetOptions {
                tsr_min: 4.0,
                tsr_max: 10.0,
                pitch_min_rad: Some(0.0),
                pitch_max_rad: Some(0.2),
                n_pitch: 21,
                n_tsr: 80,
                ..Default::default()
            },
        )
        .unwrap();
        let both = Dataset::combine(&[(&tab_ds, 0.1), (&rec_ds, 0.9)]).unwrap();
        let (net_both, _) = train_mlp(&both, &opts).unwrap();
        let eval = plant_records(400, 2);
        let rec_inv = Inverter::Mlp {
            network: net_rec,
            domain: rec_domain,
        };
        let cmp = compare(
            &eval,
            &RecordFilter::default(),
            &[
                ("table", &exact),
                ("MLP records", &rec_inv),
                ("MLP combined", &net_both),
            ],
        )
        .unwrap();
        eprintln!("{cmp}");
        let [t, r, c] = [&cmp.rows[0], &cmp.rows[1], &cmp.rows[2]];
        // 6 % more thrust reads as a higher ratio, a lower λ, a higher wind.
        assert!(t.bias_m_s > 0.1, "{t:?}");
        assert!(r.bias_m_s.abs() < 0.1 * t.bias_m_s, "{r:?} vs {t:?}");
        assert!(r.mse_m2_s2 < 0.05 * t.mse_m2_s2, "{r:?} vs {t:?}");
        assert!(c.bias_m_s.abs() < 0.5 * t.bias_m_s, "{c:?} vs {t:?}");
    }
}
