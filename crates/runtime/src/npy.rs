//! numpy's `.npy` and `.npz` files, the way tensors travel between hint2 and
//! a Python session (`hint2 model run --input NAME=x.npy --out y.npz`, the
//! export fixtures' reference outputs).
//!
//! Reading accepts format versions 1–3, C order, little-endian `f4`, `f8`,
//! `i4`, `i8` and `b1` (all turned into f32: the runtime's one value type);
//! `.npz` archives stored or deflated (`np.savez`, `np.savez_compressed`).
//! Writing produces version-1 `f4` arrays and stored `.npz` archives, which
//! `np.load` reads. Every size in a header is checked against the bytes that
//! follow before anything is allocated.

use std::io::{Read, Write};

use crate::nn::Tensor;

/// A malformed or unsupported file, with what is wrong.
#[derive(Clone, Debug, PartialEq)]
pub struct NpyError(pub String);

impl std::fmt::Display for NpyError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for NpyError {}

fn err<T>(m: impl Into<String>) -> Result<T, NpyError> {
    Err(NpyError(m.into()))
}

const MAGIC: &[u8] = b"\x93NUMPY";

/// numpy's largest rank (also keeps a written header within version 1's 64 KiB).
pub const MAX_RANK: usize = 64;

/// Parses one `.npy` file.
pub fn read_npy(bytes: &[u8]) -> Result<Tensor, NpyError> {
    if bytes.len() < 10 || &bytes[..6] != MAGIC {
        return err("not a .npy file (no \\x93NUMPY magic)");
    }
    let (major, minor) = (bytes[6], bytes[7]);
    let (hlen, start): (usize, usize) = match major {
        1 => (usize::from(u16::from_le_bytes([bytes[8], bytes[9]])), 10),
        2 | 3 if bytes.len() >= 12 => (
            u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize,
            12,
        ),
        _ => {
            return err(format!(
                ".npy format version {major}.{minor} is not supported"
            ));
        }
    };
    let Some(header) = bytes.get(start..start.saturating_add(hlen)) else {
        return err("the .npy header is truncated");
    };
    let header =
        std::str::from_utf8(header).map_err(|_| NpyError("the .npy header is not text".into()))?;
    let descr = dict_value(header, "descr")
        .ok_or_else(|| NpyError("the .npy header has no 'descr'".into()))?;
    let fortran = dict_value(header, "fortran_order").unwrap_or("False");
    if fortran.trim() != "False" {
        return err("Fortran-order arrays are not supported (save with np.ascontiguousarray)");
    }
    let shape_text = dict_value(header, "shape")
        .ok_or_else(|| NpyError("the .npy header has no 'shape'".into()))?;
    let shape = parse_shape(shape_text)?;
    if shape.len() > MAX_RANK {
        return err(format!(
            "rank {} is more than numpy's limit of {MAX_RANK}",
            shape.len()
        ));
    }
    if let Some(d) = shape.iter().find(|&&d| d > i64::MAX as usize) {
        return err(format!("dim {d} is out of range"));
    }
    let descr = descr.trim().trim_matches('\'').trim_matches('"');
    let (size, conv): (usize, fn(&[u8]) -> f32) = match descr {
        "<f4" => (4, |b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])),
        "<f8" => (8, |b| {
            f64::from_le_bytes(b.try_into().expect("8 bytes")) as f32
        }),
        "<i4" => (4, |b| i32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f32),
        "<i8" => (8, |b| {
            i64::from_le_bytes(b.try_into().expect("8 bytes")) as f32
        }),
        "|b1" | "|u1" => (1, |b| f32::from(b[0])),
        d => {
            return err(format!(
                "element type '{d}' is not supported (float32, float64, int32, int64 or bool, little-endian)"
            ));
        }
    };
    let numel = shape
        .iter()
        .try_fold(1usize, |n, &d| n.checked_mul(d))
        .ok_or_else(|| NpyError(format!("shape {shape:?} is too large")))?;
    let data = &bytes[start + hlen..];
    if numel.checked_mul(size) != Some(data.len()) {
        return err(format!(
            "shape {shape:?} of '{descr}' needs {} bytes of data, the file has {}",
            numel.saturating_mul(size),
            data.len()
        ));
    }
    Ok(Tensor::new(
        shape,
        data.chunks_exact(size).map(conv).collect(),
    ))
}

/// The text of `'key': value` in a Python dict literal (value up to the
/// next top-level comma).
fn dict_value<'a>(header: &'a str, key: &str) -> Option<&'a str> {
    let at = header
        .find(&format!("'{key}'"))
        .or_else(|| header.find(&format!("\"{key}\"")))?;
    let rest = &header[at + key.len() + 2..];
    let rest = rest.trim_start().strip_prefix(':')?.trim_start();
    let mut depth = 0usize;
    for (i, c) in rest.char_indices() {
        match c {
            '(' | '[' => depth += 1,
            ')' | ']' => depth = depth.saturating_sub(1),
            ',' | '}' if depth == 0 => return Some(&rest[..i]),
            _ => {}
        }
    }
    Some(rest)
}

fn parse_shape(s: &str) -> Result<Vec<usize>, NpyError> {
    let inner = s
        .trim()
        .strip_prefix('(')
        .and_then(|x| x.strip_suffix(')'))
        .ok_or_else(|| NpyError(format!("the .npy shape `{s}` is not a tuple")))?;
    inner
        .split(',')
        .map(str::trim)
        .filter(|x| !x.is_empty())
        .map(|x| {
            x.trim_end_matches('L')
                .parse::<usize>()
                .map_err(|_| NpyError(format!("the .npy shape `{s}` is not a tuple of sizes")))
        })
        .collect()
}

/// One `.npy` file (version 1, little-endian float32, C order).
pub fn write_npy(t: &Tensor) -> Vec<u8> {
    let dims: Vec<String> = t.shape.iter().map(usize::to_string).collect();
    let shape = match dims.len() {
        1 => format!("({},)", dims[0]),
        _ => format!("({})", dims.join(", ")),
    };
    let mut header = format!("{{'descr': '<f4', 'fortran_order': False, 'shape': {shape}, }}");
    // Pad so that the data starts at a multiple of 64 bytes, ending in '\n'.
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut out = Vec::with_capacity(10 + header.len() + 4 * t.data.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&[1, 0]);
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    for x in &t.data {
        out.extend_from_slice(&x.to_le_bytes());
    }
    out
}

/// Most bytes of `.npy` data an `.npz` archive may hold in all, and most
/// bytes of f32 values read from it (1 GiB each).
pub const MAX_MEMBER: u64 = 1 << 30;

/// Every array of an `.npz` archive, in archive order, by name (without
/// `.npy`). The members together may unpack to at most [`MAX_MEMBER`] bytes
/// and give at most as many bytes of f32 values.
pub fn read_npz(bytes: &[u8]) -> Result<Vec<(String, Tensor)>, NpyError> {
    let mut z = zip::ZipArchive::new(std::io::Cursor::new(bytes))
        .map_err(|e| NpyError(format!("not an .npz (zip) archive: {e}")))?;
    let mut out = Vec::with_capacity(z.len().min(1024));
    let (mut unpacked, mut values) = (0u64, 0u64);
    for i in 0..z.len() {
        let mut f = z
            .by_index(i)
            .map_err(|e| NpyError(format!("member {i} of the archive: {e}")))?;
        let name = f
            .name()
            .map_err(|e| NpyError(format!("member {i} of the archive: {e}")))?
            .to_string();
        let left = MAX_MEMBER - unpacked;
        if f.size() > left {
            return err(format!(
                "`{name}`: {} bytes; the archive's arrays may hold 1 GiB in all",
                f.size()
            ));
        }
        // The declared size is not trusted for the allocation.
        let mut buf = Vec::with_capacity((f.size() as usize).min(1 << 20));
        f.by_ref()
            .take(left + 1)
            .read_to_end(&mut buf)
            .map_err(|e| NpyError(format!("`{name}`: {e}")))?;
        unpacked += buf.len() as u64;
        if unpacked > MAX_MEMBER {
            return err(format!(
                "`{name}`: the archive's arrays unpack to more than 1 GiB"
            ));
        }
        let t = read_npy(&buf).map_err(|e| NpyError(format!("`{name}`: {e}")))?;
        values += 4 * t.data.len() as u64;
        if values > MAX_MEMBER {
            return err(format!(
                "`{name}`: the archive's arrays hold more than 1 GiB of float32 values"
            ));
        }
        out.push((name.strip_suffix(".npy").unwrap_or(&name).to_string(), t));
    }
    Ok(out)
}

/// An `.npz` archive (stored, uncompressed) of named arrays.
pub fn write_npz(arrays: &[(String, Tensor)]) -> Result<Vec<u8>, NpyError> {
    let mut z = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Stored)
        .large_file(arrays.iter().any(|(_, t)| t.data.len() > (1 << 28)));
    for (name, t) in arrays {
        z.start_file(format!("{name}.npy"), opts)
            .map_err(|e| NpyError(format!("`{name}`: {e}")))?;
        z.write_all(&write_npy(t))
            .map_err(|e| NpyError(format!("`{name}`: {e}")))?;
    }
    let cur = z.finish().map_err(|e| NpyError(e.to_string()))?;
    Ok(cur.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn npy_and_npz_round_trip() {
        let a = Tensor::new(vec![2, 3], vec![1.0, -2.5, 3.0, 0.0, 1e-7, 7.0]);
        let s = Tensor::new(vec![], vec![4.0]);
        let v = Tensor::new(vec![3], vec![1.0, 2.0, 3.0]);
        for t in [&a, &s, &v] {
            let b = write_npy(t);
            assert_eq!(b.len() % 64, (4 * t.data.len()) % 64);
            assert_eq!(&read_npy(&b).unwrap(), t);
        }
        let z = write_npz(&[("x".into(), a.clone()), ("y.z".into(), v.clone())]).unwrap();
        let back = read_npz(&z).unwrap();
        assert_eq!(back, vec![("x".to_string(), a), ("y.z".to_string(), v)]);
    }

    #[test]
    fn bad_npy_is_refused_naming_the_problem() {
        let good = write_npy(&Tensor::new(vec![2, 2], vec![0.0; 4]));
        let e = read_npy(&good[..good.len() - 1]).unwrap_err().0;
        assert!(e.contains("needs 16 bytes of data, the file has 15"), "{e}");
        let e = read_npy(b"hello world").unwrap_err().0;
        assert!(e.contains("magic"), "{e}");
        let raw = |header: &str, data: &[u8]| {
            let mut b = MAGIC.to_vec();
            b.extend_from_slice(&[1, 0]);
            b.extend_from_slice(&(header.len() as u16).to_le_bytes());
            b.extend_from_slice(header.as_bytes());
            b.extend_from_slice(data);
            b
        };
        let huge = raw(
            "{'descr': '<f4', 'fortran_order': False, 'shape': (1000000, 1000000), }",
            &[0; 16],
        );
        let e = read_npy(&huge).unwrap_err().0;
        assert!(e.contains("needs") && e.contains("the file has 16"), "{e}");
        let over = raw(
            "{'descr': '<f4', 'fortran_order': False, 'shape': (1099511627776, 1099511627776), }",
            &[],
        );
        assert!(read_npy(&over).unwrap_err().0.contains("too large"));
        let big = raw(
            "{'descr': '<f4', 'fortran_order': False, 'shape': (18446744073709551615, 0), }",
            &[],
        );
        assert!(read_npy(&big).unwrap_err().0.contains("out of range"));
        let be = raw(
            "{'descr': '>f4', 'fortran_order': False, 'shape': (1,), }",
            &[0; 4],
        );
        assert!(read_npy(&be).unwrap_err().0.contains("not supported"));
        let f = raw(
            "{'descr': '<f4', 'fortran_order': True, 'shape': (1,), }",
            &[0; 4],
        );
        assert!(read_npy(&f).unwrap_err().0.contains("Fortran"));
        let i8 = raw(
            "{'descr': '<i8', 'fortran_order': False, 'shape': (2,), }",
            &[
                3, 0, 0, 0, 0, 0, 0, 0, 255, 255, 255, 255, 255, 255, 255, 255,
            ],
        );
        assert_eq!(read_npy(&i8).unwrap().data, vec![3.0, -1.0]);
    }
}
