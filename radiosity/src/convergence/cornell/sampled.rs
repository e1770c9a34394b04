//! The VPL samplings study 4 times beside Keller's walk: the bidirectional selection
//! ([`crate::vpl::bidirectional`], series `ir-bidirectional`) and the Metropolis chain
//! ([`crate::vpl::metropolis`], series `ir-metropolis`), each at its default parameters, as
//! `ir render --vpl-sampling` runs them.

use crate::error::{Error, Result};
use crate::scene::Scene;
use crate::vpl::bidirectional::{SelectionSettings, select};
use crate::vpl::metropolis::{MetropolisSettings, metropolis};
use crate::vpl::{VplSet, WalkPlan};
use crate::{RenderConfig, WalkSettings};

/// A VPL sampling other than the standard walk.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Sampling {
    /// Walk candidates kept in proportion to their light where the camera looks.
    Bidirectional,
    /// Light paths sampled by a Metropolis chain in proportion to it.
    Metropolis,
}

impl Sampling {
    /// Both, in the order of the study's work units.
    pub(super) const ALL: [Sampling; 2] = [Sampling::Bidirectional, Sampling::Metropolis];

    /// The series name.
    pub(super) fn series(self) -> &'static str {
        match self {
            Sampling::Bidirectional => "ir-bidirectional",
            Sampling::Metropolis => "ir-metropolis",
        }
    }

    /// The selection's settings (the defaults, seeded by the render's seed).
    fn selection(config: &RenderConfig) -> SelectionSettings {
        SelectionSettings {
            seed: config.seed,
            ..SelectionSettings::default()
        }
    }

    /// The chain's settings: the defaults, with as many steps as the walk has paths (the
    /// default of `--chain-length`), seeded by the render's seed.
    fn chain(config: &RenderConfig) -> MetropolisSettings {
        MetropolisSettings {
            chain_length: config.walk.paths,
            seed: config.seed,
            ..MetropolisSettings::default()
        }
    }

    /// The candidate walk of the selection: `K` times the paths.
    fn candidate_walk(config: &RenderConfig) -> Result<WalkSettings> {
        let k = Self::selection(config).candidates;
        let paths = config
            .walk
            .paths
            .checked_mul(k)
            .ok_or_else(|| Error::InvalidSetting {
                name: "sampling-paths",
                reason: format!(
                    "{} paths × {k} candidates is more paths than a walk can make",
                    config.walk.paths
                ),
            })?;
        Ok(WalkSettings {
            paths,
            ..config.walk
        })
    }

    /// Checks that `config`'s path count suits the method, without running anything.
    pub(super) fn check(self, scene: &Scene, config: &RenderConfig) -> Result<()> {
        match self {
            Sampling::Bidirectional => {
                WalkPlan::new(scene, &Self::candidate_walk(config)?)?;
                Self::selection(config).check()
            }
            Sampling::Metropolis => Self::chain(config).check(),
        }
    }

    /// The VPLs of a render with `config` (its walk's paths, seed and image aspect).
    pub(super) fn vpls(self, scene: &Scene, config: &RenderConfig) -> Result<VplSet> {
        let aspect = config.gather.width as f32 / config.gather.height as f32;
        match self {
            Sampling::Bidirectional => {
                let s = Self::selection(config);
                let walk = RenderConfig {
                    walk: Self::candidate_walk(config)?,
                    ..config.clone()
                };
                let candidates = crate::walk(scene, &walk)?;
                // As many draws as the walk without the factor K makes VPLs.
                let draws = (candidates.vpls.len() / s.candidates as usize).max(1);
                Ok(select(scene, &candidates, draws, aspect, &s)?.0)
            }
            Sampling::Metropolis => {
                let plan = WalkPlan::new(scene, &config.walk)?;
                Ok(metropolis(scene, &plan, aspect, &Self::chain(config))?.0)
            }
        }
    }
}
