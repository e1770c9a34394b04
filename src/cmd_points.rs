//! `ir points`: the points of any sequence of the `sampling` crate, as CSV or `.npy`.

use anyhow::{Context, Result, bail};
use clap::ValueEnum;
use sampling::lattice::{GeneratingVector, LatticeOrder};
use sampling::{
    InterlacedScramble, InterlacedSobol, Lattice, Sequence, SequenceKind, SequenceOptions, Skip,
    build_sequence,
};
use std::io::Write;
use std::path::PathBuf;

/// Output format of `ir points`.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum Format {
    /// One point per line, comma-separated, shortest round-trip decimal.
    Csv,
    /// NumPy float64 array of shape (N, D).
    Npy,
}

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Sequence name (vdc, halton, halton-leaped, faure-halton, scrambled-halton, owen-halton,
    /// sobol, shift-sobol, lms-sobol, owen-sobol, hammersley, jittered-hammersley, random,
    /// lattice, shifted-lattice, interlaced-sobol, shift-interlaced-sobol, lms-interlaced-sobol).
    #[arg(long, short = 's')]
    pub sequence: String,
    /// Dimensions of each point.
    #[arg(long, short = 'd', default_value_t = 2)]
    pub dims: usize,
    /// Number of points.
    #[arg(long, short = 'n')]
    pub count: u64,
    /// Seed of randomised sequences.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Points to skip at the start.
    #[arg(long, default_value_t = 0)]
    pub skip: u64,
    /// Order of the lattice sequences: extensible radical-inverse order, Gray-code order, or
    /// the fixed-N natural order frac(i z / N) with N = skip + count.
    #[arg(long, value_enum)]
    pub lattice_order: Option<LatticeOrderArg>,
    /// Generating vector of the lattice sequences: one positive integer per line, `#`
    /// comments, and a `# max_points = N` line (as `ir lattice cbc` writes) or
    /// `--vector-points N`. Default: the built-in Kuo–Nuyens vector (2^20 points).
    #[arg(long, value_name = "FILE")]
    pub generating_vector: Option<PathBuf>,
    /// The point count a --generating-vector file is built for (when it does not say).
    #[arg(long, value_name = "N")]
    pub vector_points: Option<u64>,
    /// Interlacing factor of the interlaced-sobol sequences (default 2).
    #[arg(long)]
    pub alpha: Option<u32>,
    /// Output format (default: from the file extension, else csv).
    #[arg(long, value_enum)]
    pub format: Option<Format>,
    /// Output file (default, or `-`: standard output). A regular file is written to a
    /// temporary file and renamed when complete, and refused up front when its estimated size
    /// exceeds the free disk space (or `IR_OUTPUT_LIMIT` bytes); a device or FIFO is written
    /// straight through; a symbolic link's target is written.
    #[arg(long, short = 'o')]
    pub output: Option<PathBuf>,
}

/// The `--lattice-order` values.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum LatticeOrderArg {
    /// Point i is frac(φ₂(i) z): every 2^m prefix is a full lattice.
    RadicalInverse,
    /// Gray-code order of the same points.
    Gray,
    /// frac(i z / N) for N = skip + count.
    Natural,
}

/// Coordinates generated per block: bounded memory whatever the count and dimension.
const BLOCK_COORDS: usize = 1 << 16;

/// Most bytes read from a `--generating-vector` file: a vector for every dimension of the
/// Kuo–Nuyens table with 20-digit components is under 0.5 MiB, so 16 MiB is generous, and
/// `/dev/zero` or an endless pipe is refused after that instead of a gibibyte.
const MAX_VECTOR_BYTES: u64 = 16 << 20;

pub fn run(args: Args) -> Result<()> {
    let kind: SequenceKind = args.sequence.parse()?;
    if args.count == 0 {
        bail!("--count must be at least 1");
    }
    let options = SequenceOptions {
        seed: args.seed,
        skip: args.skip,
        count: Some(args.count),
    };
    // The output is resolved (and its directory checked) before any point is made.
    let target = args
        .output
        .as_deref()
        .map(crate::output::target)
        .transpose()?;
    let seq = build(kind, &args, &options)?;
    // The extension in any case, as `render` reads `.EXR`.
    let format = args.format.unwrap_or_else(|| match &args.output {
        Some(p) if p.extension().is_some_and(|e| e.eq_ignore_ascii_case("npy")) => Format::Npy,
        _ => Format::Csv,
    });
    if let Some(len) = sampling::Sequence::len(&seq)
        && args.count > len
    {
        bail!(
            "the {kind} set has {len} points; --count {} asks for more",
            args.count
        );
    }
    let (n, d) = (args.count, args.dims);
    match (&target, &args.output) {
        (Some(_), Some(path)) => {
            crate::limits::check_output_size(output_bytes(n, d, format), path)?;
        }
        _ => crate::output::check_stdout()?,
    }
    let write = |w: &mut dyn Write| -> Result<()> {
        if format == Format::Npy {
            write_npy_header(w, n, d)?;
        }
        let block = (BLOCK_COORDS / d).max(1);
        let mut buf = vec![0.0f64; block * d];
        let mut line = String::new();
        let mut start = 0u64;
        while start < n {
            let rows = ((n - start).min(block as u64)) as usize;
            seq.fill(start, &mut buf[..rows * d]);
            match format {
                Format::Csv => {
                    for row in buf[..rows * d].chunks_exact(d) {
                        line.clear();
                        for (j, x) in row.iter().enumerate() {
                            if j > 0 {
                                line.push(',');
                            }
                            // Display prints the shortest text that parses back to the same f64.
                            use std::fmt::Write as _;
                            write!(line, "{x}").context("format")?;
                        }
                        line.push('\n');
                        w.write_all(line.as_bytes())?;
                    }
                }
                Format::Npy => {
                    for x in &buf[..rows * d] {
                        w.write_all(&x.to_le_bytes())?;
                    }
                }
            }
            start += rows as u64;
        }
        Ok(())
    };
    match &args.output {
        Some(path) => crate::output::write_atomic(path, write),
        None => crate::output::write_stdout(write),
    }
}

/// Bytes a CSV coordinate takes on average: the shortest round-trip text of an `f64` in
/// `[0, 1)` (about 17 significant digits after `0.`) and its separator.
const CSV_BYTES_PER_VALUE: u64 = 20;

/// The estimated size of `n` points of `d` coordinates in `format`, saturating.
fn output_bytes(n: u64, d: usize, format: Format) -> u64 {
    let per = match format {
        Format::Csv => CSV_BYTES_PER_VALUE,
        Format::Npy => 8,
    };
    n.saturating_mul(d as u64).saturating_mul(per)
}

/// The sequence the arguments ask for: lattice and interlaced kinds with their own options,
/// the rest through [`build_sequence`].
fn build(kind: SequenceKind, args: &Args, options: &SequenceOptions) -> Result<Box<dyn Sequence>> {
    let lattice = matches!(kind, SequenceKind::Lattice | SequenceKind::ShiftedLattice);
    let interlaced = matches!(
        kind,
        SequenceKind::InterlacedSobol
            | SequenceKind::ShiftInterlacedSobol
            | SequenceKind::LmsInterlacedSobol
    );
    if !lattice
        && (args.lattice_order.is_some()
            || args.generating_vector.is_some()
            || args.vector_points.is_some())
    {
        bail!(
            "--lattice-order, --generating-vector and --vector-points apply to the lattice sequences only"
        );
    }
    if !interlaced && args.alpha.is_some() {
        bail!("--alpha applies to the interlaced-sobol sequences only");
    }
    if interlaced {
        let alpha = args.alpha.unwrap_or(2);
        let scramble = match kind {
            SequenceKind::ShiftInterlacedSobol => InterlacedScramble::Shift { seed: args.seed },
            SequenceKind::LmsInterlacedSobol => InterlacedScramble::Lms { seed: args.seed },
            _ => InterlacedScramble::None,
        };
        let net = InterlacedSobol::scrambled(args.dims, alpha, scramble)?;
        return Ok(skip(Box::new(net), args.skip)?);
    }
    if !lattice {
        return Ok(build_sequence(kind, args.dims, options)?);
    }
    let vector = match &args.generating_vector {
        None => GeneratingVector::kuo(),
        Some(path) => {
            let text = crate::limits::read_text_input_capped(path, MAX_VECTOR_BYTES)?;
            GeneratingVector::parse(&text, args.vector_points)
                .with_context(|| format!("generating vector {}", path.display()))?
        }
    };
    let total = args
        .skip
        .checked_add(args.count)
        .context("--skip + --count is past 2^64")?;
    let order = match args
        .lattice_order
        .unwrap_or(LatticeOrderArg::RadicalInverse)
    {
        LatticeOrderArg::RadicalInverse => LatticeOrder::RadicalInverse,
        LatticeOrderArg::Gray => LatticeOrder::Gray,
        LatticeOrderArg::Natural => LatticeOrder::Natural { points: total },
    };
    let mut l = Lattice::from_vector(&vector, args.dims, order)?;
    l.check_points(0, total)?;
    if kind == SequenceKind::ShiftedLattice {
        l = l.shifted(args.seed);
    }
    Ok(skip(Box::new(l), args.skip)?)
}

fn skip(seq: Box<dyn Sequence>, n: u64) -> sampling::Result<Box<dyn Sequence>> {
    if n == 0 {
        Ok(seq)
    } else {
        Ok(Box::new(Skip::new(seq, n)?))
    }
}

/// NPY format 1.0: magic, version, little-endian header length, a Python dict literal
/// padded with spaces so the data starts at a multiple of 64 bytes.
fn write_npy_header(w: &mut dyn Write, n: u64, d: usize) -> Result<()> {
    let dict = format!("{{'descr': '<f8', 'fortran_order': False, 'shape': ({n}, {d}), }}");
    let unpadded = 10 + dict.len() + 1;
    let total = unpadded.div_ceil(64) * 64;
    let mut header = dict.into_bytes();
    header.resize(total - 10 - 1, b' ');
    header.push(b'\n');
    w.write_all(b"\x93NUMPY\x01\x00")?;
    w.write_all(&(header.len() as u16).to_le_bytes())?;
    w.write_all(&header)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

        /// Counts near 2^64 and any dimension: the size estimate saturates, never wraps to a
        /// small number that would pass the free-space check.
        #[test]
        fn output_sizes_saturate_instead_of_wrapping(
            n in prop_oneof![any::<u64>(), (u64::MAX - 1000)..=u64::MAX, Just(1u64 << 63)],
            d in 1usize..=21_201,
            npy in any::<bool>(),
        ) {
            let format = if npy { Format::Npy } else { Format::Csv };
            let per = if npy { 8u128 } else { CSV_BYTES_PER_VALUE as u128 };
            let exact = n as u128 * d as u128 * per;
            let got = output_bytes(n, d, format);
            prop_assert_eq!(got as u128, exact.min(u64::MAX as u128));
        }
    }
}
