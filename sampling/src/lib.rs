//! # sampling — quasi-Monte Carlo points, exact and fast, at any index
//!
//! Low-discrepancy sequences (van der Corput, Halton, Sobol, Hammersley), their
//! randomisations (digit permutations, Owen scrambling, random linear scrambling,
//! digital shifts), randomised-QMC estimates, warps to the shapes a renderer needs,
//! and discrepancy measures.
//!
//! Every sequence implements one trait, [`Sequence`]: random access by `u64` index
//! (index 0 first; the unscrambled point 0 is the origin) and fast block generation.
//! Randomisers are policies on one kernel rather than copies of each sequence.
//!
//! ```
//! use sampling::{Sequence, Sobol, Halton};
//! let sobol = Sobol::new(3).unwrap();
//! assert_eq!(sobol.sample(1, 0), 0.5);
//! let halton = Halton::new(2).unwrap();
//! assert_eq!(halton.sample(2, 1), 2.0 / 3.0);
//! ```
#![warn(missing_docs)]
#![cfg_attr(not(test), warn(clippy::unwrap_used, clippy::expect_used))]

pub mod cubature;
pub mod discrepancy;
mod error;
pub mod float;
pub mod halton;
pub mod lattice;
pub mod normal;
pub mod scramble;
pub mod sequence;
pub mod sobol;
pub mod warp;

pub use cubature::rqmc::{RqmcEstimate, rqmc_estimate};
pub use error::{Error, Result};
pub use halton::hammersley::{Hammersley, JitteredHammersley};
pub use halton::radical_inverse::{VanDerCorput, radical_inverse, radical_inverse_f32};
pub use halton::{Halton, Randomizer};
pub use lattice::{Lattice, LatticeOrder};
pub use sequence::kind::{SequenceKind, SequenceOptions, build_sequence};
pub use sequence::random::Random;
pub use sequence::skip::Skip;
pub use sequence::{SampleIter, Sequence};
pub use sobol::interlaced::{InterlacedScramble, InterlacedSobol};
pub use sobol::{Sobol, SobolIter, SobolScramble};
