//! Data readers and writers: OpenFAST time-series outputs and TurbSim wind files.
//!
//! - [`Record`]: a time vector and named [`Channel`]s in the file's own units, read by
//!   [`Record::read`] from OpenFAST text `.out`, binary `.outb` (all four `FileID`s of
//!   `WrBinFAST`) or CSV (`.csv`, `.csv.gz`, header `Name [unit]`); written by
//!   [`write_csv`], [`write_out`] and [`write_outb`].
//! - [`Role`] and [`ChannelMap`]: which channel is the thrust, the tower-top
//!   deflection, …; [`Record::signal`] returns it in SI units.
//! - Validation: [`Record::dt`] (uniform step), [`Record::check_finite`],
//!   [`Record::require_len`], and [`Record::window`].
//! - Wind: [`read_bts`] (TurbSim `.bts`) and [`read_wnd`] (Bladed-style `.wnd` with its
//!   TurbSim `.sum`), both giving a [`FullField`] that wraps a [`crate::wind::WindField`]
//!   with its time placement (Taylor's hypothesis as InflowWind applies it).
//!
//! Readers never panic on bad input: truncated, over-long or inconsistent files give
//! an [`IoError`] naming the file and, where it applies, the field, channel and row.

mod bladed;
mod bytes;
mod channels;
mod csv;
mod error;
mod full_field;
mod out_text;
mod outb;
mod record;
mod text;
mod time_column;
mod turbsim;
mod units;
mod validate;

pub use bladed::{
    parse_turbsim_summary, parse_wnd, read_wnd, read_wnd_with_summary, BladedSummary,
};
pub use channels::{ChannelMap, Resolved, Role, Selection};
pub use csv::{parse_csv, read_csv, write_csv};
pub use error::IoError;
pub use full_field::FullField;
pub use out_text::{parse_out, read_out, write_out};
pub use outb::{parse_outb, read_outb, write_outb, OutbFormat, OutbInfo};
pub use record::{Channel, Record};
pub use turbsim::{parse_bts, read_bts};
pub use units::{parse_unit, si_factor, Quantity};
pub use validate::DT_REL_TOL;

#[cfg(test)]
mod tests;
