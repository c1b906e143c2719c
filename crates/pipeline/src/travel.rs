//! Do the validity regions travel? A graph's start and keeping tests are learned on the
//! training video; on another video the partners may stand at other offsets. Per
//! constrained action, this counts how often the *true* tags of a scene pass the graph's
//! own tests: at each instance's first frame (the start test) and at every frame under
//! way (the keeping test). The training scene gives the reference (near 100% by
//! construction); a test scene far below it has partners outside the learned regions, and
//! the fitter can neither start nor keep those actions there.

use std::collections::HashSet;

use crowdfit_extract::extract;
use crowdfit_maps::Validity;
use crowdfit_runtime::Graph;
use crowdfit_traj::{NONE, Scene};

use crate::Result;
use crowdfit_runtime::build::GraphParts;

/// How often one scene's true tags of one action pass the graph's tests.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Pass {
    /// Instance starts seen with a full history and horizon.
    pub starts: u64,
    /// Of those, how many pass the start test.
    pub start_ok: u64,
    /// Frames of the action with a full history and horizon.
    pub frames: u64,
    /// Of those, how many pass the keeping test.
    pub keep_ok: u64,
}

impl Pass {
    /// Share of starts passing the start test (NaN without starts).
    pub fn start_share(&self) -> f64 {
        self.start_ok as f64 / self.starts as f64
    }

    /// Share of frames under way passing the keeping test (NaN without frames).
    pub fn keep_share(&self) -> f64 {
        self.keep_ok as f64 / self.frames as f64
    }
}

/// One constrained action's passes on the training and the test scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Travel {
    pub action: String,
    pub train: Pass,
    pub test: Pass,
}

/// The passes of every action the graph constrains, on `train` and `test`.
pub fn travel(g: &Graph, train: &Scene, test: &Scene) -> Result<Vec<Travel>> {
    let train = passes(g, train)?;
    let test = passes(g, test)?;
    Ok(train
        .into_iter()
        .zip(test)
        .enumerate()
        .filter(|&(a, _)| a != NONE as usize && g.maps().constrained(a as u16))
        .map(|(a, (train, test))| Travel {
            action: g.actions().name(a as u16).to_owned(),
            train,
            test,
        })
        .collect())
}

/// Per graph action id, the passes of `scene`'s true tags.
fn passes(g: &Graph, scene: &Scene) -> Result<Vec<Pass>> {
    let ex = extract(&[scene], g.extract_params())?;
    // The scene's own action ids, in the graph's numbering (None: the graph lacks it).
    let to_graph: Vec<Option<u16>> = ex
        .actions
        .names()
        .iter()
        .map(|n| g.actions().id(n))
        .collect();
    let starts: HashSet<(u32, i64)> = ex
        .instances
        .iter()
        .filter(|i| !i.left_censored)
        .map(|i| (i.track, i.start))
        .collect();
    let mut out = vec![Pass::default(); g.actions().len()];
    for e in &ex.examples {
        let Some(a) = to_graph.get(e.from as usize).copied().flatten() else {
            continue;
        };
        if a == NONE || !g.maps().constrained(a) {
            continue;
        }
        let p = &mut out[a as usize];
        p.frames += 1;
        p.keep_ok += u64::from(g.maps().keeping(a, &e.config) != Validity::Invalid);
        if starts.contains(&(e.track, e.frame)) {
            p.starts += 1;
            p.start_ok += u64::from(g.maps().valid(a, &e.config));
        }
    }
    Ok(out)
}
