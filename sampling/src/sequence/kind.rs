//! Choosing a sequence by name, as the CLI and the renderer do.

use crate::{
    Error, Halton, Hammersley, InterlacedScramble, InterlacedSobol, JitteredHammersley, Lattice,
    Random, Randomizer, Result, Sequence, Skip, Sobol, SobolScramble, VanDerCorput,
};
use std::fmt;
use std::str::FromStr;

/// Every sequence of the crate, by the name the CLI uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SequenceKind {
    /// van der Corput in base 2 in every dimension (1-D; `dims` must be 1).
    Vdc,
    /// Plain Halton.
    Halton,
    /// Leaped Halton ([`Halton::default_leap`]).
    HaltonLeaped,
    /// Halton with Faure's deterministic permutations.
    FaureHalton,
    /// Halton with seeded random digit permutations.
    ScrambledHalton,
    /// Halton with seeded Owen scrambling.
    OwenHalton,
    /// Sobol (Joe–Kuo).
    Sobol,
    /// Sobol with a random digital shift.
    ShiftSobol,
    /// Sobol with random linear scrambling and a digital shift.
    LmsSobol,
    /// Sobol with hash-based Owen scrambling.
    OwenSobol,
    /// The Hammersley set (needs a point count).
    Hammersley,
    /// The 2-D jittered Hammersley set (needs a point count).
    JitteredHammersley,
    /// Independent uniform random points.
    Random,
    /// The Kuo–Nuyens rank-1 lattice, radical-inverse order, unshifted.
    Lattice,
    /// The same lattice with a seeded random shift modulo one.
    ShiftedLattice,
    /// Interlaced Sobol of order 2 (Dick's higher-order net).
    InterlacedSobol,
    /// Interlaced Sobol of order 2 with a random digital shift.
    ShiftInterlacedSobol,
    /// Interlaced Sobol of order 2 with linear scrambling and a digital shift.
    LmsInterlacedSobol,
}

impl SequenceKind {
    /// All kinds, in the order of [`SequenceKind::NAMES`].
    pub const ALL: [SequenceKind; 18] = [
        SequenceKind::Vdc,
        SequenceKind::Halton,
        SequenceKind::HaltonLeaped,
        SequenceKind::FaureHalton,
        SequenceKind::ScrambledHalton,
        SequenceKind::OwenHalton,
        SequenceKind::Sobol,
        SequenceKind::ShiftSobol,
        SequenceKind::LmsSobol,
        SequenceKind::OwenSobol,
        SequenceKind::Hammersley,
        SequenceKind::JitteredHammersley,
        SequenceKind::Random,
        SequenceKind::Lattice,
        SequenceKind::ShiftedLattice,
        SequenceKind::InterlacedSobol,
        SequenceKind::ShiftInterlacedSobol,
        SequenceKind::LmsInterlacedSobol,
    ];

    /// The CLI names.
    pub const NAMES: [&'static str; 18] = [
        "vdc",
        "halton",
        "halton-leaped",
        "faure-halton",
        "scrambled-halton",
        "owen-halton",
        "sobol",
        "shift-sobol",
        "lms-sobol",
        "owen-sobol",
        "hammersley",
        "jittered-hammersley",
        "random",
        "lattice",
        "shifted-lattice",
        "interlaced-sobol",
        "shift-interlaced-sobol",
        "lms-interlaced-sobol",
    ];

    /// The CLI name.
    pub fn name(self) -> &'static str {
        let i = Self::ALL.iter().position(|&k| k == self).unwrap_or(0);
        Self::NAMES[i]
    }

    /// Whether different seeds give different points.
    pub fn is_randomized(self) -> bool {
        matches!(
            self,
            SequenceKind::ScrambledHalton
                | SequenceKind::OwenHalton
                | SequenceKind::ShiftSobol
                | SequenceKind::LmsSobol
                | SequenceKind::OwenSobol
                | SequenceKind::JitteredHammersley
                | SequenceKind::Random
                | SequenceKind::ShiftedLattice
                | SequenceKind::ShiftInterlacedSobol
                | SequenceKind::LmsInterlacedSobol
        )
    }

    /// Whether the kind is a finite point set that needs [`SequenceOptions::count`].
    pub fn needs_count(self) -> bool {
        matches!(
            self,
            SequenceKind::Hammersley | SequenceKind::JitteredHammersley
        )
    }
}

impl fmt::Display for SequenceKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for SequenceKind {
    type Err = Error;
    /// ```
    /// use sampling::SequenceKind;
    /// assert_eq!("owen-sobol".parse::<SequenceKind>().unwrap(), SequenceKind::OwenSobol);
    /// assert!("sobolev".parse::<SequenceKind>().is_err());
    /// ```
    fn from_str(s: &str) -> Result<Self> {
        Self::NAMES
            .iter()
            .position(|&n| n == s)
            .map(|i| Self::ALL[i])
            .ok_or_else(|| Error::UnknownSequence(s.to_string()))
    }
}

/// Options of [`build_sequence`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SequenceOptions {
    /// Seed of randomised kinds (ignored by deterministic ones).
    pub seed: u64,
    /// Points to drop from the start.
    pub skip: u64,
    /// Number of points of finite sets (Hammersley kinds).
    pub count: Option<u64>,
}

/// Builds the sequence `kind` in `dims` dimensions.
///
/// ```
/// use sampling::{build_sequence, SequenceKind, SequenceOptions, Sequence};
/// let s = build_sequence(SequenceKind::Halton, 2, &SequenceOptions::default()).unwrap();
/// assert_eq!(s.sample(1, 0), 0.5);
/// let opts = SequenceOptions { count: Some(16), ..Default::default() };
/// assert_eq!(build_sequence(SequenceKind::Hammersley, 2, &opts).unwrap().len(), Some(16));
/// assert!(build_sequence(SequenceKind::Hammersley, 2, &SequenceOptions::default()).is_err());
/// ```
pub fn build_sequence(
    kind: SequenceKind,
    dims: usize,
    options: &SequenceOptions,
) -> Result<Box<dyn Sequence>> {
    if dims == 0 {
        return Err(Error::ZeroDimensions);
    }
    let seed = options.seed;
    let count = || {
        options
            .count
            .ok_or_else(|| Error::InvalidParameter(format!("the {kind} set needs a point count")))
    };
    let seq: Box<dyn Sequence> = match kind {
        SequenceKind::Vdc => {
            if dims != 1 {
                return Err(Error::TooManyDimensions {
                    what: "van der Corput",
                    requested: dims,
                    max: 1,
                });
            }
            Box::new(VanDerCorput::new(2)?)
        }
        SequenceKind::Halton => Box::new(Halton::new(dims)?),
        SequenceKind::HaltonLeaped => Box::new(Halton::leaped(dims, Halton::default_leap(dims))?),
        SequenceKind::FaureHalton => Box::new(Halton::scrambled(dims, Randomizer::Faure)?),
        SequenceKind::ScrambledHalton => {
            Box::new(Halton::scrambled(dims, Randomizer::Permutation { seed })?)
        }
        SequenceKind::OwenHalton => Box::new(Halton::scrambled(dims, Randomizer::Owen { seed })?),
        SequenceKind::Sobol => Box::new(Sobol::new(dims)?),
        SequenceKind::ShiftSobol => {
            Box::new(Sobol::scrambled(dims, SobolScramble::Shift { seed })?)
        }
        SequenceKind::LmsSobol => Box::new(Sobol::scrambled(dims, SobolScramble::Lms { seed })?),
        SequenceKind::OwenSobol => Box::new(Sobol::scrambled(dims, SobolScramble::Owen { seed })?),
        SequenceKind::Hammersley => {
            let n = count()?;
            Box::new(Hammersley::new(dims, n)?)
        }
        SequenceKind::JitteredHammersley => {
            if dims != 2 {
                return Err(Error::InvalidParameter(format!(
                    "the jittered Hammersley set is 2-D (asked for {dims} dimensions)"
                )));
            }
            Box::new(JitteredHammersley::new(count()?, seed)?)
        }
        SequenceKind::Random => Box::new(Random::new(dims, seed)?),
        SequenceKind::Lattice => Box::new(Lattice::new(dims)?),
        SequenceKind::ShiftedLattice => Box::new(Lattice::new(dims)?.shifted(seed)),
        SequenceKind::InterlacedSobol => Box::new(InterlacedSobol::new(dims, 2)?),
        SequenceKind::ShiftInterlacedSobol => Box::new(InterlacedSobol::scrambled(
            dims,
            2,
            InterlacedScramble::Shift { seed },
        )?),
        SequenceKind::LmsInterlacedSobol => Box::new(InterlacedSobol::scrambled(
            dims,
            2,
            InterlacedScramble::Lms { seed },
        )?),
    };
    if options.skip == 0 {
        Ok(seq)
    } else {
        Ok(Box::new(Skip::new(seq, options.skip)?))
    }
}
