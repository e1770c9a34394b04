//! Reading the point files `ir points` writes: CSV (one point per line, comma-separated)
//! and `.npy` (float64, shape `(N, D)`), recognised by content rather than by name so
//! standard input works too.
//!
//! Errors name the line (CSV) or the point and coordinate (`.npy`) they are about.

use sampling::discrepancy::{DiscrepancyError, PointSet};
use std::fmt;

/// What can be wrong with a point file.
#[derive(Debug, Clone, PartialEq)]
pub enum PointFileError {
    /// No point in the file.
    Empty,
    /// A field that is not a number.
    Parse {
        /// 1-based line number.
        line: usize,
        /// 1-based field number.
        column: usize,
        /// The field's text.
        text: String,
    },
    /// A line with a different number of fields than the first point's.
    Ragged {
        /// 1-based line number.
        line: usize,
        /// Fields of the first point.
        expected: usize,
        /// Fields on this line.
        found: usize,
    },
    /// A NaN coordinate.
    NaN {
        /// 1-based line number (CSV) or 1-based point number (`.npy`).
        line: usize,
        /// 1-based field number.
        column: usize,
    },
    /// A coordinate outside `[0, 1]`.
    NotInUnitCube {
        /// 1-based line number (CSV) or 1-based point number (`.npy`).
        line: usize,
        /// 1-based field number.
        column: usize,
        /// The value.
        value: f64,
    },
    /// A malformed or unsupported `.npy` file.
    Npy(String),
}

impl fmt::Display for PointFileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PointFileError::Empty => write!(f, "the file holds no point"),
            PointFileError::Parse { line, column, text } => {
                write!(f, "line {line}, field {column}: '{text}' is not a number")
            }
            PointFileError::Ragged {
                line,
                expected,
                found,
            } => write!(
                f,
                "line {line} has {found} fields, but the points before have {expected} (ragged rows)"
            ),
            PointFileError::NaN { line, column } => write!(f, "line {line}, field {column}: NaN"),
            PointFileError::NotInUnitCube {
                line,
                column,
                value,
            } => {
                write!(
                    f,
                    "line {line}, field {column}: {} is outside the unit cube [0, 1]",
                    sampling::float::Shown(*value)
                )
            }
            PointFileError::Npy(msg) => write!(f, "bad .npy file: {msg}"),
        }
    }
}

impl std::error::Error for PointFileError {}

/// Maps a [`DiscrepancyError`] about point `p` to one about its line, `line_of(p)`.
fn at_line(e: DiscrepancyError, line_of: impl Fn(usize) -> usize) -> PointFileError {
    match e {
        DiscrepancyError::NaN { point, dim } => PointFileError::NaN {
            line: line_of(point),
            column: dim + 1,
        },
        DiscrepancyError::NotInUnitCube { point, dim, value } => PointFileError::NotInUnitCube {
            line: line_of(point),
            column: dim + 1,
            value,
        },
        DiscrepancyError::EmptySet | DiscrepancyError::ZeroDimensions => PointFileError::Empty,
        other => PointFileError::Npy(other.to_string()),
    }
}

const NPY_MAGIC: &[u8] = b"\x93NUMPY";

/// Reads a point file from its bytes: `.npy` if it starts with the NumPy magic, else CSV.
pub fn parse(bytes: &[u8]) -> Result<PointSet<'static>, PointFileError> {
    if bytes.starts_with(NPY_MAGIC) {
        parse_npy(bytes)
    } else {
        let text = std::str::from_utf8(bytes).map_err(|e| {
            PointFileError::Npy(format!(
                "neither .npy nor UTF-8 text (byte {})",
                e.valid_up_to()
            ))
        })?;
        parse_csv(text)
    }
}

/// CSV: one point per line, fields separated by commas (spaces around them allowed).
/// Blank lines and lines starting with `#` are skipped; so is a first line none of whose
/// fields is a number (a header such as `x0,x1`). A leading UTF-8 byte order mark (which
/// Excel and Windows editors write) is skipped.
pub fn parse_csv(text: &str) -> Result<PointSet<'static>, PointFileError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut data = Vec::new();
    let mut dims = None;
    // line number of each point, to name the line in errors found after parsing
    let mut lines = Vec::new();
    let mut first_content = true;
    for (k, raw) in text.lines().enumerate() {
        let line = k + 1;
        let s = raw.trim();
        if s.is_empty() || s.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = s.split(',').map(str::trim).collect();
        if std::mem::take(&mut first_content) && fields.iter().all(|f| f.parse::<f64>().is_err()) {
            continue; // a header line
        }
        match dims {
            None => dims = Some(fields.len()),
            Some(d) if d != fields.len() => {
                return Err(PointFileError::Ragged {
                    line,
                    expected: d,
                    found: fields.len(),
                });
            }
            Some(_) => {}
        }
        for (c, f) in fields.iter().enumerate() {
            let v: f64 = f.parse().map_err(|_| PointFileError::Parse {
                line,
                column: c + 1,
                text: (*f).to_string(),
            })?;
            data.push(v);
        }
        lines.push(line);
    }
    let Some(d) = dims else {
        return Err(PointFileError::Empty);
    };
    PointSet::from_vec(data, d).map_err(|e| at_line(e, |p| lines[p]))
}

/// NPY versions 1–3, little-endian float64, C or Fortran order, shape `(N, D)` or `(N,)`.
pub fn parse_npy(bytes: &[u8]) -> Result<PointSet<'static>, PointFileError> {
    let bad = |m: &str| PointFileError::Npy(m.to_string());
    if bytes.len() < 10 || !bytes.starts_with(NPY_MAGIC) {
        return Err(bad("too short for a header"));
    }
    let (header_len, start) = match bytes[6] {
        1 => (u16::from_le_bytes([bytes[8], bytes[9]]) as usize, 10usize),
        2 | 3 if bytes.len() >= 12 => (
            u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize,
            12,
        ),
        v => return Err(PointFileError::Npy(format!("unsupported version {v}"))),
    };
    let end = start
        .checked_add(header_len)
        .filter(|&e| e <= bytes.len())
        .ok_or_else(|| bad("truncated header"))?;
    let header = std::str::from_utf8(&bytes[start..end]).map_err(|_| bad("header is not text"))?;
    let descr = dict_value(header, "descr").ok_or_else(|| bad("no 'descr' in the header"))?;
    let descr = descr.trim_matches(|c| c == '\'' || c == '"');
    if descr != "<f8" && descr != "f8" {
        return Err(PointFileError::Npy(format!(
            "dtype '{descr}' is not little-endian float64 ('<f8')"
        )));
    }
    let fortran = match dict_value(header, "fortran_order") {
        Some("True") => true,
        Some("False") | None => false,
        Some(v) => return Err(PointFileError::Npy(format!("fortran_order {v}"))),
    };
    let shape = dict_value(header, "shape").ok_or_else(|| bad("no 'shape' in the header"))?;
    let dims: Vec<usize> = shape
        .trim_matches(|c| c == '(' || c == ')')
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| {
            s.parse::<usize>()
                .map_err(|_| PointFileError::Npy(format!("shape {shape}")))
        })
        .collect::<Result<_, _>>()?;
    let (n, d) = match dims.as_slice() {
        [n] => (*n, 1),
        [n, d] => (*n, *d),
        _ => return Err(PointFileError::Npy(format!("shape {shape} is not (N, D)"))),
    };
    if n == 0 || d == 0 {
        return Err(PointFileError::Empty);
    }
    let count = n
        .checked_mul(d)
        .filter(|c| c.checked_mul(8).is_some())
        .ok_or_else(|| bad("shape too large"))?;
    let body = &bytes[end..];
    if body.len() != count * 8 {
        return Err(PointFileError::Npy(format!(
            "shape ({n}, {d}) needs {} data bytes, the file has {}",
            count * 8,
            body.len()
        )));
    }
    let raw: Vec<f64> = body
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]))
        .collect();
    let data = if fortran {
        let mut t = vec![0.0; count];
        for i in 0..n {
            for k in 0..d {
                t[i * d + k] = raw[k * n + i];
            }
        }
        t
    } else {
        raw
    };
    PointSet::from_vec(data, d).map_err(|e| at_line(e, |p| p + 1))
}

/// The text of `'key': value` in a NumPy header dict (value up to the next top-level comma).
fn dict_value<'h>(header: &'h str, key: &str) -> Option<&'h str> {
    let at = header
        .find(&format!("'{key}'"))
        .or_else(|| header.find(&format!("\"{key}\"")))?;
    let rest = header[at + key.len() + 2..]
        .trim_start()
        .strip_prefix(':')?
        .trim_start();
    let mut depth = 0;
    for (i, ch) in rest.char_indices() {
        match ch {
            '(' => depth += 1,
            ')' => {
                depth -= 1;
                if depth == 0 {
                    return Some(&rest[..=i]);
                }
            }
            ',' | '}' if depth == 0 => return Some(rest[..i].trim()),
            _ => {}
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn npy(shape: &str, fortran: bool, values: &[f64]) -> Vec<u8> {
        let dict = format!(
            "{{'descr': '<f8', 'fortran_order': {}, 'shape': {shape}, }}",
            if fortran { "True" } else { "False" }
        );
        let mut header = dict.into_bytes();
        while (10 + header.len() + 1) % 64 != 0 {
            header.push(b' ');
        }
        header.push(b'\n');
        let mut out = b"\x93NUMPY\x01\x00".to_vec();
        out.extend((header.len() as u16).to_le_bytes());
        out.extend(header);
        for v in values {
            out.extend(v.to_le_bytes());
        }
        out
    }

    #[test]
    fn csv_round_trips_shortest_floats() {
        let p = parse(b"0.1,0.25\n# comment\n\n0.3333333333333333,1\n").unwrap();
        assert_eq!(p.dims(), 2);
        assert_eq!(p.as_slice(), &[0.1, 0.25, 1.0 / 3.0, 1.0]);
        let h = parse(b"x0, x1\n0.5, 0.5\n").unwrap();
        assert_eq!(h.as_slice(), &[0.5, 0.5]);
        let bom = parse(b"\xef\xbb\xbf0.1,0.25\r\n0.5,0.5\r\n").unwrap();
        assert_eq!(bom.as_slice(), &[0.1, 0.25, 0.5, 0.5]);
        let bom_header = parse(b"\xef\xbb\xbfx0,x1\n0.5,0.5\n").unwrap();
        assert_eq!(bom_header.as_slice(), &[0.5, 0.5]);
    }

    #[test]
    fn csv_errors_name_the_line() {
        assert_eq!(
            parse(b"0.1,0.2\n0.3\n").unwrap_err(),
            PointFileError::Ragged {
                line: 2,
                expected: 2,
                found: 1
            }
        );
        assert_eq!(
            parse(b"0.1,0.2\n\n0.3,abc\n").unwrap_err(),
            PointFileError::Parse {
                line: 3,
                column: 2,
                text: "abc".into()
            }
        );
        assert_eq!(
            parse(b"0.1\n# c\nNaN\n").unwrap_err(),
            PointFileError::NaN { line: 3, column: 1 }
        );
        assert_eq!(
            parse(b"0.1,0.2\n0.3,1.5\n").unwrap_err(),
            PointFileError::NotInUnitCube {
                line: 2,
                column: 2,
                value: 1.5
            }
        );
        assert_eq!(parse(b"\n# nothing\n").unwrap_err(), PointFileError::Empty);
        assert!(parse(b"0.1,0.2\n0.3,0.4\n").is_ok());
    }

    #[test]
    fn npy_c_and_fortran_order() {
        let c = parse(&npy("(2, 3)", false, &[0.1, 0.2, 0.3, 0.4, 0.5, 0.6])).unwrap();
        assert_eq!((c.len(), c.dims()), (2, 3));
        assert_eq!(c.point(1), &[0.4, 0.5, 0.6]);
        let f = parse(&npy("(2, 3)", true, &[0.1, 0.4, 0.2, 0.5, 0.3, 0.6])).unwrap();
        assert_eq!(f.as_slice(), c.as_slice());
        let one = parse(&npy("(3,)", false, &[0.1, 0.2, 0.3])).unwrap();
        assert_eq!(one.dims(), 1);
    }

    #[test]
    fn npy_errors() {
        assert!(matches!(
            parse(&npy("(2, 2)", false, &[0.1, 0.2, 0.3])),
            Err(PointFileError::Npy(_))
        ));
        assert_eq!(
            parse(&npy("(2, 2)", false, &[0.1, 0.2, 0.3, -0.5])).unwrap_err(),
            PointFileError::NotInUnitCube {
                line: 2,
                column: 2,
                value: -0.5
            }
        );
        assert_eq!(
            parse(&npy("(0, 2)", false, &[])).unwrap_err(),
            PointFileError::Empty
        );
        let mut bad = npy("(1, 1)", false, &[0.5]);
        let at = bad.windows(3).position(|w| w == b"<f8").unwrap();
        bad[at + 1] = b'i';
        assert!(matches!(parse(&bad), Err(PointFileError::Npy(m)) if m.contains("float64")));
    }
}
