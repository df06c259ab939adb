//! A little-endian cursor over the bytes of a binary file.
//!
//! Every read is bounds-checked and fails with [`IoError::Truncated`] naming the
//! field, so a short or corrupt file gives an error, never a panic.

use std::path::{Path, PathBuf};

use super::IoError;

/// Reads fixed-size little-endian fields from a byte slice.
pub(crate) struct Cursor<'a> {
    bytes: &'a [u8],
    pos: usize,
    path: &'a Path,
}

impl<'a> Cursor<'a> {
    /// A cursor at the start of `bytes`, which were read from `path`.
    pub(crate) fn new(bytes: &'a [u8], path: &'a Path) -> Self {
        Cursor {
            bytes,
            pos: 0,
            path,
        }
    }

    /// Current byte offset.
    pub(crate) fn pos(&self) -> usize {
        self.pos
    }

    /// Bytes not yet read.
    pub(crate) fn remaining(&self) -> usize {
        self.bytes.len() - self.pos
    }

    /// The file path (for error messages).
    pub(crate) fn path(&self) -> PathBuf {
        self.path.to_path_buf()
    }

    /// Takes the next `n` bytes.
    pub(crate) fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], IoError> {
        if n > self.remaining() {
            return Err(IoError::Truncated {
                path: self.path(),
                what: what.to_string(),
                offset: self.pos,
                needed: n,
                available: self.remaining(),
            });
        }
        let s = &self.bytes[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }

    fn array<const N: usize>(&mut self, what: &str) -> Result<[u8; N], IoError> {
        let s = self.take(N, what)?;
        let mut a = [0u8; N];
        a.copy_from_slice(s);
        Ok(a)
    }

    /// Reads an `i16`.
    pub(crate) fn i16(&mut self, what: &str) -> Result<i16, IoError> {
        Ok(i16::from_le_bytes(self.array(what)?))
    }

    /// Reads an `i32`.
    pub(crate) fn i32(&mut self, what: &str) -> Result<i32, IoError> {
        Ok(i32::from_le_bytes(self.array(what)?))
    }

    /// Reads an `f32`.
    pub(crate) fn f32(&mut self, what: &str) -> Result<f32, IoError> {
        Ok(f32::from_le_bytes(self.array(what)?))
    }

    /// Reads an `f64`.
    pub(crate) fn f64(&mut self, what: &str) -> Result<f64, IoError> {
        Ok(f64::from_le_bytes(self.array(what)?))
    }

    /// Reads `n` `f32` values.
    pub(crate) fn f32s(&mut self, n: usize, what: &str) -> Result<Vec<f32>, IoError> {
        let s = self.take(checked_bytes(n, 4, self, what)?, what)?;
        Ok(s.chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect())
    }

    /// Takes the bytes of `n` elements of `size` bytes, checking the product.
    pub(crate) fn take_elems(
        &mut self,
        n: usize,
        size: usize,
        what: &str,
    ) -> Result<&'a [u8], IoError> {
        let bytes = checked_bytes(n, size, self, what)?;
        self.take(bytes, what)
    }
}

fn checked_bytes(n: usize, size: usize, c: &Cursor<'_>, what: &str) -> Result<usize, IoError> {
    n.checked_mul(size).ok_or_else(|| IoError::Truncated {
        path: c.path(),
        what: what.to_string(),
        offset: c.pos,
        needed: usize::MAX,
        available: c.remaining(),
    })
}

/// Decodes little-endian `i16` values.
pub(crate) fn le_i16(c: &[u8]) -> i16 {
    i16::from_le_bytes([c[0], c[1]])
}

/// Converts a header count to `usize`, refusing negative values.
pub(crate) fn count(path: &Path, field: &'static str, v: i64) -> Result<usize, IoError> {
    usize::try_from(v).map_err(|_| IoError::BadHeader {
        path: path.to_path_buf(),
        field,
        expected: "a non-negative count".into(),
        found: v.to_string(),
    })
}

/// Reads a whole file into memory.
pub(crate) fn read_all(path: &Path) -> Result<Vec<u8>, IoError> {
    std::fs::read(path).map_err(|e| IoError::os(path, e))
}
