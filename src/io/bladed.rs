//! Bladed-style full-field wind (`.wnd`) written by TurbSim, with its summary (`.sum`),
//! as InflowWind reads it (`IfW_Bladed_Init`, `Bladed_ReadTurbSimSummary`,
//! `Bladed_ReadHeader0/1`, `Bladed_ReadGrids` in OpenFAST's `InflowWind_IO.f90`).
//!
//! The `.wnd` stores normalised 16-bit values `p` per time step as `i16[NZ][NY][NComp]`
//! (component fastest). With the mean speed `U` from the header and the turbulence
//! intensities `TI` [%] (from the binary header of TurbType 4 when positive, else from the
//! `.sum`), InflowWind de-normalises
//!
//! `u = U + 0.001·U·TI_u/100 · p_u`,  `v = ±0.001·U·TI_v/100 · p_v`,  `w = 0.001·U·TI_w/100 · p_w`,
//!
//! where `v` takes the minus sign when the `.sum` says `BLADED LEFT-HAND RULE` (Bladed's
//! `v` points along −y). When the `.sum` says `CLOCKWISE` is true the y order of the
//! file is reversed. Grid: `y_j = −(NY−1)·Δy/2 + j·Δy`; `z_i = z_c − (NZ−1)·Δz/2 + i·Δz`
//! with grid centre `z_c` = hub height − `HEIGHT OFFSET`. Time step `Δt = Δx/U`.
//! The file holds `2·NStepsHalf` steps, or one more when present.
//! Native Bladed files (with a Bladed `.$PJ`-style summary) are not supported.

use std::path::{Path, PathBuf};

use super::bytes::{self, Cursor};
use super::full_field::FullField;
use super::IoError;
use crate::wind::WindField;

/// What InflowWind takes from a TurbSim `.sum` for a Bladed-style file.
#[derive(Debug, Clone, PartialEq)]
pub struct BladedSummary {
    /// y order reversed in the file (`CLOCKWISE` true).
    pub clockwise: bool,
    /// Hub (reference) height [m].
    pub hub_height_m: f64,
    /// Mean (advection) speed `UBar` [m/s].
    pub ubar_m_s: f64,
    /// Normalising turbulence intensities of u, v, w [%].
    pub ti_pct: [f64; 3],
    /// Vertical offset of the grid centre below the hub [m].
    pub height_offset_m: f64,
    /// Periodic file.
    pub periodic: bool,
    /// `v` is stored along −y (Bladed's left-hand rule).
    pub left_hand_rule: bool,
}

/// Reads a `.wnd` file and the `.sum` of the same root name beside it.
pub fn read_wnd(path: &Path) -> Result<FullField, IoError> {
    read_wnd_with_summary(path, &path.with_extension("sum"))
}

/// Reads a `.wnd` file with the given TurbSim summary file.
pub fn read_wnd_with_summary(path: &Path, sum_path: &Path) -> Result<FullField, IoError> {
    let text = std::fs::read(sum_path).map_err(|e| IoError::os(sum_path, e))?;
    let summary = parse_turbsim_summary(&String::from_utf8_lossy(&text), sum_path)?;
    let raw = bytes::read_all(path)?;
    parse_wnd(&raw, path, &summary)
}

/// Parses a TurbSim summary the way `Bladed_ReadTurbSimSummary` does: looks, in this
/// order, for `CLOCKWISE` (optional, only before the hub height), `HUB HEIGHT` or `ZHUB`
/// (first number of the line), `UBAR` (number after `=`) with the three TI lines after it
/// (number between `=` and `%`), then `HEIGHT OFFSET`, `PERIODIC` and
/// `BLADED LEFT-HAND RULE` (all optional), matching in upper case.
pub fn parse_turbsim_summary(text: &str, path: &Path) -> Result<BladedSummary, IoError> {
    let err = |line: usize, message: String| IoError::BadTextHeader {
        path: path.to_path_buf(),
        line,
        message,
    };
    let mut s = BladedSummary {
        clockwise: false,
        hub_height_m: 0.0,
        ubar_m_s: 0.0,
        ti_pct: [0.0; 3],
        height_offset_m: 0.0,
        periodic: false,
        left_hand_rule: false,
    };
    let (mut need_cw, mut need_hub, mut need_ubar, mut need_off, mut need_per) =
        (true, true, true, true, true);
    let lines: Vec<String> = text.lines().map(|l| l.to_uppercase()).collect();
    let mut i = 0;
    while i < lines.len() {
        let line = &lines[i];
        let lineno = i + 1;
        i += 1;
        if need_hub {
            if need_cw && line.contains("CLOCKWISE") {
                let w = line.split_whitespace().next().unwrap_or("");
                let w = w.trim_start_matches('.');
                match w.chars().next() {
                    Some('T') | Some('Y') => s.clockwise = true,
                    Some('F') | Some('N') => s.clockwise = false,
                    _ => {
                        return Err(err(
                            lineno,
                            format!("cannot read the rotation direction (CLOCKWISE) from {w:?}"),
                        ))
                    }
                }
                need_cw = false;
            }
            if line.contains("HUB HEIGHT") || line.contains("ZHUB") {
                s.hub_height_m = first_number(line)
                    .ok_or_else(|| err(lineno, "cannot read the hub height".into()))?;
                need_hub = false;
            }
        } else if need_ubar {
            if line.contains("UBAR") {
                s.ubar_m_s = after_equals(line, false)
                    .ok_or_else(|| err(lineno, "cannot read UBar".into()))?;
                for k in 0..3 {
                    let l = lines.get(i).ok_or_else(|| {
                        err(
                            i + 1,
                            "file ends before the three TI lines after UBar".into(),
                        )
                    })?;
                    s.ti_pct[k] = after_equals(l, true)
                        .ok_or_else(|| err(i + 1, format!("cannot read TI({})", k + 1)))?;
                    i += 1;
                }
                need_ubar = false;
            }
        } else if need_off {
            if line.contains("HEIGHT OFFSET") {
                s.height_offset_m = after_equals(line, false)
                    .ok_or_else(|| err(lineno, "cannot read the height offset".into()))?;
                need_off = false;
            }
        } else {
            if need_per && line.contains("PERIODIC") {
                s.periodic = true;
                need_per = false;
                continue;
            }
            if line.contains("BLADED LEFT-HAND RULE") {
                s.left_hand_rule = true;
                break;
            }
        }
    }
    if need_hub || need_ubar {
        return Err(err(
            lines.len(),
            format!(
                "missing {} (a TurbSim summary for a Bladed-style file must give the hub height and UBar with TI)",
                if need_hub { "the hub height" } else { "UBar" }
            ),
        ));
    }
    Ok(s)
}

fn first_number(line: &str) -> Option<f64> {
    line.split_whitespace().next()?.parse().ok()
}

fn after_equals(line: &str, to_percent: bool) -> Option<f64> {
    let rest = &line[line.find('=')? + 1..];
    let rest = if to_percent {
        rest.split('%').next().unwrap_or(rest)
    } else {
        rest
    };
    rest.split_whitespace().next()?.parse().ok()
}

struct Grid {
    ncomp: usize,
    dz: f64,
    dy: f64,
    dx: f64,
    nsteps_half: usize,
    mean_ws: f64,
    nz: usize,
    ny: usize,
    bin_ti: Option<[f64; 3]>,
}

fn bad(path: &Path, field: &'static str, expected: &str, found: impl ToString) -> IoError {
    IoError::BadHeader {
        path: path.to_path_buf(),
        field,
        expected: expected.to_string(),
        found: found.to_string(),
    }
}

/// `Bladed_ReadHeader0`: the old all-i16 header (file starts with −NComp).
fn header0(c: &mut Cursor<'_>, path: &Path) -> Result<Grid, IoError> {
    let ncomp = -(c.i16("NComp")? as i32);
    let dz = c.i16("DeltaZ")? as f64 * 0.001;
    let dy = c.i16("DeltaY")? as f64 * 0.001;
    let dx = c.i16("DeltaX")? as f64 * 0.001;
    let half = c.i16("NStepsHalf")?;
    let mws = 0.1 * c.i16("MWS10")? as f64;
    for f in ["zLu", "yLu", "xLu", "dummy", "rnd"] {
        c.i16(f)?;
    }
    let nz = c.i16("NZ1000")? as i64 / 1000;
    let ny = c.i16("NY1000")? as i64 / 1000;
    if ncomp == 3 {
        c.take(12, "header 0 length scales")?;
    }
    Ok(Grid {
        ncomp: bytes::count(path, "NComp", ncomp.into())?,
        dz,
        dy,
        dx,
        nsteps_half: bytes::count(path, "NStepsHalf", half.into())?,
        mean_ws: mws,
        nz: bytes::count(path, "NZ", nz)?,
        ny: bytes::count(path, "NY", ny)?,
        bin_ti: None,
    })
}

/// `Bladed_ReadHeader1`: the −99 header with a turbulence-type block.
fn header1(c: &mut Cursor<'_>, path: &Path) -> Result<Grid, IoError> {
    c.i16("file ID")?;
    let turb_type = c.i16("TurbType")?;
    let mut bin_ti = None;
    let ncomp: i64 = match turb_type {
        1 | 2 => 1,
        3 | 5 => 3,
        4 => {
            let n = c.i32("NComp")?;
            for f in ["Latitude", "RoughLen", "RefHeight"] {
                c.f32(f)?;
            }
            let ti = [c.f32("TI(u)")?, c.f32("TI(v)")?, c.f32("TI(w)")?];
            bin_ti = Some(ti.map(|x| x as f64));
            n.into()
        }
        7 | 8 => {
            c.i32("HeaderSize")?;
            c.i32("NComp")?.into()
        }
        other => return Err(bad(path, "TurbType", "1, 2, 3, 4, 5, 7 or 8", other)),
    };
    let dz = c.f32("DeltaZ")? as f64;
    let dy = c.f32("DeltaY")? as f64;
    let dx = c.f32("DeltaX")? as f64;
    let half = c.i32("NStepsHalf")?;
    let mws = c.f32("MeanWS")? as f64;
    for f in ["zLu", "yLu", "xLu"] {
        c.f32(f)?;
    }
    c.i32("dummy")?;
    c.i32("rnd")?;
    let nz = c.i32("NZ")?;
    let ny = c.i32("NY")?;
    if ncomp == 3 {
        c.take(24, "v and w length scales")?;
    }
    match turb_type {
        7 => {
            c.take(8, "coherence parameters")?;
        }
        8 => {
            c.take(64, "Mann model parameters")?;
        }
        _ => {}
    }
    Ok(Grid {
        ncomp: bytes::count(path, "NComp", ncomp)?,
        dz,
        dy,
        dx,
        nsteps_half: bytes::count(path, "NStepsHalf", half.into())?,
        mean_ws: mws,
        nz: bytes::count(path, "NZ", nz.into())?,
        ny: bytes::count(path, "NY", ny.into())?,
        bin_ti,
    })
}

/// Decodes a TurbSim-written Bladed-style `.wnd` with its parsed summary.
pub fn parse_wnd(raw: &[u8], path: &Path, sum: &BladedSummary) -> Result<FullField, IoError> {
    let mut c = Cursor::new(raw, path);
    let id = Cursor::new(raw, path).i16("file ID")?;
    let g = match id {
        -99 => header1(&mut c, path)?,
        -3..=-1 => header0(&mut c, path)?,
        other => {
            return Err(bad(
                path,
                "file ID",
                "-99, -1, -2 or -3 (a Bladed-style wind file)",
                other,
            ))
        }
    };
    if g.ncomp != 1 && g.ncomp != 3 {
        return Err(bad(path, "NComp", "1 or 3", g.ncomp));
    }
    if !(g.mean_ws.is_finite() && g.mean_ws > 0.0) {
        return Err(bad(path, "MeanWS", "a positive speed", g.mean_ws));
    }
    if !(g.dx.is_finite() && g.dx > 0.0) {
        return Err(bad(path, "DeltaX", "a positive spacing", g.dx));
    }
    if (sum.ubar_m_s - g.mean_ws).abs() > 0.1 {
        return Err(IoError::Inconsistent {
            path: path.to_path_buf(),
            message: format!(
                "mean speed {} m/s in the file but UBar {} m/s in its summary (were the .sum and .wnd generated together?)",
                g.mean_ws, sum.ubar_m_s
            ),
        });
    }
    let mut ti = sum.ti_pct;
    if let Some(b) = g.bin_ti {
        for k in 0..3 {
            if b[k] > 0.0 {
                ti[k] = b[k];
            }
        }
    }
    let u_mean = g.mean_ws;
    let mut scale = ti.map(|t| 0.001 * u_mean * t / 100.0);
    if sum.left_hand_rule {
        scale[1] = -scale[1];
    }
    let offset = [u_mean, 0.0, 0.0];
    let (ny, nz, ncomp) = (g.ny, g.nz, g.ncomp);
    let step_bytes = ny
        .checked_mul(nz)
        .and_then(|n| n.checked_mul(ncomp * 2))
        .ok_or_else(|| {
            bad(
                path,
                "NY/NZ",
                "a grid within the address space",
                format!("{ny} × {nz}"),
            )
        })?;
    let nsteps = g
        .nsteps_half
        .checked_mul(2)
        .ok_or_else(|| bad(path, "NStepsHalf", "a sane count", g.nsteps_half))?;
    let rem = c.remaining();
    let nsteps = if step_bytes > 0 && rem == (nsteps + 1) * step_bytes {
        nsteps + 1
    } else {
        nsteps
    };
    let data = c.take_elems(nsteps, step_bytes, "wind data")?;
    if c.remaining() != 0 {
        return Err(IoError::TrailingBytes {
            path: path.to_path_buf(),
            expected: c.pos(),
            found: raw.len(),
            extra: c.remaining(),
        });
    }
    let n = ny * nz * nsteps;
    let mut vel = [vec![0f32; n], vec![0f32; n], vec![0f32; n]];
    if step_bytes > 0 {
        for (it, step) in data.chunks_exact(step_bytes).enumerate() {
            for iz in 0..nz {
                for jf in 0..ny {
                    let iy = if sum.clockwise { ny - 1 - jf } else { jf };
                    let out = (it * nz + iz) * ny + iy;
                    let base = 2 * ncomp * (iz * ny + jf);
                    for k in 0..ncomp {
                        let p = bytes::le_i16(&step[base + 2 * k..base + 2 * k + 2]) as f64;
                        vel[k][out] = (offset[k] + scale[k] * p) as f32;
                    }
                }
            }
        }
    }
    let [u, v, w] = vel;
    let half_y = 0.5 * (ny.saturating_sub(1)) as f64 * g.dy;
    let half_z = 0.5 * (nz.saturating_sub(1)) as f64 * g.dz;
    let z_base = sum.hub_height_m - sum.height_offset_m - half_z;
    let field = WindField {
        dt_s: g.dx / u_mean,
        y_m: (0..ny).map(|j| -half_y + j as f64 * g.dy).collect(),
        z_m: (0..nz).map(|i| z_base + i as f64 * g.dz).collect(),
        hub_height_m: sum.hub_height_m,
        mean_hub_speed_m_s: u_mean,
        u,
        v,
        w,
    };
    Ok(FullField {
        field,
        t0_s: if sum.periodic { 0.0 } else { -half_y / u_mean },
        periodic: sum.periodic,
        turbulence_intensity_pct: Some(ti),
        description: format!("Bladed-style wind from {}", PathBuf::from(path).display()),
    })
}
