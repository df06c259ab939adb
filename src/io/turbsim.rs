//! TurbSim full-field binary wind (`.bts`), as InflowWind reads it
//! (`IfW_TurbSim_Init` in OpenFAST `modules/inflowwind/src/InflowWind_IO.f90`).
//!
//! Layout (little-endian): header `FileID` i16 (7 non-periodic, 8 periodic);
//! `NZ`, `NY`, `NTwr`, `NSteps` i32; `dz`, `dy`, `dt`, `U_hub`, `z_hub`, `z_bottom` f32;
//! `Vslope`, `Voffset` f32 pairs for u, v, w; `DescLen` i32 and the description; then per
//! time step `i16[NZ][NY][3]` (component fastest, then y, then z) for the grid, followed
//! by `i16[NTwr][3]` for the tower points below the grid. Velocities are
//! `(p − Voffset)/Vslope` in single precision, as InflowWind computes them.
//! Grid: `y_j = −(NY−1)·dy/2 + j·dy`, `z_i = z_bottom + i·dz`. The tower points are
//! parsed past and not kept.

use std::path::Path;

use super::bytes::{self, Cursor};
use super::full_field::FullField;
use super::IoError;
use crate::wind::WindField;

/// Reads a TurbSim `.bts` file.
pub fn read_bts(path: &Path) -> Result<FullField, IoError> {
    let raw = bytes::read_all(path)?;
    parse_bts(&raw, path)
}

/// Decodes the bytes of a `.bts` file.
pub fn parse_bts(raw: &[u8], path: &Path) -> Result<FullField, IoError> {
    let mut c = Cursor::new(raw, path);
    let id = c.i16("FileID")?;
    if id != 7 && id != 8 {
        return Err(IoError::BadHeader {
            path: path.to_path_buf(),
            field: "FileID",
            expected: "7 or 8 (a TurbSim full-field binary file)".into(),
            found: id.to_string(),
        });
    }
    let nz = bytes::count(path, "NZGrids", c.i32("NZGrids")?.into())?;
    let ny = bytes::count(path, "NYGrids", c.i32("NYGrids")?.into())?;
    let ntwr = bytes::count(path, "NTGrids", c.i32("NTGrids")?.into())?;
    let nsteps = bytes::count(path, "NSteps", c.i32("NSteps")?.into())?;
    let dz = c.f32("dz")?;
    let dy = c.f32("dy")?;
    let dt = c.f32("dt")?;
    let mws = c.f32("mean wind speed")?;
    let z_hub = c.f32("hub height")?;
    let z_bottom = c.f32("grid base height")?;
    let mut slope = [0f32; 3];
    let mut offset = [0f32; 3];
    for k in 0..3 {
        slope[k] = c.f32("Vslope")?;
        offset[k] = c.f32("Voffset")?;
    }
    let ndesc = bytes::count(path, "DescLen", c.i32("DescLen")?.into())?;
    let desc = String::from_utf8_lossy(c.take(ndesc, "description")?)
        .trim()
        .to_string();
    let positive = |field: &'static str, v: f32| {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(IoError::BadHeader {
                path: path.to_path_buf(),
                field,
                expected: "a positive finite value".into(),
                found: v.to_string(),
            })
        }
    };
    positive("dt", dt)?;
    positive("mean wind speed", mws)?;
    if ny > 1 {
        positive("dy", dy)?;
    }
    if nz > 1 {
        positive("dz", dz)?;
    }
    for k in 0..3 {
        if !(slope[k].is_finite() && slope[k] != 0.0 && offset[k].is_finite()) {
            return Err(IoError::BadHeader {
                path: path.to_path_buf(),
                field: "Vslope/Voffset",
                expected: "finite, non-zero slope".into(),
                found: format!("{} / {}", slope[k], offset[k]),
            });
        }
    }
    let grid = ny * nz;
    let per_step = grid
        .checked_add(ntwr)
        .and_then(|n| n.checked_mul(3))
        .ok_or_else(|| IoError::BadHeader {
            path: path.to_path_buf(),
            field: "NYGrids/NZGrids/NTGrids",
            expected: "a grid size within the address space".into(),
            found: format!("{ny} × {nz} + {ntwr}"),
        })?;
    let total = per_step
        .checked_mul(nsteps)
        .ok_or_else(|| IoError::BadHeader {
            path: path.to_path_buf(),
            field: "NSteps",
            expected: "a file size within the address space".into(),
            found: nsteps.to_string(),
        })?;
    let data = c.take_elems(total, 2, "velocity data")?;
    if c.remaining() != 0 {
        return Err(IoError::TrailingBytes {
            path: path.to_path_buf(),
            expected: c.pos(),
            found: raw.len(),
            extra: c.remaining(),
        });
    }
    let n = grid * nsteps;
    let (mut u, mut v, mut w) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    for step in data.chunks_exact(2 * per_step) {
        for p in step[..6 * grid].chunks_exact(6) {
            let val =
                |k: usize| (bytes::le_i16(&p[2 * k..2 * k + 2]) as f32 - offset[k]) / slope[k];
            u.push(val(0));
            v.push(val(1));
            w.push(val(2));
        }
    }
    let half_width = 0.5 * (ny.saturating_sub(1)) as f64 * dy as f64;
    let periodic = id == 8;
    let field = WindField {
        dt_s: dt as f64,
        y_m: (0..ny)
            .map(|j| -half_width + j as f64 * dy as f64)
            .collect(),
        z_m: (0..nz)
            .map(|i| z_bottom as f64 + i as f64 * dz as f64)
            .collect(),
        hub_height_m: z_hub as f64,
        mean_hub_speed_m_s: mws as f64,
        u,
        v,
        w,
    };
    Ok(FullField {
        field,
        t0_s: if periodic {
            0.0
        } else {
            -half_width / mws as f64
        },
        periodic,
        turbulence_intensity_pct: None,
        description: desc,
    })
}
