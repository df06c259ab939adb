//! Tests of the readers and writers, against the shared reference data where it exists.

mod channels;
mod corrupt;
mod outb_reference;
mod roundtrip;
mod support;
mod text_formats;
mod wind_files;
