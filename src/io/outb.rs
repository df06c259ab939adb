//! OpenFAST binary output (`.outb`), as written by `WrBinFAST` in OpenFAST's
//! `modules/nwtc-library/src/NWTC_IO.f90` and read by `ReadFASTbinary`.
//!
//! Layout (little-endian, no record markers):
//!
//! | field | type | present |
//! |---|---|---|
//! | `FileID` | i16 | always: 1 `WithTime`, 2 `WithoutTime`, 3 `NoCompressWithoutTime`, 4 `ChanLen_In` |
//! | `LenName` | i16 | FileID 4 only; otherwise 10 |
//! | `NumOutChans`, `NT` | i32, i32 | always (channels exclude time) |
//! | `TimeScl`, `TimeOff` | f64, f64 | FileID 1 |
//! | `TimeOut1`, `TimeIncr` | f64, f64 | FileID 2, 3, 4 |
//! | `ColScl[N]`, `ColOff[N]` | f32 × N each | FileID 1, 2, 4 |
//! | `LenDesc`, `DescStr` | i32, bytes | always |
//! | `ChanName[N+1]`, `ChanUnit[N+1]` | `LenName` bytes each, space padded | always (entry 0 is time) |
//! | packed time | i32 × NT | FileID 1 |
//! | data | i16 × N·NT (FileID 1, 2, 4) or f64 × N·NT (FileID 3), time-major | always |
//!
//! Decoding, as `ReadFASTbinary` (and weio, openfast_io) do, in double precision:
//! value `x = (p − ColOff) / ColScl` for packed `p`; time `t_k = TimeOut1 + k·TimeIncr`, or
//! `t_k = (p_k − TimeOff) / TimeScl` for FileID 1. The writer quantises as `WrBinFAST`:
//! `ColScl = 65535 / (max − min)` (or `65535/√ε_f32` for a constant channel),
//! `ColOff = −32768 − ColScl·min`, both single precision, `p = nint(clamp(ColScl·x + ColOff))`;
//! time for FileID 1 with `TimeScl = 131071/(t_max − t_min)`, `TimeOff = −65536 − TimeScl·t_min`.
//! A channel whose stored scale and offset are both NaN (`WrBinFAST` on a NaN channel)
//! decodes to NaN, so that using it fails validation.

use std::path::Path;

use super::bytes::{self, Cursor};
use super::record::{Channel, Record};
use super::IoError;

/// The four OpenFAST binary output layouts (`FileFmtID_*` in `NWTC_IO.f90`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutbFormat {
    /// FileID 1: time stored as packed 32-bit integers, channels as 16-bit.
    WithTime,
    /// FileID 2: first time and step only, channels as 16-bit; names 10 characters.
    WithoutTime,
    /// FileID 3: first time and step only, channels as 64-bit floats; names 10 characters.
    NoCompressWithoutTime,
    /// FileID 4: as 2, with the name length stored in the file (OpenFAST's default).
    ChanLenIn,
}

impl OutbFormat {
    /// The `FileID` stored in the file.
    pub fn file_id(self) -> i16 {
        match self {
            OutbFormat::WithTime => 1,
            OutbFormat::WithoutTime => 2,
            OutbFormat::NoCompressWithoutTime => 3,
            OutbFormat::ChanLenIn => 4,
        }
    }

    /// The format with this `FileID`, if any.
    pub fn from_file_id(id: i16) -> Option<Self> {
        match id {
            1 => Some(OutbFormat::WithTime),
            2 => Some(OutbFormat::WithoutTime),
            3 => Some(OutbFormat::NoCompressWithoutTime),
            4 => Some(OutbFormat::ChanLenIn),
            _ => None,
        }
    }

    fn packed(self) -> bool {
        self != OutbFormat::NoCompressWithoutTime
    }
}

/// Fixed name length of FileID 1–3 [characters].
const LEN_NAME_FIXED: usize = 10;

/// Reads an `.outb` file.
pub fn read_outb(path: &Path) -> Result<Record, IoError> {
    let bytes = bytes::read_all(path)?;
    parse_outb(&bytes, path).map(|(r, _)| r)
}

/// Decodes the bytes of an `.outb` file; also returns its format and description.
pub fn parse_outb(bytes: &[u8], path: &Path) -> Result<(Record, OutbInfo), IoError> {
    let mut c = Cursor::new(bytes, path);
    let id = c.i16("FileID")?;
    let format = OutbFormat::from_file_id(id).ok_or_else(|| IoError::BadHeader {
        path: path.to_path_buf(),
        field: "FileID",
        expected: "1, 2, 3 or 4 (an OpenFAST binary output file)".into(),
        found: id.to_string(),
    })?;
    let len_name = if format == OutbFormat::ChanLenIn {
        let l = c.i16("LenName")?;
        if l < 1 {
            return Err(IoError::BadHeader {
                path: path.to_path_buf(),
                field: "LenName",
                expected: "a positive name length".into(),
                found: l.to_string(),
            });
        }
        l as usize
    } else {
        LEN_NAME_FIXED
    };
    let n_chan = bytes::count(path, "NumOutChans", c.i32("NumOutChans")?.into())?;
    let nt = bytes::count(path, "NT", c.i32("NT")?.into())?;
    let (t_a, t_b) = (c.f64("time scale/first time")?, c.f64("time offset/step")?);
    let (scl, off) = if format.packed() {
        (c.f32s(n_chan, "ColScl")?, c.f32s(n_chan, "ColOff")?)
    } else {
        (Vec::new(), Vec::new())
    };
    let len_desc = bytes::count(path, "LenDesc", c.i32("LenDesc")?.into())?;
    let desc = ascii(c.take(len_desc, "DescStr")?);
    let mut names = Vec::with_capacity(n_chan + 1);
    for i in 0..=n_chan {
        names.push(ascii(c.take(len_name, &format!("ChanName({})", i + 1))?));
    }
    let mut units = Vec::with_capacity(n_chan + 1);
    for i in 0..=n_chan {
        let u = ascii(c.take(len_name, &format!("ChanUnit({})", i + 1))?);
        units.push(strip_parens(&u).to_string());
    }
    let time_s: Vec<f64> = if format == OutbFormat::WithTime {
        let raw = c.take_elems(nt, 4, "packed time")?;
        raw.chunks_exact(4)
            .map(|b| (i32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64 - t_b) / t_a)
            .collect()
    } else {
        (0..nt).map(|k| t_a + t_b * k as f64).collect()
    };
    let n_values = nt.checked_mul(n_chan).ok_or_else(|| IoError::BadHeader {
        path: path.to_path_buf(),
        field: "NT",
        expected: "NT × NumOutChans within the address space".into(),
        found: format!("{nt} × {n_chan}"),
    })?;
    let mut values: Vec<Vec<f64>> = (0..n_chan).map(|_| Vec::with_capacity(nt)).collect();
    if format.packed() {
        let raw = c.take_elems(n_values, 2, "channel data (i16)")?;
        let scl: Vec<f64> = scl.iter().map(|&s| s as f64).collect();
        let off: Vec<f64> = off.iter().map(|&o| o as f64).collect();
        if n_chan > 0 {
            for row in raw.chunks_exact(2 * n_chan) {
                for (ic, b) in row.chunks_exact(2).enumerate() {
                    let p = bytes::le_i16(b) as f64;
                    values[ic].push((p - off[ic]) / scl[ic]);
                }
            }
        }
    } else {
        let raw = c.take_elems(n_values, 8, "channel data (f64)")?;
        if n_chan > 0 {
            for row in raw.chunks_exact(8 * n_chan) {
                for (ic, b) in row.chunks_exact(8).enumerate() {
                    let mut a = [0u8; 8];
                    a.copy_from_slice(b);
                    values[ic].push(f64::from_le_bytes(a));
                }
            }
        }
    }
    if c.remaining() != 0 {
        return Err(IoError::TrailingBytes {
            path: path.to_path_buf(),
            expected: c.pos(),
            found: bytes.len(),
            extra: c.remaining(),
        });
    }
    if nt == 0 {
        return Err(IoError::Empty {
            path: path.to_path_buf(),
        });
    }
    let channels = names
        .into_iter()
        .zip(units)
        .skip(1)
        .zip(values)
        .map(|((name, unit), values)| Channel { name, unit, values })
        .collect();
    let record = Record {
        path: path.to_path_buf(),
        time_s,
        channels,
    };
    Ok((
        record,
        OutbInfo {
            format,
            description: desc,
        },
    ))
}

/// Header facts of an `.outb` file that a [`Record`] does not keep.
#[derive(Debug, Clone, PartialEq)]
pub struct OutbInfo {
    /// The layout found.
    pub format: OutbFormat,
    /// The description string (program, version, date).
    pub description: String,
}

fn ascii(b: &[u8]) -> String {
    String::from_utf8_lossy(b)
        .trim_matches(|c: char| c.is_whitespace() || c == '\0')
        .to_string()
}

/// Removes one pair of enclosing parentheses (`"(m/s)"` → `"m/s"`).
pub(crate) fn strip_parens(u: &str) -> &str {
    let u = u.trim();
    match u.strip_prefix('(').and_then(|s| s.strip_suffix(')')) {
        Some(inner) => inner.trim(),
        None => u,
    }
}

/// Writes `record` as an OpenFAST binary output file in the given layout.
///
/// FileID 2–4 need a uniform time step ([`Record::dt`]); FileID 1–3 need names and
/// units (with parentheses) of at most 10 characters. Quantisation follows `WrBinFAST`.
pub fn write_outb(record: &Record, path: &Path, format: OutbFormat) -> Result<(), IoError> {
    let bytes = encode_outb(record, path, format)?;
    std::fs::write(path, bytes).map_err(|e| IoError::os(path, e))
}

fn encode_outb(record: &Record, path: &Path, format: OutbFormat) -> Result<Vec<u8>, IoError> {
    record.check_lengths()?;
    let unwritable = |reason: String| IoError::Unwritable {
        path: path.to_path_buf(),
        reason,
    };
    let nt = record.time_s.len();
    if nt == 0 {
        return Err(unwritable("the record has no samples".into()));
    }
    let n_chan = record.channels.len();
    let n_i32 = |n: usize, what: &str| {
        i32::try_from(n).map_err(|_| unwritable(format!("{what} = {n} exceeds the i32 range")))
    };
    let mut names: Vec<String> = vec!["Time".into()];
    let mut units: Vec<String> = vec!["(s)".into()];
    for ch in &record.channels {
        names.push(ch.name.clone());
        units.push(format!("({})", ch.unit));
    }
    let len_name = if format == OutbFormat::ChanLenIn {
        let l = names
            .iter()
            .chain(&units)
            .map(|s| s.len())
            .max()
            .unwrap_or(1)
            .max(1);
        i16::try_from(l).map_err(|_| unwritable(format!("a name of {l} characters")))? as usize
    } else {
        if let Some(s) = names
            .iter()
            .chain(&units)
            .find(|s| s.len() > LEN_NAME_FIXED)
        {
            return Err(unwritable(format!(
                "{s:?} is longer than the {LEN_NAME_FIXED} characters of FileID {}",
                format.file_id()
            )));
        }
        LEN_NAME_FIXED
    };
    let mut out: Vec<u8> = Vec::new();
    out.extend(format.file_id().to_le_bytes());
    if format == OutbFormat::ChanLenIn {
        out.extend((len_name as i16).to_le_bytes());
    }
    out.extend(n_i32(n_chan, "NumOutChans")?.to_le_bytes());
    out.extend(n_i32(nt, "NT")?.to_le_bytes());

    let mut packed_time: Vec<i32> = Vec::new();
    if format == OutbFormat::WithTime {
        const I32_MAX: f64 = 65535.0;
        const I32_MIN: f64 = -65536.0;
        let t = &record.time_s;
        if let Some(k) = t.iter().position(|v| !v.is_finite()) {
            return Err(IoError::NonFinite {
                path: path.to_path_buf(),
                channel: "Time".into(),
                row: k,
                time_s: t[k],
                value: t[k],
            });
        }
        let t_min = t.iter().cloned().fold(f64::INFINITY, f64::min);
        let t_max = t.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let scl = if t_max == t_min {
            1.0
        } else {
            (I32_MAX - I32_MIN) / (t_max - t_min)
        };
        let off = I32_MIN - scl * t_min;
        packed_time = t
            .iter()
            .map(|&v| (scl * v + off).clamp(I32_MIN, I32_MAX).round() as i32)
            .collect();
        out.extend(scl.to_le_bytes());
        out.extend(off.to_le_bytes());
    } else {
        let dt = if nt > 1 { record.dt()? } else { 0.0 };
        out.extend(record.time_s[0].to_le_bytes());
        out.extend(dt.to_le_bytes());
    }

    let mut scales = Vec::with_capacity(n_chan);
    if format.packed() {
        const INT_MAX: f32 = 32767.0;
        const INT_MIN: f32 = -32768.0;
        const INT_RNG: f32 = INT_MAX - INT_MIN;
        let mut offs = Vec::with_capacity(n_chan);
        for ch in &record.channels {
            if let Some(k) = ch.values.iter().position(|v| !v.is_finite()) {
                return Err(unwritable(format!(
                    "channel {} has the non-finite value {} at row {k}; use FileID 3 to store it",
                    ch.name, ch.values[k]
                )));
            }
            let lo = ch.values.iter().cloned().fold(f64::INFINITY, f64::min);
            let hi = ch.values.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            let scl: f32 = if hi == lo {
                INT_RNG / f32::EPSILON.sqrt()
            } else {
                INT_RNG / ((hi - lo) as f32)
            };
            let off: f32 = INT_MIN - scl * (lo as f32);
            if !(scl.is_finite() && off.is_finite() && scl > 0.0) {
                return Err(unwritable(format!(
                    "channel {} spans [{lo}, {hi}], beyond what 16-bit packing with single-precision \
                     scale and offset can hold; use FileID 3",
                    ch.name
                )));
            }
            scales.push((scl, off));
            offs.push(off);
        }
        for (s, _) in &scales {
            out.extend(s.to_le_bytes());
        }
        for o in &offs {
            out.extend(o.to_le_bytes());
        }
    }
    let desc = format!(
        "Written by towerwse {} from {}",
        env!("CARGO_PKG_VERSION"),
        record.path.display()
    );
    out.extend(n_i32(desc.len(), "LenDesc")?.to_le_bytes());
    out.extend(desc.as_bytes());
    for s in names.iter().chain(&units) {
        out.extend(format!("{s:<len_name$}").as_bytes());
    }
    for p in &packed_time {
        out.extend(p.to_le_bytes());
    }
    for k in 0..nt {
        for (ic, ch) in record.channels.iter().enumerate() {
            let x = ch.values[k];
            if format.packed() {
                let (scl, off) = scales[ic];
                let y = ((scl as f64 * x + off as f64) as f32).clamp(-32768.0, 32767.0);
                out.extend((y.round() as i16).to_le_bytes());
            } else {
                out.extend(x.to_le_bytes());
            }
        }
    }
    Ok(out)
}
