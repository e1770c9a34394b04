//! 1,024 Owen-scrambled Sobol points in 4 dimensions, written as a NumPy `.npy` file
//! (`numpy.load` reads it): `cargo run --release -p qmc-sampling --example points -- pts.npy`.
use sampling::{Sequence, Sobol, SobolScramble};
use std::io::Write;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "points.npy".into());
    let (n, d) = (1024, 4);
    let sobol = Sobol::scrambled(d, SobolScramble::Owen { seed: 7 })?;
    let mut values = vec![0.0f64; n * d];
    sobol.fill(0, &mut values); // row-major: point i is values[i*d..(i+1)*d]

    // NPY format 1.0: magic, version, a little-endian header length, a Python dict literal
    // padded with spaces to a multiple of 64 bytes, then the raw little-endian f64 data.
    let mut header = format!("{{'descr': '<f8', 'fortran_order': False, 'shape': ({n}, {d}), }}");
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut out = std::io::BufWriter::new(std::fs::File::create(&path)?);
    out.write_all(b"\x93NUMPY\x01\x00")?;
    out.write_all(&u16::try_from(header.len())?.to_le_bytes())?;
    out.write_all(header.as_bytes())?;
    for v in &values {
        out.write_all(&v.to_le_bytes())?;
    }
    out.flush()?;
    println!("wrote {n} points in {d} dimensions to {path}");
    Ok(())
}
