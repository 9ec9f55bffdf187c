//! `.npy` (NumPy format 1.0/2.0) read/write for 2-D `f64` and `u8` arrays.
//!
//! Written files are C-order, `<f8` or `|u1`, readable with `numpy.load`. Reading accepts
//! what NumPy itself writes for such arrays (C or Fortran order, either byte order for
//! `f8`) and rejects everything else with an error naming the file and the problem:
//! bad magic/header, wrong dtype, not 2-D, truncated data, trailing bytes.

use std::path::Path;

use nalgebra::DMatrix;
use npyz::{DType, NpyHeader, Order, WriteOptions, WriterBuilder};

use super::write_atomic;
use crate::error::{Error, Result};

/// dtype descriptor of written `f64` arrays.
pub const NPY_F64_DESCR: &str = "<f8";
/// dtype descriptor of written `u8` arrays.
pub const NPY_U8_DESCR: &str = "|u1";

/// Largest header we accept (NumPy writes < 1 KiB for plain arrays).
const MAX_HEADER_BYTES: usize = 1 << 16;

/// Encodes a matrix as `.npy` bytes (rows × cols, C order, `<f8`).
pub fn npy_f64_bytes(m: &DMatrix<f64>) -> Vec<u8> {
    encode(m, NPY_F64_DESCR)
}

/// Encodes a matrix as `.npy` bytes (rows × cols, C order, `|u1`).
pub fn npy_u8_bytes(m: &DMatrix<u8>) -> Vec<u8> {
    encode(m, NPY_U8_DESCR)
}

/// Writes `m` to `path` as `.npy` (`<f8`), atomically.
pub fn write_npy_f64(path: &Path, m: &DMatrix<f64>) -> Result<()> {
    write_atomic(path, &npy_f64_bytes(m))
}

/// Writes `m` to `path` as `.npy` (`|u1`), atomically.
pub fn write_npy_u8(path: &Path, m: &DMatrix<u8>) -> Result<()> {
    write_atomic(path, &npy_u8_bytes(m))
}

/// Reads a 2-D `f8` array from `path`.
pub fn read_npy_f64(path: &Path) -> Result<DMatrix<f64>> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, "read", e))?;
    parse_npy_f64(&bytes, path)
}

/// Reads a 2-D `u1` array from `path`.
pub fn read_npy_u8(path: &Path) -> Result<DMatrix<u8>> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, "read", e))?;
    parse_npy_u8(&bytes, path)
}

/// Decodes `.npy` bytes holding a 2-D `f8` array; `path` only labels errors.
pub fn parse_npy_f64(bytes: &[u8], path: &Path) -> Result<DMatrix<f64>> {
    let (rows, cols, order, descr, data) = parse_header(bytes, path, 8)?;
    let from: fn([u8; 8]) -> f64 = match descr.as_str() {
        "<f8" => f64::from_le_bytes,
        ">f8" => f64::from_be_bytes,
        other => return Err(dtype_error(path, other, "'<f8' (float64)")),
    };
    let values: Vec<f64> = data
        .chunks_exact(8)
        .map(|c| {
            let mut b = [0u8; 8];
            b.copy_from_slice(c);
            from(b)
        })
        .collect();
    Ok(to_matrix(rows, cols, order, &values))
}

/// Decodes `.npy` bytes holding a 2-D `u1` array; `path` only labels errors.
pub fn parse_npy_u8(bytes: &[u8], path: &Path) -> Result<DMatrix<u8>> {
    let (rows, cols, order, descr, data) = parse_header(bytes, path, 1)?;
    if !matches!(descr.as_str(), "|u1" | "<u1" | ">u1" | "=u1") {
        return Err(dtype_error(path, &descr, "'|u1' (uint8)"));
    }
    Ok(to_matrix(rows, cols, order, data))
}

fn encode<T: npyz::Serialize + Copy + nalgebra::Scalar>(m: &DMatrix<T>, descr: &str) -> Vec<u8> {
    let mut buf = Vec::new();
    // Both the descriptor and the in-memory Vec writer are fixed by this module, so the
    // only failures possible here are programming errors, not bad input.
    let dtype = DType::parse(&format!("'{descr}'")).expect("constant dtype descriptor parses");
    let mut w = WriteOptions::<T>::new()
        .dtype(dtype)
        .shape(&[m.nrows() as u64, m.ncols() as u64])
        .writer(&mut buf)
        .begin_nd()
        .expect("writing an npy header to memory cannot fail");
    for r in 0..m.nrows() {
        for c in 0..m.ncols() {
            w.push(&m[(r, c)]).expect("writing to memory cannot fail");
        }
    }
    w.finish().expect("writing to memory cannot fail");
    buf
}

fn dtype_error(path: &Path, found: &str, want: &str) -> Error {
    Error::invalid(path, "dtype", format!("expected {want}, found '{found}'"))
}

/// Validates the header and the data length; returns (rows, cols, order, descr, data).
fn parse_header<'a>(
    bytes: &'a [u8],
    path: &Path,
    item_size: usize,
) -> Result<(usize, usize, Order, String, &'a [u8])> {
    let bad = |reason: String| Error::invalid(path, "npy header", reason);
    if bytes.len() < 10 || &bytes[..6] != b"\x93NUMPY" {
        return Err(bad("not an .npy file (magic \\x93NUMPY missing)".into()));
    }
    let (len_bytes, prefix) = match bytes[6] {
        1 => (2, 10),
        2 | 3 => (4, 12),
        v => return Err(bad(format!("unsupported format version {v}"))),
    };
    if bytes.len() < prefix {
        return Err(bad("truncated header".into()));
    }
    let header_len = if len_bytes == 2 {
        u16::from_le_bytes([bytes[8], bytes[9]]) as usize
    } else {
        u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize
    };
    if header_len > MAX_HEADER_BYTES || prefix + header_len > bytes.len() {
        return Err(bad(format!(
            "truncated header (declares {header_len} bytes, file has {})",
            bytes.len().saturating_sub(prefix)
        )));
    }
    let text = std::str::from_utf8(&bytes[prefix..prefix + header_len])
        .map_err(|_| bad("header is not text".into()))?;
    precheck_shape(text).map_err(bad)?;
    let mut rest = bytes;
    let header =
        NpyHeader::from_reader(&mut rest).map_err(|e| bad(e.to_string().replace('\n', " ")))?;
    let descr = match header.dtype() {
        DType::Plain(t) => t.to_string(),
        other => return Err(dtype_error(path, &other.descr(), "a plain numeric dtype")),
    };
    let shape = header.shape();
    let &[rows, cols] = shape else {
        return Err(Error::invalid(
            path,
            "shape",
            format!("expected a 2-D array, found {} dimensions", shape.len()),
        ));
    };
    let (rows, cols) = match (usize::try_from(rows), usize::try_from(cols)) {
        (Ok(r), Ok(c)) => (r, c),
        _ => return Err(Error::invalid(path, "shape", "too large")),
    };
    let declared = match header.dtype().num_bytes() {
        Some(n) => n,
        None => return Err(Error::invalid(path, "dtype", "variable-size dtype")),
    };
    if declared != item_size {
        return Err(dtype_error(
            path,
            &descr,
            if item_size == 8 { "'<f8'" } else { "'|u1'" },
        ));
    }
    let expected = rows
        .checked_mul(cols)
        .and_then(|n| n.checked_mul(item_size))
        .ok_or_else(|| Error::invalid(path, "shape", "too large"))?;
    if rest.len() < expected {
        return Err(Error::invalid(
            path,
            "data",
            format!(
                "truncated: shape {rows}×{cols} needs {expected} bytes of data, file has {}",
                rest.len()
            ),
        ));
    }
    if rest.len() > expected {
        return Err(Error::invalid(
            path,
            "data",
            format!(
                "{} trailing bytes after the {rows}×{cols} array",
                rest.len() - expected
            ),
        ));
    }
    Ok((rows, cols, header.order(), descr, rest))
}

/// Rejects shapes whose element count overflows before npyz multiplies them.
fn precheck_shape(text: &str) -> std::result::Result<(), String> {
    let Some(at) = text.find("'shape'") else {
        return Ok(());
    };
    let after = &text[at + 7..];
    let (Some(open), Some(close)) = (after.find('('), after.find(')')) else {
        return Ok(());
    };
    if close < open {
        return Ok(());
    }
    let mut product: u64 = 1;
    for tok in after[open + 1..close].split(',').map(str::trim) {
        if tok.is_empty() {
            continue;
        }
        let Ok(n) = tok.parse::<u64>() else {
            return Ok(()); // npyz reports non-integers and negatives itself
        };
        product = product
            .checked_mul(n)
            .ok_or_else(|| "shape: element count overflows".to_string())?;
    }
    Ok(())
}

fn to_matrix<T: nalgebra::Scalar + Copy>(
    rows: usize,
    cols: usize,
    order: Order,
    values: &[T],
) -> DMatrix<T> {
    match order {
        Order::C => DMatrix::from_row_slice(rows, cols, values),
        Order::Fortran => DMatrix::from_column_slice(rows, cols, values),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> DMatrix<f64> {
        DMatrix::from_fn(3, 4, |r, c| r as f64 * 10.0 + c as f64 - 0.5)
    }

    #[test]
    fn f64_round_trip_is_exact_and_c_order() {
        let m = sample();
        let bytes = npy_f64_bytes(&m);
        assert_eq!(&bytes[..6], b"\x93NUMPY");
        // C order: the first two stored values are row 0, columns 0 and 1.
        let data = &bytes[bytes.len() - 12 * 8..];
        assert_eq!(
            f64::from_le_bytes(data[8..16].try_into().unwrap()),
            m[(0, 1)]
        );
        let back = parse_npy_f64(&bytes, Path::new("m.npy")).unwrap();
        assert_eq!(back, m);
    }

    #[test]
    fn u8_round_trip() {
        let m = DMatrix::from_fn(5, 61, |r, c| ((r * 61 + c) % 256) as u8);
        let back = parse_npy_u8(&npy_u8_bytes(&m), Path::new("s.npy")).unwrap();
        assert_eq!(back, m);
    }

    #[test]
    fn empty_rows_round_trip() {
        let m = DMatrix::<f64>::zeros(0, 16);
        assert_eq!(
            parse_npy_f64(&npy_f64_bytes(&m), Path::new("e.npy"))
                .unwrap()
                .shape(),
            (0, 16)
        );
    }

    #[test]
    fn truncated_data_is_reported() {
        let bytes = npy_f64_bytes(&sample());
        let err = parse_npy_f64(&bytes[..bytes.len() - 3], Path::new("dir/pose.npy"))
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("dir/pose.npy: data: truncated"), "{err}");
    }

    #[test]
    fn truncated_header_is_reported() {
        let bytes = npy_f64_bytes(&sample());
        let err = parse_npy_f64(&bytes[..40], Path::new("p.npy"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("p.npy: npy header: truncated"), "{err}");
    }

    #[test]
    fn trailing_bytes_are_reported() {
        let mut bytes = npy_f64_bytes(&sample());
        bytes.extend_from_slice(&[0; 8]);
        let err = parse_npy_f64(&bytes, Path::new("p.npy"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("8 trailing bytes"), "{err}");
    }

    #[test]
    fn wrong_dtype_is_reported() {
        let m = DMatrix::from_element(2, 2, 7u8);
        let err = parse_npy_f64(&npy_u8_bytes(&m), Path::new("j.npy"))
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("j.npy: dtype: expected '<f8'"), "{err}");
        let err = parse_npy_u8(&npy_f64_bytes(&sample()), Path::new("s.npy"))
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("s.npy: dtype"), "{err}");
    }

    #[test]
    fn not_npy_is_reported() {
        let err = parse_npy_f64(b"hello world, not numpy", Path::new("x.npy"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("magic"), "{err}");
    }

    /// Hand-built header as NumPy writes it, for 1-D / Fortran / big-endian cases.
    fn handmade(descr: &str, fortran: bool, shape: &str, data: &[u8]) -> Vec<u8> {
        let mut h = format!(
            "{{'descr': '{descr}', 'fortran_order': {}, 'shape': {shape}, }}",
            if fortran { "True" } else { "False" }
        );
        while (10 + h.len() + 1) % 64 != 0 {
            h.push(' ');
        }
        h.push('\n');
        let mut out = b"\x93NUMPY\x01\x00".to_vec();
        out.extend_from_slice(&(h.len() as u16).to_le_bytes());
        out.extend_from_slice(h.as_bytes());
        out.extend_from_slice(data);
        out
    }

    #[test]
    fn one_dimensional_array_is_rejected() {
        let bytes = handmade("<f8", false, "(2,)", &[0; 16]);
        let err = parse_npy_f64(&bytes, Path::new("v.npy"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("v.npy: shape: expected a 2-D array"), "{err}");
    }

    #[test]
    fn fortran_and_big_endian_files_from_numpy_are_read() {
        // numpy: np.asfortranarray(np.array([[1., 2.], [3., 4.]]).astype('>f8'))
        let mut data = Vec::new();
        for v in [1.0f64, 3.0, 2.0, 4.0] {
            data.extend_from_slice(&v.to_be_bytes());
        }
        let bytes = handmade(">f8", true, "(2, 2)", &data);
        let m = parse_npy_f64(&bytes, Path::new("f.npy")).unwrap();
        assert_eq!(m, DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 3.0, 4.0]));
    }

    proptest::proptest! {
        /// Any header text or payload after a valid magic parses or errors, never panics.
        #[test]
        fn arbitrary_headers_never_panic(
            header in ".{0,80}",
            payload in proptest::collection::vec(proptest::prelude::any::<u8>(), 0..64),
            version in 0u8..4,
        ) {
            let mut bytes = b"\x93NUMPY".to_vec();
            bytes.extend_from_slice(&[version, 0]);
            let len = header.len() as u16;
            if version >= 2 {
                bytes.extend_from_slice(&u32::from(len).to_le_bytes());
            } else {
                bytes.extend_from_slice(&len.to_le_bytes());
            }
            bytes.extend_from_slice(header.as_bytes());
            bytes.extend_from_slice(&payload);
            let _ = parse_npy_f64(&bytes, Path::new("p.npy"));
            let _ = parse_npy_u8(&bytes, Path::new("p.npy"));
        }

        /// Plausible headers with random shapes and dtypes never panic either.
        #[test]
        fn random_shapes_and_dtypes_never_panic(
            descr in proptest::sample::select(vec!["<f8", ">f8", "|u1", "<i4", "|O", "<U3", "<f4", "V8"]),
            fortran in proptest::prelude::any::<bool>(),
            shape in proptest::collection::vec(0u64..u64::MAX, 0..4),
            data in proptest::collection::vec(proptest::prelude::any::<u8>(), 0..80),
        ) {
            let dims: Vec<String> = shape.iter().map(|d| (d % 1000).to_string()).collect();
            let tuple = format!("({}{})", dims.join(", "), if dims.len() == 1 { "," } else { "" });
            let bytes = handmade(descr, fortran, &tuple, &data);
            let _ = parse_npy_f64(&bytes, Path::new("p.npy"));
            let _ = parse_npy_u8(&bytes, Path::new("p.npy"));
        }
    }

    #[test]
    fn overflowing_shape_is_an_error_not_a_panic() {
        let bytes = handmade("<f8", false, "(18446744073709551615, 3)", &[]);
        let err = parse_npy_f64(&bytes, Path::new("o.npy"))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("overflow") || err.contains("too large"),
            "{err}"
        );
    }
}
