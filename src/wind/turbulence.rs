//! Turbulent full-field wind by the Veers (spectral) method, with IEC 61400-1 Kaimal
//! spectra and exponential coherence (see [`super::iec`]).
//!
//! # Method
//!
//! The field is a periodic series of `N` samples at `dt` on an `ny × nz` grid. For the
//! paired positive frequencies `f_k = k Δf`, `Δf = 1 / (N dt)`, `k = 1 … ⌈N/2⌉ − 1`, each
//! component's Fourier coefficients over the `n_p` grid points are
//!
//! ```text
//! X_k = sqrt(S(f_k) Δf / 2) · L(f_k) · (e^{iθ_1}, …, e^{iθ_np})ᵀ,    θ_j ~ U[0, 2π)
//! ```
//!
//! with `L(f) Lᵀ(f) = Coh(f)`, `Coh_ij(f) = exp(−b(f) r_ij)` the IEC coherence matrix
//! (Cholesky factor). Because the IEC Kaimal spectrum is the same at every point,
//! `S_ij(f) = S(f) Coh_ij(f)` and only the coherence needs factorising. `X_0 = 0` (the mean
//! is the power-law profile, added afterwards), the Nyquist coefficient (even `N`) is 0,
//! `X_{N−k} = conj(X_k)`, and `x[n] = Σ_k X_k e^{2πi kn/N}` (one complex inverse FFT gives two
//! real points: `ifft(X_p + i X_q) = x_p + i x_q`). The variance at a point is then
//! `Σ_k S(f_k) Δf` in expectation, and exactly that at the first point of the Cholesky order.
//!
//! # Cost: coherence bins
//!
//! The coherence matrix depends on frequency only through the decay rate `b(f)` (the IEC model
//! has the same form for every pair). A full Cholesky per frequency costs `n_p³ / 3` flop
//! (3.8 Mflop for 15 × 15) times `N / 2` frequencies (25 Gflop for 660 s at 0.05 s). Instead,
//! with a tolerance `ε` ([`TurbulenceConfig::coherence_tolerance`]):
//!
//! * `b` is split into geometric bins of ratio `q²`, and every frequency in a bin uses the
//!   factor at the bin's geometric centre `b*`. For a ratio `k = b / b*` (or `b* / b`) the largest
//!   error over all separations is `max_r |e^{−b r} − e^{−b* r}| = (k − 1) k^{−k/(k−1)}`, so
//!   choosing `q` with `(q − 1) q^{−q/(q−1)} = ε` bounds the coherence error by `ε`
//!   (`ε = 0.005` gives `q² ≈ 1.0276`, 85 factorisations per decade of `b`; `ε = 0.001`
//!   gives `q² ≈ 1.0055`, 424 per decade);
//! * where `exp(−b r_min) ≤ ε` (`r_min` the smallest grid spacing) the factor is the identity:
//!   the points are generated uncorrelated, again with coherence error at most `ε`.
//!
//! The auto-spectra stay exact, since every row of a Cholesky factor of a coherence matrix has
//! unit norm. Measured for 15 × 15 points 6 m apart (84 m square), 12 m/s, class B, 13 200
//! samples at 0.05 s (`cargo bench --bench wind`, 2 shared cores under load): `ε = 0.005`,
//! 138 factorisations, 582 of 6599 frequencies correlated, 0.79 s; `ε = 0.001`, 444 and 759,
//! 1.25 s; exact (`ε = 0`), 6599 factorisations, about 43 s (4.3 s for a tenth of the record).
//! The default is `ε = 0.005`, below the sampling error of any coherence estimate from a 10-min
//! record. `ε = 0` factorises at every frequency.
//!
//! # Ordering and scaling
//!
//! The grid point nearest the hub comes first in the Cholesky order, so its Fourier amplitudes
//! are exactly `sqrt(S Δf / 2)`: its spectrum is the target at every bin, with no random
//! amplitude. A periodic record cannot hold the variance below `Δf` (for u at 12 m/s and
//! `Λ1 = 42 m`, `∫_0^{Δf/2} S` is about 8 % of σ² for 660 s, 21 % for 205 s); with
//! [`VarianceScaling::Hub`] all amplitudes of a component are scaled by one factor so that the
//! hub point's standard deviation is exactly `σ_k` (TurbSim's `ScaleIEC = 1`), with
//! [`VarianceScaling::None`] the spectrum is the unscaled Kaimal one (TurbSim's `ScaleIEC = 0`).
//!
//! v and w use the IEC coherence as well with [`CrossPointCoherence::Iec`], or are independent
//! across points with [`CrossPointCoherence::Uncorrelated`] (the default, as TurbSim's `IECKAI`
//! with `SCMod2 = SCMod3 = NONE`). The three components are uncorrelated with each other.
//!
//! Each component draws its phases from its own ChaCha20 stream (`seed`, stream 0, 1, 2), by
//! frequency and then by point in Cholesky order, so a seed gives the same field on every
//! platform. A phase `e^{iθ}` is a point drawn uniformly in the unit disc (rejection from the
//! square) and normalised, which is exactly uniform in θ and avoids a `sin_cos` per draw.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha20Rng;
use rustfft::{num_complex::Complex, FftPlanner};

use super::error::{non_negative, positive, WindError};
use super::iec::{IecTurbulenceClass, KaimalModel};
use super::shear::{PowerLawShear, IEC_SHEAR_EXPONENT};
use super::WindField;

/// How strong the turbulence is.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum TurbulenceLevel {
    /// Longitudinal turbulence intensity `σ1 / V_hub` [-], in [0, 1].
    Intensity(f64),
    /// IEC class with the normal turbulence model, `σ1 = I_ref (0.75 V_hub + 5.6)`.
    Iec(IecTurbulenceClass),
}

/// Spatial coherence of the v and w components.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum CrossPointCoherence {
    /// Independent at every grid point (TurbSim's default for IEC Kaimal).
    Uncorrelated,
    /// The same exponential IEC coherence as u.
    Iec,
}

/// Whether the generated variance is scaled to the target.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum VarianceScaling {
    /// Plain Kaimal amplitudes; the variance misses the part of the spectrum below `Δf`.
    None,
    /// One factor per component so that the hub point's standard deviation is exactly σ_k.
    Hub,
}

/// A rectangular y–z grid centred on the hub.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GridSpec {
    /// Number of points across (y).
    pub ny: usize,
    /// Number of points up (z).
    pub nz: usize,
    /// Extent in y, from the first to the last point [m].
    pub width_m: f64,
    /// Extent in z, from the first to the last point [m].
    pub height_m: f64,
}

impl GridSpec {
    /// A square grid of `n × n` points spanning `side_m` [m].
    pub fn square(n: usize, side_m: f64) -> Self {
        Self {
            ny: n,
            nz: n,
            width_m: side_m,
            height_m: side_m,
        }
    }

    /// A square grid of `n × n` points over 1.2 rotor diameters (as TurbSim's 84 m grid for
    /// the 70 m WindPACT 1.5 MW rotor), `rotor_diameter_m` [m].
    pub fn for_rotor(rotor_diameter_m: f64, n: usize) -> Self {
        Self::square(n, 1.2 * rotor_diameter_m)
    }

    fn axis(n: usize, extent: f64, centre: f64) -> Vec<f64> {
        if n == 1 {
            return vec![centre];
        }
        (0..n)
            .map(|i| centre - 0.5 * extent + extent * i as f64 / (n - 1) as f64)
            .collect()
    }
}

/// Everything that defines a turbulent field; [`TurbulenceConfig::generate`] builds it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TurbulenceConfig {
    /// Hub height above ground [m].
    pub hub_height_m: f64,
    /// Mean longitudinal wind speed at hub height [m/s].
    pub mean_hub_speed_m_s: f64,
    /// Turbulence intensity or IEC class.
    pub turbulence: TurbulenceLevel,
    /// Power-law exponent α of the mean profile [-] (default 0.2).
    pub shear_exponent: f64,
    /// The grid, centred on (y = 0, z = hub height).
    pub grid: GridSpec,
    /// Number of time samples N (the FFT length, default 13 200).
    pub nt: usize,
    /// Time step [s] (default 0.05).
    pub dt_s: f64,
    /// Seed of the random phases (default 0).
    pub seed: u64,
    /// Coherence of v and w across points (default uncorrelated).
    pub vw_coherence: CrossPointCoherence,
    /// Variance scaling (default [`VarianceScaling::Hub`]).
    pub variance_scaling: VarianceScaling,
    /// Largest allowed error ε of the generated coherence against the IEC model [-], in
    /// [0, 0.1] (default 0.005; 0 factorises at every frequency).
    pub coherence_tolerance: f64,
}

/// What a generation did (for logs and checks).
#[derive(Debug, Clone, PartialEq)]
pub struct GenerationReport {
    /// Number of Cholesky factorisations computed.
    pub cholesky_factorisations: usize,
    /// Number of frequencies generated with a coherence factor (the rest uncorrelated).
    pub correlated_frequencies: usize,
    /// Number of paired positive frequencies.
    pub frequencies: usize,
    /// Bound on the coherence error [-] (the tolerance).
    pub coherence_error_bound: f64,
    /// Target standard deviations σ_u, σ_v, σ_w [m/s].
    pub target_sigma_m_s: [f64; 3],
    /// Factor applied to the amplitudes of u, v, w (1 without scaling) [-].
    pub variance_scale: [f64; 3],
    /// Grid indices (iy, iz) of the point nearest the hub (first in the Cholesky order).
    pub hub_point: (usize, usize),
}

impl TurbulenceConfig {
    /// A config with the defaults listed on the fields (α = 0.2, 660 s at 0.05 s, seed 0).
    pub fn new(
        hub_height_m: f64,
        mean_hub_speed_m_s: f64,
        turbulence: TurbulenceLevel,
        grid: GridSpec,
    ) -> Self {
        Self {
            hub_height_m,
            mean_hub_speed_m_s,
            turbulence,
            shear_exponent: IEC_SHEAR_EXPONENT,
            grid,
            nt: 13_200,
            dt_s: 0.05,
            seed: 0,
            vw_coherence: CrossPointCoherence::Uncorrelated,
            variance_scaling: VarianceScaling::Hub,
            coherence_tolerance: 0.005,
        }
    }

    /// Longitudinal standard deviation σ1 [m/s].
    pub fn sigma1_m_s(&self) -> f64 {
        match self.turbulence {
            TurbulenceLevel::Intensity(ti) => ti * self.mean_hub_speed_m_s,
            TurbulenceLevel::Iec(class) => class.ntm_sigma1(self.mean_hub_speed_m_s),
        }
    }

    /// Checks every parameter, naming the first bad one.
    pub fn validate(&self) -> Result<(), WindError> {
        positive("hub_height_m", self.hub_height_m)?;
        positive("mean_hub_speed_m_s", self.mean_hub_speed_m_s)?;
        if let TurbulenceLevel::Intensity(ti) = self.turbulence {
            if !(ti.is_finite() && (0.0..=1.0).contains(&ti)) {
                return Err(WindError::InvalidParameter {
                    name: "turbulence_intensity",
                    value: ti,
                    expected: "a value in [0, 1]",
                });
            }
        }
        PowerLawShear::new(self.hub_height_m, self.shear_exponent)?;
        for (name, n) in [("grid.ny", self.grid.ny), ("grid.nz", self.grid.nz)] {
            if n == 0 {
                return Err(WindError::InvalidCount {
                    name,
                    value: n,
                    expected: "at least 1 grid point",
                });
            }
        }
        if self.grid.ny > 1 {
            positive("grid.width_m", self.grid.width_m)?;
        }
        if self.grid.nz > 1 {
            positive("grid.height_m", self.grid.height_m)?;
        }
        if self.grid.nz > 1 && self.hub_height_m - 0.5 * self.grid.height_m <= 0.0 {
            return Err(WindError::InvalidParameter {
                name: "grid.height_m",
                value: self.grid.height_m,
                expected: "a grid whose lowest row is above the ground (height < 2 hub_height_m)",
            });
        }
        if self.nt < 4 {
            return Err(WindError::InvalidCount {
                name: "nt",
                value: self.nt,
                expected: "at least 4 time samples",
            });
        }
        positive("dt_s", self.dt_s)?;
        let tol = non_negative("coherence_tolerance", self.coherence_tolerance)?;
        if tol > 0.1 {
            return Err(WindError::InvalidParameter {
                name: "coherence_tolerance",
                value: tol,
                expected: "a value in [0, 0.1]",
            });
        }
        Ok(())
    }

    /// The IEC Kaimal model of this config.
    pub fn kaimal(&self) -> Result<KaimalModel, WindError> {
        KaimalModel::new(
            self.hub_height_m,
            self.mean_hub_speed_m_s,
            self.sigma1_m_s(),
        )
    }

    /// Generates the field.
    pub fn generate(&self) -> Result<WindField, WindError> {
        self.generate_with_report().map(|(field, _)| field)
    }

    /// Generates the field and reports what the generation did.
    pub fn generate_with_report(&self) -> Result<(WindField, GenerationReport), WindError> {
        self.validate()?;
        let model = self.kaimal()?;
        let shear = PowerLawShear::new(self.hub_height_m, self.shear_exponent)?;
        let y = GridSpec::axis(self.grid.ny, self.grid.width_m, 0.0);
        let z = GridSpec::axis(self.grid.nz, self.grid.height_m, self.hub_height_m);
        let (ny, nz, n) = (y.len(), z.len(), self.nt);
        let np = ny * nz;

        // Cholesky order: the point nearest the hub first, then the others in grid order.
        let dist_hub = |p: usize| (y[p % ny]).hypot(z[p / ny] - self.hub_height_m);
        let hub = (0..np)
            .min_by(|&a, &b| dist_hub(a).total_cmp(&dist_hub(b)))
            .unwrap_or(0);
        let pairs = PairTable::new(&y, &z, hub);

        let df = 1.0 / (n as f64 * self.dt_s);
        let nf = (n - 1) / 2; // paired positive frequencies k = 1..=nf
        let freq = |k: usize| k as f64 * df;

        // Amplitudes sqrt(S Δf / 2) per component, with the optional hub scaling.
        let mut amp = [vec![0.0; nf], vec![0.0; nf], vec![0.0; nf]];
        let mut scale = [1.0; 3];
        for (c, amp) in amp.iter_mut().enumerate() {
            let comp = model.components[c];
            let mut var = 0.0;
            for (k, a) in amp.iter_mut().enumerate() {
                let s = comp.psd(freq(k + 1), model.v_hub_m_s) * df;
                var += s;
                *a = (0.5 * s).sqrt();
            }
            if self.variance_scaling == VarianceScaling::Hub && var > 0.0 {
                scale[c] = comp.sigma_m_s / var.sqrt();
                amp.iter_mut().for_each(|a| *a *= scale[c]);
            }
        }

        let correlated = [
            true,
            self.vw_coherence == CrossPointCoherence::Iec,
            self.vw_coherence == CrossPointCoherence::Iec,
        ];
        let bins = CoherenceBins::new(
            self.coherence_tolerance,
            model.coherence_decay_per_m(0.0),
            pairs.r_min,
        );
        let mut rngs: [ChaCha20Rng; 3] = std::array::from_fn(|c| {
            let mut r = ChaCha20Rng::seed_from_u64(self.seed);
            r.set_stream(c as u64);
            r
        });
        let mut report = GenerationReport {
            cholesky_factorisations: 0,
            correlated_frequencies: 0,
            frequencies: nf,
            coherence_error_bound: self.coherence_tolerance,
            target_sigma_m_s: model.components.map(|c| c.sigma_m_s),
            variance_scale: scale,
            hub_point: (hub % ny, hub / ny),
        };

        // Half spectra, [component][k − 1][point in grid order] (written in this order).
        let mut half: [Vec<Complex<f64>>; 3] =
            std::array::from_fn(|_| vec![Complex::new(0.0, 0.0); np * nf]);
        let mut factor: Option<i64> = None;
        let mut l = vec![0.0; np * (np + 1) / 2];
        let (mut re, mut im) = (vec![0.0; np], vec![0.0; np]);
        for k in 0..nf {
            let f = freq(k + 1);
            let b = model.coherence_decay_per_m(f);
            let bin = if np > 1 { bins.bin(b) } else { None };
            if let Some((id, b_star)) = bin {
                if factor != Some(id) {
                    pairs.coherence_packed(b_star, &mut l);
                    cholesky_in_place(&mut l, np).map_err(|_| WindError::NotPositiveDefinite {
                        decay_per_m: b_star,
                        frequency_hz: f,
                    })?;
                    factor = Some(id);
                    report.cholesky_factorisations += 1;
                }
                report.correlated_frequencies += 1;
            }
            for c in 0..3 {
                for (r, i) in re.iter_mut().zip(im.iter_mut()) {
                    (*r, *i) = unit_phasor(&mut rngs[c]);
                }
                let a = amp[c][k];
                let mix = bin.is_some() && correlated[c];
                for (i, &p) in pairs.order.iter().enumerate() {
                    let x = if mix {
                        let row = &l[i * (i + 1) / 2..i * (i + 1) / 2 + i + 1];
                        Complex::new(dot(row, &re[..=i]), dot(row, &im[..=i]))
                    } else {
                        Complex::new(re[i], im[i])
                    };
                    half[c][k * np + p] = x * a;
                }
            }
        }

        // Inverse FFT, two real points per complex transform, plus the mean profile.
        let fft = FftPlanner::<f64>::new().plan_fft_inverse(n);
        let mut buf = vec![Complex::new(0.0, 0.0); n];
        let mut scratch = vec![Complex::new(0.0, 0.0); fft.get_inplace_scratch_len()];
        let mut out: [Vec<f32>; 3] = std::array::from_fn(|_| vec![0.0; n * np]);
        let i = Complex::new(0.0, 1.0);
        for c in 0..3 {
            for p0 in (0..np).step_by(2) {
                let p1 = (p0 + 1 < np).then_some(p0 + 1);
                buf.iter_mut().for_each(|x| *x = Complex::new(0.0, 0.0));
                for k in 0..nf {
                    let xp = half[c][k * np + p0];
                    let xq = p1.map_or(Complex::new(0.0, 0.0), |q| half[c][k * np + q]);
                    buf[k + 1] = xp + i * xq;
                    buf[n - k - 1] = xp.conj() + i * xq.conj();
                }
                fft.process_with_scratch(&mut buf, &mut scratch);
                for (p, part) in [(Some(p0), 0), (p1, 1)] {
                    let Some(p) = p else { continue };
                    let mean = if c == 0 {
                        self.mean_hub_speed_m_s * shear.factor(z[p / ny])
                    } else {
                        0.0
                    };
                    for (t, x) in buf.iter().enumerate() {
                        let v = if part == 0 { x.re } else { x.im };
                        out[c][t * np + p] = (mean + v) as f32;
                    }
                }
            }
        }
        let [u, v, w] = out;
        Ok((
            WindField {
                dt_s: self.dt_s,
                y_m: y,
                z_m: z,
                hub_height_m: self.hub_height_m,
                mean_hub_speed_m_s: self.mean_hub_speed_m_s,
                u,
                v,
                w,
            },
            report,
        ))
    }
}

/// Grid points in Cholesky order and their pairwise distances, by class.
///
/// On a regular grid the distance of a pair depends only on `(|Δiy|, |Δiz|)`, so the coherence
/// matrix needs one exponential per class, `ny · nz` of them, instead of one per pair.
struct PairTable {
    /// Grid index (`iz · ny + iy`) of each point in Cholesky order (hub first).
    order: Vec<usize>,
    /// Distance class of each pair (i ≥ j) in Cholesky order, lower triangle packed by rows.
    class: Vec<u32>,
    /// Distance of each class [m].
    class_r: Vec<f64>,
    /// Smallest distance between two distinct points [m] (infinite for one point).
    r_min: f64,
}

impl PairTable {
    fn new(y: &[f64], z: &[f64], hub: usize) -> Self {
        let (ny, nz) = (y.len(), z.len());
        let np = ny * nz;
        let order: Vec<usize> = std::iter::once(hub)
            .chain((0..np).filter(|&p| p != hub))
            .collect();
        let dy = if ny > 1 { y[1] - y[0] } else { 0.0 };
        let dz = if nz > 1 { z[1] - z[0] } else { 0.0 };
        let mut class_r = vec![0.0; ny * nz];
        let mut r_min = f64::INFINITY;
        for (c, r) in class_r.iter_mut().enumerate() {
            let (jy, jz) = (c / nz, c % nz);
            *r = (jy as f64 * dy).hypot(jz as f64 * dz);
            if c > 0 {
                r_min = r_min.min(*r);
            }
        }
        let mut class = Vec::with_capacity(np * (np + 1) / 2);
        for i in 0..np {
            for j in 0..=i {
                let (a, b) = (order[i], order[j]);
                let jy = (a % ny).abs_diff(b % ny);
                let jz = (a / ny).abs_diff(b / ny);
                class.push((jy * nz + jz) as u32);
            }
        }
        Self {
            order,
            class,
            class_r,
            r_min,
        }
    }

    /// Fills `out` (packed lower triangle) with `exp(−b r_ij)`.
    fn coherence_packed(&self, b: f64, out: &mut [f64]) {
        let e: Vec<f64> = self.class_r.iter().map(|r| (-b * r).exp()).collect();
        for (o, &c) in out.iter_mut().zip(&self.class) {
            *o = e[c as usize];
        }
    }
}

/// A uniformly distributed unit phasor `(cos θ, sin θ)`: a point drawn uniformly in the unit
/// disc (by rejection from the square, acceptance π/4), normalised. Cheaper than `sin_cos`.
fn unit_phasor(rng: &mut ChaCha20Rng) -> (f64, f64) {
    loop {
        let x = 2.0 * rng.gen::<f64>() - 1.0;
        let y = 2.0 * rng.gen::<f64>() - 1.0;
        let s = x * x + y * y;
        if s > 1e-12 && s <= 1.0 {
            let inv = 1.0 / s.sqrt();
            return (x * inv, y * inv);
        }
    }
}

/// Dot product with four partial sums (lets the compiler use SIMD).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            acc[k] += x[k] * y[k];
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// In-place Cholesky (Cholesky–Banachiewicz, row by row) of a symmetric matrix stored as its
/// lower triangle packed by rows: `L_ij = (A_ij − Σ_{k<j} L_ik L_jk) / L_jj`,
/// `L_ii = sqrt(A_ii − Σ_{k<i} L_ik²)`. `Err` if a pivot is not positive.
fn cholesky_in_place(a: &mut [f64], n: usize) -> Result<(), ()> {
    for i in 0..n {
        let ri = i * (i + 1) / 2;
        for j in 0..=i {
            let rj = j * (j + 1) / 2;
            let (head, row_i) = a.split_at_mut(ri);
            let s = if j < i {
                row_i[j] - dot(&row_i[..j], &head[rj..rj + j])
            } else {
                row_i[j] - dot(&row_i[..j], &row_i[..j])
            };
            if j == i {
                if s.is_nan() || s <= 0.0 {
                    return Err(());
                }
                row_i[j] = s.sqrt();
            } else {
                row_i[j] = s / head[rj + j];
            }
        }
    }
    Ok(())
}

/// Geometric bins of the coherence decay rate b (see the module doc).
struct CoherenceBins {
    /// Bin ratio in log form, `ln q²`; 0 for exact factorisation at every b.
    log_ratio: f64,
    /// Lower edge of bin 0 [1/m].
    b0: f64,
    /// Above this b the factor is the identity [1/m].
    b_cut: f64,
}

impl CoherenceBins {
    fn new(tolerance: f64, b0: f64, r_min: f64) -> Self {
        if tolerance <= 0.0 {
            return Self {
                log_ratio: 0.0,
                b0,
                b_cut: f64::INFINITY,
            };
        }
        let q = bin_half_ratio(tolerance);
        Self {
            log_ratio: 2.0 * q.ln(),
            b0,
            b_cut: -tolerance.ln() / r_min,
        }
    }

    /// `(bin id, b*)` for a decay rate b, or `None` when the factor is the identity.
    fn bin(&self, b: f64) -> Option<(i64, f64)> {
        if b >= self.b_cut {
            return None;
        }
        if self.log_ratio == 0.0 {
            return Some((b.to_bits() as i64, b));
        }
        let j = ((b / self.b0).ln() / self.log_ratio).floor().max(0.0);
        Some((j as i64, self.b0 * ((j + 0.5) * self.log_ratio).exp()))
    }
}

/// Largest error `max_r |e^{−a r} − e^{−k a r}| = (k − 1) k^{−k/(k−1)}` for a ratio `k > 1`.
pub(crate) fn max_coherence_error(k: f64) -> f64 {
    (k - 1.0) * k.powf(-k / (k - 1.0))
}

/// The ratio q > 1 with `max_coherence_error(q) = tolerance` (bisection; tolerance in (0, 0.1]).
fn bin_half_ratio(tolerance: f64) -> f64 {
    let (mut lo, mut hi) = (1.0 + 1e-12, 2.0);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if max_coherence_error(mid) > tolerance {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    lo
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::signal::{welch_csd, welch_psd};
    use rustfft::FftPlanner;

    /// 5 × 5 points 10 m apart, 60 m hub, 10 m/s, TI 0.15, 4096 samples at 0.2 s (819 s).
    fn small(seed: u64) -> TurbulenceConfig {
        let mut c = TurbulenceConfig::new(
            60.0,
            10.0,
            TurbulenceLevel::Intensity(0.15),
            GridSpec::square(5, 40.0),
        );
        c.nt = 4096;
        c.dt_s = 0.2;
        c.seed = seed;
        c
    }

    fn series(f: &WindField, data: &[f32], iy: usize, iz: usize) -> Vec<f64> {
        (0..f.nt())
            .map(|t| f64::from(data[f.index(t, iz, iy)]))
            .collect()
    }

    fn var(x: &[f64]) -> f64 {
        let m = x.iter().sum::<f64>() / x.len() as f64;
        x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / x.len() as f64
    }

    #[test]
    fn bad_parameters_are_named() {
        type Edit = fn(&mut TurbulenceConfig);
        let cases: Vec<(Edit, &str)> = vec![
            (|c| c.mean_hub_speed_m_s = -1.0, "mean_hub_speed_m_s"),
            (
                |c| c.turbulence = TurbulenceLevel::Intensity(1.5),
                "turbulence_intensity",
            ),
            (|c| c.grid.ny = 0, "grid.ny"),
            (|c| c.grid.height_m = 130.0, "grid.height_m"),
            (|c| c.nt = 2, "nt"),
            (|c| c.dt_s = 0.0, "dt_s"),
            (|c| c.shear_exponent = f64::NAN, "shear_exponent"),
            (|c| c.coherence_tolerance = 0.5, "coherence_tolerance"),
        ];
        for (edit, name) in cases {
            let mut c = small(0);
            edit(&mut c);
            let e = c.generate().unwrap_err();
            assert!(e.to_string().contains(name), "{name}: {e}");
        }
    }

    #[test]
    fn seed_reproducibility() {
        let mut c = small(7);
        c.nt = 512;
        let a = c.generate().unwrap();
        let b = c.generate().unwrap();
        assert_eq!(a, b);
        c.seed = 8;
        let d = c.generate().unwrap();
        assert_ne!(a.u, d.u);
        assert_ne!(a.w, d.w);
    }

    #[test]
    fn hub_fourier_amplitudes_are_exactly_kaimal() {
        // The hub point is first in the Cholesky order: |X_k|² = S(f_k) Δf / 2 exactly.
        let mut c = small(3);
        c.variance_scaling = VarianceScaling::None;
        let (f, rep) = c.generate_with_report().unwrap();
        assert_eq!(rep.hub_point, (2, 2));
        let m = c.kaimal().unwrap();
        let x = series(&f, &f.u, 2, 2);
        let n = x.len();
        let mut buf: Vec<Complex<f64>> = x.iter().map(|&v| Complex::new(v, 0.0)).collect();
        FftPlanner::new().plan_fft_forward(n).process(&mut buf);
        let df = 1.0 / (n as f64 * c.dt_s);
        for k in [1, 2, 10, 100, 1000, 2047] {
            let got = buf[k].norm_sqr() / (n * n) as f64;
            let want = 0.5 * m.components[0].psd(k as f64 * df, 10.0) * df;
            assert!((got / want - 1.0).abs() < 1e-3, "k {k}: {got} vs {want}");
        }
        assert!(buf[n / 2].norm() / (n as f64) < 1e-5);
    }

    #[test]
    fn spectra_match_kaimal_in_octave_bands() {
        // 16 384 samples at 0.2 s, Welch segments of 512 (63 segments). Over seeds 0–19 the
        // largest octave error was 11 % at the hub and, from 0.04 Hz, under 10 % for the
        // average over the points; in the 0.02–0.04 Hz octave the 25 points are nearly fully
        // coherent, so their average is no better than one point (up to 18 %), and it is left out.
        let mut c = small(11);
        c.nt = 16_384;
        c.variance_scaling = VarianceScaling::None;
        c.vw_coherence = CrossPointCoherence::Iec;
        let f = c.generate().unwrap();
        let m = c.kaimal().unwrap();
        let seg = 512;
        for (comp, data) in [(0, &f.u), (1, &f.v), (2, &f.w)] {
            // Hub point, and the average over all points.
            let (freq, hub) = welch_psd(&series(&f, data, 2, 2), c.dt_s, seg).unwrap();
            let mut all = vec![0.0; freq.len()];
            for iz in 0..5 {
                for iy in 0..5 {
                    let (_, p) = welch_psd(&series(&f, data, iy, iz), c.dt_s, seg).unwrap();
                    all.iter_mut().zip(&p).for_each(|(a, b)| *a += b / 25.0);
                }
            }
            let mut lo: f64 = 0.02;
            while lo < 2.0 {
                let hi = (2.0 * lo).min(2.4);
                let idx: Vec<usize> = (0..freq.len())
                    .filter(|&k| freq[k] >= lo && freq[k] < hi)
                    .collect();
                let target: f64 = idx
                    .iter()
                    .map(|&k| m.components[comp].psd(freq[k], 10.0))
                    .sum();
                for (name, est) in [("hub", &hub), ("all", &all)] {
                    if name == "all" && lo < 0.03 {
                        continue;
                    }
                    let got: f64 = idx.iter().map(|&k| est[k]).sum();
                    let ratio = got / target;
                    assert!(
                        (ratio - 1.0).abs() < 0.15,
                        "component {comp} {name} band {lo}-{hi} Hz: ratio {ratio}"
                    );
                }
                lo *= 2.0;
            }
        }
    }

    #[test]
    fn hub_turbulence_intensity_and_shear_profile() {
        let c = small(5);
        let (f, rep) = c.generate_with_report().unwrap();
        let sig = [1.5, 1.2, 0.75];
        for (k, data) in [&f.u, &f.v, &f.w].into_iter().enumerate() {
            let s = var(&series(&f, data, 2, 2)).sqrt();
            assert!((s / sig[k] - 1.0).abs() < 1e-4, "component {k}: σ {s}");
            assert!(rep.variance_scale[k] > 1.0);
        }
        // Without scaling, the hub variance is the Kaimal variance between Δf/2 and Nyquist
        // (closed form), up to the rectangle rule.
        let mut c2 = small(5);
        c2.variance_scaling = VarianceScaling::None;
        let f2 = c2.generate().unwrap();
        let u = c2.kaimal().unwrap().components[0];
        let df = 1.0 / (4096.0 * 0.2);
        let expect =
            u.cumulative_variance(2.5 - df / 2.0, 10.0) - u.cumulative_variance(df / 2.0, 10.0);
        let got = var(&series(&f2, &f2.u, 2, 2));
        assert!((got / expect - 1.0).abs() < 0.01, "{got} vs {expect}");
        assert!(
            got < 0.95 * 1.5f64.powi(2),
            "an 819 s record misses about 7 % of σ²"
        );
        // Every point: mean on the power law (exactly, the series are periodic); variance
        // near σ² on average.
        let mut mean_var = 0.0;
        for iz in 0..5 {
            let zf = (f.z_m[iz] / 60.0).powf(0.2);
            for iy in 0..5 {
                let x = series(&f, &f.u, iy, iz);
                let mu = x.iter().sum::<f64>() / x.len() as f64;
                assert!((mu - 10.0 * zf).abs() < 1e-4, "({iy},{iz}): {mu}");
                let vm = series(&f, &f.v, iy, iz).iter().sum::<f64>() / 4096.0;
                assert!(vm.abs() < 1e-5);
                mean_var += var(&x) / 25.0;
            }
        }
        assert!((mean_var.sqrt() / 1.5 - 1.0).abs() < 0.1, "{mean_var}");
    }

    #[test]
    fn iec_class_sets_ntm_sigma() {
        let mut c = small(1);
        c.nt = 256;
        c.turbulence = TurbulenceLevel::Iec(IecTurbulenceClass::A);
        let (_, rep) = c.generate_with_report().unwrap();
        assert!((rep.target_sigma_m_s[0] - 0.16 * (7.5 + 5.6)).abs() < 1e-12);
        assert!((rep.target_sigma_m_s[2] - 0.5 * 0.16 * 13.1).abs() < 1e-12);
    }

    /// Pooled Welch co-coherence of u over all grid pairs with separation `r` [m], against the
    /// IEC target, averaged over the bins where the target lies in [0.7, 1), [0.45, 0.7) and
    /// [0.25, 0.45): `(r, band lower edge, estimate, target)`. With `iec` false, the mean
    /// co-coherence over the first 99 bins.
    fn coherence_error(
        f: &WindField,
        c: &TurbulenceConfig,
        data: &[f32],
        iec: bool,
    ) -> Vec<(f64, f64, f64, f64)> {
        let m = c.kaimal().unwrap();
        let seg = 1024;
        let mut out = Vec::new();
        for step in [1usize, 2, 4] {
            let r = 10.0 * step as f64;
            let mut sxy: Vec<f64> = Vec::new();
            let mut sxx: Vec<f64> = Vec::new();
            let mut syy: Vec<f64> = Vec::new();
            let mut freq = Vec::new();
            let n = f.y_m.len();
            for a in 0..n {
                for b in 0..n - step {
                    for (p, q) in [((b, a), (b + step, a)), ((a, b), (a, b + step))] {
                        let x = series(f, data, p.0, p.1);
                        let y = series(f, data, q.0, q.1);
                        let (fr, pxy) = welch_csd(&x, &y, c.dt_s, seg).unwrap();
                        let (_, pxx) = welch_psd(&x, c.dt_s, seg).unwrap();
                        let (_, pyy) = welch_psd(&y, c.dt_s, seg).unwrap();
                        if sxy.is_empty() {
                            sxy = vec![0.0; fr.len()];
                            sxx = vec![0.0; fr.len()];
                            syy = vec![0.0; fr.len()];
                            freq = fr;
                        }
                        for k in 0..freq.len() {
                            sxy[k] += pxy[k].re;
                            sxx[k] += pxx[k];
                            syy[k] += pyy[k];
                        }
                    }
                }
            }
            if !iec {
                let got = (1..100)
                    .map(|k| sxy[k] / (sxx[k] * syy[k]).sqrt())
                    .sum::<f64>()
                    / 99.0;
                out.push((r, 0.0, got, 0.0));
                continue;
            }
            for (lo, hi) in [(0.7, 1.0), (0.45, 0.7), (0.25, 0.45)] {
                let (mut got, mut want, mut count) = (0.0, 0.0, 0);
                for k in 1..freq.len() {
                    let target = m.coherence(r, freq[k]);
                    if (lo..hi).contains(&target) {
                        got += sxy[k] / (sxx[k] * syy[k]).sqrt();
                        want += target;
                        count += 1;
                    }
                }
                if count > 0 {
                    out.push((r, lo, got / count as f64, want / count as f64));
                }
            }
        }
        out
    }

    #[test]
    fn coherence_matches_iec_at_several_separations() {
        // 7 × 7 points 10 m apart, 8192 samples at 0.5 s: Welch bins of 0.002 Hz resolve the
        // coherence at 40 m. Tolerance on the band-averaged pooled co-coherence: 0.04 at 10 m
        // (84 pairs), 0.07 at 20 m (70 pairs), 0.15 at 40 m (42 pairs, few bins per band); the
        // largest errors over seeds 21–40 (u and w) were 0.022, 0.050 and 0.111. A squared
        // coherence, for comparison, would be off by 0.14 at 10 m and 0.22 at 40 m.
        for seed in [21, 22] {
            let mut c = small(seed);
            c.nt = 8192;
            c.dt_s = 0.5;
            c.grid = GridSpec::square(7, 60.0);
            c.vw_coherence = CrossPointCoherence::Iec;
            let f = c.generate().unwrap();
            for data in [&f.u, &f.w] {
                for (r, band, got, want) in coherence_error(&f, &c, data, true) {
                    let tol = if r > 30.0 {
                        0.15
                    } else if r > 15.0 {
                        0.07
                    } else {
                        0.04
                    };
                    assert!(
                        (got - want).abs() < tol,
                        "seed {seed}, r {r} m, band {band}: {got} vs {want}"
                    );
                }
            }
            // Default: v (and w) uncorrelated across points, co-coherence near 0.
            c.vw_coherence = CrossPointCoherence::Uncorrelated;
            let g = c.generate().unwrap();
            assert_eq!(f.u, g.u);
            for (r, _, got, _) in coherence_error(&g, &c, &g.v, false) {
                assert!(got.abs() < 0.08, "v at r {r} m: {got}");
            }
        }
    }

    #[test]
    fn packed_cholesky_reproduces_the_matrix() {
        let (y, z) = (vec![-7.0, 0.0, 7.0, 14.0], vec![50.0, 57.0, 64.0]);
        let pairs = PairTable::new(&y, &z, 5);
        let np = 12;
        let mut l = vec![0.0; np * (np + 1) / 2];
        pairs.coherence_packed(0.03, &mut l);
        let a = l.clone();
        cholesky_in_place(&mut l, np).unwrap();
        let at = |m: &[f64], i: usize, j: usize| if j <= i { m[i * (i + 1) / 2 + j] } else { 0.0 };
        for i in 0..np {
            for j in 0..=i {
                let s: f64 = (0..=j).map(|k| at(&l, i, k) * at(&l, j, k)).sum();
                assert!((s - at(&a, i, j)).abs() < 1e-12, "({i},{j})");
                // Against the distance computed directly.
                let (p, q) = (pairs.order[i], pairs.order[j]);
                let r = (y[p % 4] - y[q % 4]).hypot(z[p / 4] - z[q / 4]);
                assert!((at(&a, i, j) - (-0.03 * r).exp()).abs() < 1e-15);
            }
        }
        assert_eq!(pairs.order[0], 5);
        assert!((pairs.r_min - 7.0).abs() < 1e-12);
        let mut bad = vec![1.0, 2.0, 1.0];
        assert!(cholesky_in_place(&mut bad, 2).is_err());
    }

    #[test]
    fn bins_bound_the_coherence_error() {
        for tol in [0.001, 0.005, 0.02] {
            let q = bin_half_ratio(tol);
            assert!((max_coherence_error(q) - tol).abs() < 1e-9);
            // Brute force max over r of the error against the closed form.
            let brute = (1..20000)
                .map(|i| {
                    let r = i as f64 * 1e-3;
                    ((-r).exp() - (-q * r).exp()).abs()
                })
                .fold(0.0, f64::max);
            assert!((brute - tol).abs() < 1e-6, "{brute} vs {tol}");
            let bins = CoherenceBins::new(tol, 0.004, 5.0);
            for i in 0..2000 {
                let b = 0.004 * (1.0 + 0.01 * i as f64).powf(1.7);
                let worst = match bins.bin(b) {
                    Some((_, bs)) => (0..400)
                        .map(|j| {
                            let r = 0.5 * j as f64;
                            ((-b * r).exp() - (-bs * r).exp()).abs()
                        })
                        .fold(0.0, f64::max),
                    None => (-b * 5.0).exp(),
                };
                assert!(worst <= tol * (1.0 + 1e-9), "b {b}: {worst}");
            }
        }
    }

    #[test]
    fn exact_and_binned_agree_at_the_hub_and_stay_close_elsewhere() {
        let mut exact = small(4);
        exact.nt = 1024;
        exact.coherence_tolerance = 0.0;
        let mut binned = exact.clone();
        binned.coherence_tolerance = 0.005;
        let (a, ra) = exact.generate_with_report().unwrap();
        let (b, rb) = binned.generate_with_report().unwrap();
        assert_eq!(ra.cholesky_factorisations, ra.frequencies);
        assert!(rb.cholesky_factorisations < ra.frequencies / 4, "{rb:?}");
        assert_eq!(series(&a, &a.u, 2, 2), series(&b, &b.u, 2, 2));
        let d: Vec<f64> =
            a.u.iter()
                .zip(&b.u)
                .map(|(x, y)| f64::from(x - y))
                .collect();
        let rms = (d.iter().map(|v| v * v).sum::<f64>() / d.len() as f64).sqrt();
        assert!(rms < 0.1 * 1.5, "{rms}");
    }
}
