//! The integration tests of `sampling`, linked into one binary (one module per concern).

mod blocks;
mod common;
mod cubature;
mod cubature_lattice;
mod discrepancy;
mod huge_values;
mod interlaced;
mod kernels;
mod lattice;
mod properties;
mod sequences;
mod warps;
