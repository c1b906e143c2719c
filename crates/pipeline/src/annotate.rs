//! Tagging any trajectories with a rule annotator ([`crowdfit_sim::conventions`]): real
//! videos get tags from a hand the project did not tune on, for the fidelity matrix and
//! for anyone who wants a tagged baseline of their own data.

use std::path::Path;

use crowdfit_sim::conventions::{Convention, annotate};
use crowdfit_traj::Scene;

use crate::fit::Targets;
use crate::inputs::load_scene;
use crate::params::ImportParams;
use crate::{Error, Result};

/// The convention called `name`, or an error listing the known ones.
pub fn convention(name: &str) -> Result<Convention> {
    Convention::named(name).ok_or_else(|| Error::Unknown {
        what: "convention",
        name: name.to_owned(),
        known: Convention::NAMES.join(", "),
    })
}

/// Reads `input` (with `groups` attached when given), replaces its tags by those of
/// convention `c` drawn with `seed`, and returns the scene and every tag's target.
/// The `groups` convention needs groups: an input without any is an error.
pub fn annotate_file(
    input: &Path,
    p: &ImportParams,
    groups: Option<&Path>,
    c: &Convention,
    seed: u64,
) -> Result<(Scene, Targets)> {
    let mut scene = load_scene(input, p, groups)?.scene;
    if matches!(c.talk, crowdfit_sim::conventions::Talk::Groups) && scene.groups.is_empty() {
        return Err(Error::input(
            input,
            "the `groups` convention needs groups (who walks with whom): give --groups FILE",
        ));
    }
    let targets = annotate(&mut scene, c, seed);
    Ok((scene, targets))
}
