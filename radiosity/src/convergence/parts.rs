//! Splitting a study's work into disjoint parts, for batch schedulers (Slurm arrays,
//! Kubernetes indexed jobs, `xargs -P`).
//!
//! Every study is a list of independent *work units* in a fixed order (study 1: case ×
//! sequence × repetition, every `N` of a unit coming from one prefix sum; study 2: edge ×
//! sampler; study 3: sequence × `N`, with its repetitions and their mean image; study 4: one
//! render). Part `K` of `N` runs the units `i` with `i mod N = K − 1`: strided rather than
//! contiguous, so that the expensive units at the end of a list (the largest `N`) spread over
//! all parts. A unit's seeds come from its indices alone, never from the part that runs it, so
//! the rows of all parts, put back in unit order, are the rows of the whole run.
//! The parts are [`crate::shard::Shard`]s.

/// The rows of one work unit.
#[derive(Clone, Debug, PartialEq)]
pub struct UnitRows {
    /// The unit's index in the study's work list.
    pub unit: usize,
    /// Its rows, in the order the whole run writes them.
    pub rows: Vec<super::Row>,
}

/// What one part of a study produced: its units' rows and the length of the whole list.
#[derive(Clone, Debug, PartialEq)]
pub struct PartRows {
    /// Number of work units of the whole study.
    pub units_total: usize,
    /// The units of the part, ascending.
    pub units: Vec<UnitRows>,
}

impl PartRows {
    /// All rows, in unit order.
    pub fn into_rows(self) -> Vec<super::Row> {
        self.units.into_iter().flat_map(|u| u.rows).collect()
    }
}
