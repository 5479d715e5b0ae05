//! The tensor-file container of Mitsuba's measured materials (`.bsdf` files of the RGL material
//! database), read and written: named, typed, n-dimensional arrays in one little-endian file.
//!
//! Layout (all integers little-endian):
//! - bytes 0–11: the magic `tensor_file` followed by a NUL byte;
//! - bytes 12–13: the format version, major 1 and minor 0;
//! - bytes 14–17: the number of fields (u32);
//! - the field table, per field: the name's length (u16) and its UTF-8 bytes, the rank (u16), the
//!   element type code (u8, see [`Dtype`]), the byte offset of the data from the start of the
//!   file (u64) and the extent along each dimension (rank × u64);
//! - each field's data, densely in row-major order (the last dimension contiguous), at its offset;
//!   writers align it to 8 bytes.
//!
//! Reading checks everything it relies on and names the file in every error: the magic, the
//! version, a field table that ends before the file does, known type codes, sizes that do not
//! overflow, data that lies inside the file, and names that occur once.

use anyhow::{bail, Result};
use std::path::Path;

/// The file's first 12 bytes.
pub const MAGIC: &[u8; 12] = b"tensor_file\0";

/// Element types, by their code in the field table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dtype {
    /// Unsigned 8-bit integer (code 1).
    U8,
    /// Signed 8-bit integer (code 2).
    I8,
    /// Unsigned 16-bit integer (code 3).
    U16,
    /// Signed 16-bit integer (code 4).
    I16,
    /// Unsigned 32-bit integer (code 5).
    U32,
    /// Signed 32-bit integer (code 6).
    I32,
    /// Unsigned 64-bit integer (code 7).
    U64,
    /// Signed 64-bit integer (code 8).
    I64,
    /// IEEE half-precision float (code 9).
    F16,
    /// IEEE single-precision float (code 10).
    F32,
    /// IEEE double-precision float (code 11).
    F64,
}

const DTYPES: [Dtype; 11] = [
    Dtype::U8,
    Dtype::I8,
    Dtype::U16,
    Dtype::I16,
    Dtype::U32,
    Dtype::I32,
    Dtype::U64,
    Dtype::I64,
    Dtype::F16,
    Dtype::F32,
    Dtype::F64,
];

impl Dtype {
    /// The type of a code, if known.
    pub fn from_code(code: u8) -> Option<Dtype> {
        DTYPES.get((code as usize).checked_sub(1)?).copied()
    }

    /// The code written to the field table.
    pub fn code(self) -> u8 {
        DTYPES.iter().position(|d| *d == self).unwrap_or(0) as u8 + 1
    }

    /// Bytes per element.
    pub fn size(self) -> usize {
        match self {
            Dtype::U8 | Dtype::I8 => 1,
            Dtype::U16 | Dtype::I16 | Dtype::F16 => 2,
            Dtype::U32 | Dtype::I32 | Dtype::F32 => 4,
            Dtype::U64 | Dtype::I64 | Dtype::F64 => 8,
        }
    }

    /// A short name for messages (`float32`, `uint8`, …).
    pub fn name(self) -> &'static str {
        match self {
            Dtype::U8 => "uint8",
            Dtype::I8 => "int8",
            Dtype::U16 => "uint16",
            Dtype::I16 => "int16",
            Dtype::U32 => "uint32",
            Dtype::I32 => "int32",
            Dtype::U64 => "uint64",
            Dtype::I64 => "int64",
            Dtype::F16 => "float16",
            Dtype::F32 => "float32",
            Dtype::F64 => "float64",
        }
    }
}

/// One named array: its element type, its shape and its raw little-endian bytes.
#[derive(Clone, Debug, PartialEq)]
pub struct Field {
    /// Element type.
    pub dtype: Dtype,
    /// Extent along each dimension, outermost first.
    pub shape: Vec<usize>,
    /// The elements' bytes (`shape` product × `dtype.size()` of them).
    pub bytes: Vec<u8>,
}

impl Field {
    /// A float32 field of `shape` (the product of `shape` must be `values.len()`).
    pub fn f32s(shape: &[usize], values: &[f32]) -> Field {
        debug_assert_eq!(shape.iter().product::<usize>(), values.len());
        Field {
            dtype: Dtype::F32,
            shape: shape.to_vec(),
            bytes: values.iter().flat_map(|v| v.to_le_bytes()).collect(),
        }
    }

    /// A one-dimensional uint8 field.
    pub fn u8s(values: &[u8]) -> Field {
        Field {
            dtype: Dtype::U8,
            shape: vec![values.len()],
            bytes: values.to_vec(),
        }
    }

    /// Number of elements.
    pub fn len(&self) -> usize {
        self.shape.iter().product()
    }

    /// Whether the field has no elements.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The elements as f32, for float32 fields (float64 and float16 are converted); `None` for
    /// integer types.
    pub fn to_f32(&self) -> Option<Vec<f32>> {
        let b = &self.bytes;
        match self.dtype {
            Dtype::F32 => Some(
                b.chunks_exact(4)
                    .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                    .collect(),
            ),
            Dtype::F64 => Some(
                b.chunks_exact(8)
                    .map(|c| {
                        let mut a = [0u8; 8];
                        a.copy_from_slice(c);
                        f64::from_le_bytes(a) as f32
                    })
                    .collect(),
            ),
            Dtype::F16 => Some(
                b.chunks_exact(2)
                    .map(|c| half_to_f32(u16::from_le_bytes([c[0], c[1]])))
                    .collect(),
            ),
            _ => None,
        }
    }
}

/// IEEE binary16 → f32.
fn half_to_f32(h: u16) -> f32 {
    let sign = if h & 0x8000 != 0 { -1.0 } else { 1.0 };
    let exp = ((h >> 10) & 0x1f) as i32;
    let frac = (h & 0x3ff) as f32;
    let mag = match exp {
        0 => frac * 2f32.powi(-24),
        31 if frac == 0.0 => f32::INFINITY,
        31 => f32::NAN,
        e => (1.0 + frac / 1024.0) * 2f32.powi(e - 15),
    };
    sign * mag
}

/// A whole tensor file: its fields in file order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TensorFile {
    /// (name, field), in the order of the field table.
    pub fields: Vec<(String, Field)>,
}

/// Reads little-endian integers from a byte slice, failing with "truncated" past its end.
struct Cursor<'a> {
    bytes: &'a [u8],
    pos: usize,
    label: &'a str,
}

impl<'a> Cursor<'a> {
    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8]> {
        let end = self.pos.checked_add(n).filter(|e| *e <= self.bytes.len());
        let Some(end) = end else {
            bail!(
                "{}: truncated: the file ends (at {} bytes) inside the field table, in {what}",
                self.label,
                self.bytes.len()
            );
        };
        let s = &self.bytes[self.pos..end];
        self.pos = end;
        Ok(s)
    }

    fn u8(&mut self, what: &str) -> Result<u8> {
        Ok(self.take(1, what)?[0])
    }

    fn u16(&mut self, what: &str) -> Result<u16> {
        let b = self.take(2, what)?;
        Ok(u16::from_le_bytes([b[0], b[1]]))
    }

    fn u32(&mut self, what: &str) -> Result<u32> {
        let b = self.take(4, what)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }

    fn u64(&mut self, what: &str) -> Result<u64> {
        let mut a = [0u8; 8];
        a.copy_from_slice(self.take(8, what)?);
        Ok(u64::from_le_bytes(a))
    }
}

/// The most dimensions a field may have (the format allows 65535; nothing real uses more than 5).
const MAX_RANK: usize = 32;

impl TensorFile {
    /// An empty file.
    pub fn new() -> TensorFile {
        TensorFile::default()
    }

    /// Adds (or replaces) a field.
    pub fn insert(&mut self, name: &str, field: Field) {
        if let Some(slot) = self.fields.iter_mut().find(|(n, _)| n == name) {
            slot.1 = field;
        } else {
            self.fields.push((name.to_string(), field));
        }
    }

    /// The field called `name`.
    pub fn get(&self, name: &str) -> Option<&Field> {
        self.fields.iter().find(|(n, _)| n == name).map(|(_, f)| f)
    }

    /// Reads and parses the file at `path`; errors name it.
    pub fn read(path: &Path) -> Result<TensorFile> {
        let label = path.display().to_string();
        let bytes =
            std::fs::read(path).map_err(|e| anyhow::anyhow!("{label}: cannot read: {e}"))?;
        TensorFile::parse(&bytes, &label)
    }

    /// Parses a whole file held in memory; `label` (the file name) starts every error.
    pub fn parse(bytes: &[u8], label: &str) -> Result<TensorFile> {
        if bytes.len() < 12 || &bytes[..12] != MAGIC {
            bail!(
                "{label}: not a tensor file (it does not start with \"tensor_file\"; a measured \
                 material is a .bsdf file of the RGL database)"
            );
        }
        let mut c = Cursor {
            bytes,
            pos: 12,
            label,
        };
        let (major, minor) = (c.u8("the version")?, c.u8("the version")?);
        if (major, minor) != (1, 0) {
            bail!("{label}: tensor file version {major}.{minor}; only version 1.0 is known");
        }
        let count = c.u32("the number of fields")?;
        let mut file = TensorFile::new();
        for k in 0..count {
            let what = format!("the entry of field {}", k + 1);
            let len = c.u16(&what)? as usize;
            let name = std::str::from_utf8(c.take(len, &what)?)
                .map_err(|_| {
                    anyhow::anyhow!("{label}: field {} has a name that is not UTF-8", k + 1)
                })?
                .to_string();
            let what = format!("the entry of field \"{name}\"");
            let rank = c.u16(&what)? as usize;
            let code = c.u8(&what)?;
            let offset = c.u64(&what)?;
            let Some(dtype) = Dtype::from_code(code) else {
                bail!("{label}: field \"{name}\" has the unknown element type code {code}");
            };
            if rank > MAX_RANK {
                bail!("{label}: field \"{name}\" has {rank} dimensions (at most {MAX_RANK})");
            }
            let mut shape = Vec::with_capacity(rank);
            for _ in 0..rank {
                shape.push(c.u64(&what)?);
            }
            let size = shape
                .iter()
                .try_fold(dtype.size() as u64, |acc, &d| acc.checked_mul(d))
                .filter(|s| *s <= usize::MAX as u64);
            let end = size.and_then(|s| offset.checked_add(s));
            let shown: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
            let Some(end) = end else {
                bail!(
                    "{label}: field \"{name}\" of shape [{}] is too large",
                    shown.join(", ")
                );
            };
            if end > bytes.len() as u64 {
                bail!(
                    "{label}: truncated: field \"{name}\" ({} [{}]) needs bytes {offset}..{end}, \
                     but the file has {} bytes",
                    dtype.name(),
                    shown.join(", "),
                    bytes.len()
                );
            }
            if file.get(&name).is_some() {
                bail!("{label}: field \"{name}\" occurs twice");
            }
            file.fields.push((
                name,
                Field {
                    dtype,
                    shape: shape.iter().map(|d| *d as usize).collect(),
                    bytes: bytes[offset as usize..end as usize].to_vec(),
                },
            ));
        }
        Ok(file)
    }

    /// The file's bytes: header, field table, then each field's data aligned to 8 bytes.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = Vec::new();
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&[1, 0]);
        out.extend_from_slice(&(self.fields.len() as u32).to_le_bytes());
        let table_len: usize = self
            .fields
            .iter()
            .map(|(n, f)| 2 + n.len() + 2 + 1 + 8 + 8 * f.shape.len())
            .sum();
        let mut offset = out.len() + table_len;
        let mut offsets = Vec::with_capacity(self.fields.len());
        for (_, f) in &self.fields {
            offset = offset.div_ceil(8) * 8;
            offsets.push(offset);
            offset += f.bytes.len();
        }
        for ((name, f), off) in self.fields.iter().zip(&offsets) {
            out.extend_from_slice(&(name.len() as u16).to_le_bytes());
            out.extend_from_slice(name.as_bytes());
            out.extend_from_slice(&(f.shape.len() as u16).to_le_bytes());
            out.push(f.dtype.code());
            out.extend_from_slice(&(*off as u64).to_le_bytes());
            for d in &f.shape {
                out.extend_from_slice(&(*d as u64).to_le_bytes());
            }
        }
        for ((_, f), off) in self.fields.iter().zip(&offsets) {
            out.resize(*off, 0);
            out.extend_from_slice(&f.bytes);
        }
        out
    }

    /// Writes the file to `path`.
    pub fn write(&self, path: &Path) -> Result<()> {
        std::fs::write(path, self.to_bytes())
            .map_err(|e| anyhow::anyhow!("{}: cannot write: {e}", path.display()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_round_trips_and_aligns_its_data() {
        let mut t = TensorFile::new();
        t.insert("description", Field::u8s(b"test"));
        t.insert("x", Field::f32s(&[2, 3], &[1.0, 2.0, 3.0, 4.0, 5.0, -6.5]));
        let bytes = t.to_bytes();
        let back = TensorFile::parse(&bytes, "t.bsdf").unwrap();
        assert_eq!(back, t);
        assert_eq!(back.get("x").unwrap().to_f32().unwrap()[5], -6.5);
        // Each field's data starts on an 8-byte boundary.
        let first: usize = 18 + (2 + 11 + 2 + 1 + 8 + 8) + (2 + 1 + 2 + 1 + 8 + 2 * 8);
        let aligned = first.div_ceil(8) * 8;
        assert_eq!(&bytes[aligned..aligned + 4], b"test");
    }

    #[test]
    fn broken_files_are_errors_that_name_the_file() {
        let mut t = TensorFile::new();
        t.insert("x", Field::f32s(&[4], &[1.0; 4]));
        let bytes = t.to_bytes();
        let e = TensorFile::parse(b"PNG whatever", "a.bsdf")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("a.bsdf: not a tensor file"), "{e}");
        let e = TensorFile::parse(&bytes[..bytes.len() - 1], "a.bsdf")
            .unwrap_err()
            .to_string();
        assert!(e.contains("a.bsdf: truncated: field \"x\""), "{e}");
        let e = TensorFile::parse(&bytes[..20], "a.bsdf")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("a.bsdf: truncated") && e.contains("field table"),
            "{e}"
        );
        let mut v = bytes.clone();
        v[12] = 2;
        let e = TensorFile::parse(&v, "a.bsdf").unwrap_err().to_string();
        assert!(e.contains("version 2.0"), "{e}");
        let mut v = bytes.clone();
        v[18 + 2 + 1 + 2] = 42; // the dtype code of "x"
        let e = TensorFile::parse(&v, "a.bsdf").unwrap_err().to_string();
        assert!(e.contains("unknown element type code 42"), "{e}");
    }

    #[test]
    fn half_floats_convert() {
        assert_eq!(half_to_f32(0x3c00), 1.0);
        assert_eq!(half_to_f32(0xc000), -2.0);
        assert_eq!(half_to_f32(0x0001), 2f32.powi(-24));
        assert!(half_to_f32(0x7c00).is_infinite());
    }
}
