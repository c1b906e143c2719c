//! Examples: one per person and frame with a full history and horizon (paper §4.1).

use std::collections::BTreeMap;

use crowdfit_artifact::{ArtifactKind, Body};
use crowdfit_traj::{ActionSet, Grid, LocalFrame, Scene, Track, Vec2};
use serde::{Deserialize, Serialize};

use crate::{Candidate, Config, ExtractParams, Fixed, StimKind, Trajectory, build_config};

/// One training example: the transition (tag at t, tag at t + Δ) of a subject and its
/// configuration at t.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Example {
    pub from: u16,
    pub to: u16,
    /// The tag at t + 1: what the subject did next (a start, an end or the same), for
    /// the per-frame rates of the timing model.
    pub next: u16,
    /// Where it came from: scene index, track index in that scene, frame t.
    pub scene: u16,
    pub track: u32,
    pub frame: i64,
    pub config: Config,
}

/// The `examples` artifact.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExamplesBody {
    pub params: ExtractParams,
    /// Frames per second of the scenes (all must agree).
    pub fps: f64,
    /// The pooled action set the tags refer to.
    pub actions: ActionSet,
    /// Names of the scenes, by index.
    pub scenes: Vec<String>,
    /// Per scene, the ids of its tracks, by track index (where an example came from).
    pub people: Vec<Vec<String>>,
    pub examples: Vec<Example>,
    /// Every action instance (a maximal run of one tag other than `none` in one track),
    /// for the learned durations.
    pub instances: Vec<Instance>,
}

/// One action instance of a training track, as the duration model reads it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Instance {
    pub action: u16,
    pub scene: u16,
    pub track: u32,
    /// Its first frame.
    pub start: i64,
    /// Its length, frames.
    pub len: u32,
    /// It began at the track's first frame, so its true start was not seen.
    pub left_censored: bool,
    /// The track's tag at the frame after it and the subject's configuration there
    /// (whether the action's stimulus had gone); `None` when the track ends first.
    pub after: Option<(u16, Config)>,
}

impl Body for ExamplesBody {
    const KIND: ArtifactKind = ArtifactKind {
        magic: *b"CFEX",
        name: "examples",
        // 4: people in the subject's group are `StimKind::Companion`.
        schema_version: 4,
        remake: "crowdfit extract SCENE --out examples.bin",
    };
}

/// Examples per transition (from, to).
pub type TransitionCounts = BTreeMap<(u16, u16), u64>;

impl ExamplesBody {
    /// How many examples each transition has.
    pub fn transition_counts(&self) -> TransitionCounts {
        let mut m = TransitionCounts::new();
        for e in &self.examples {
            *m.entry((e.from, e.to)).or_default() += 1;
        }
        m
    }
}

/// The pooled action set of several scenes: `none` first, then every used name sorted.
pub fn pool_actions(scenes: &[&Scene]) -> ActionSet {
    let mut names: Vec<&str> = scenes
        .iter()
        .flat_map(|s| s.actions.names().iter().skip(1).map(String::as_str))
        .collect();
    names.sort_unstable();
    names.dedup();
    ActionSet::from_names(&names)
}

/// A recorded track seen from frame t.
struct Recorded<'a> {
    track: &'a Track,
    tags: &'a [u16],
    idx_t: usize,
}

impl Trajectory for Recorded<'_> {
    fn at(&self, back: u32) -> (Vec2, u16) {
        let i = self.idx_t.saturating_sub(back as usize);
        (self.track.positions[i], self.tags[i])
    }
}

/// Extracts the examples of every person and frame of every scene. Scenes are separate
/// videos: nobody in one is a stimulus in another. The output order (scene, track, frame)
/// and bytes do not depend on the `parallel` feature.
/// The most distinct actions (with `none`) the scenes of one graph may use.
pub const MAX_ACTIONS: usize = 64;

pub fn extract(scenes: &[&Scene], p: &ExtractParams) -> Result<ExamplesBody, crate::Error> {
    p.validate()?;
    let fps = scenes.first().map_or(25.0, |s| s.fps);
    if let Some(s) = scenes.iter().find(|s| (s.fps - fps).abs() > 1e-9) {
        return Err(crate::Error::Params(format!(
            "scenes disagree on the frame rate: {} has {} fps, the first has {fps}",
            s.name, s.fps
        )));
    }
    let actions = pool_actions(scenes);
    if actions.len() > MAX_ACTIONS {
        return Err(crate::Error::Params(format!(
            "the scenes use {} distinct actions, `none` included; at most {MAX_ACTIONS} are \
             allowed (the paper has 12; each action costs a pair of maps and a node of every \
             source's edges)",
            actions.len()
        )));
    }
    let mut examples = Vec::new();
    let mut instances = Vec::new();
    for (si, scene) in scenes.iter().enumerate() {
        let (e, i) = extract_scene(scene, si as u16, &actions, p);
        examples.extend(e);
        instances.extend(i);
    }
    Ok(ExamplesBody {
        params: *p,
        fps,
        actions,
        scenes: scenes.iter().map(|s| s.name.clone()).collect(),
        people: scenes
            .iter()
            .map(|s| s.people.iter().map(|t| t.id.clone()).collect())
            .collect(),
        examples,
        instances,
    })
}

fn extract_scene(
    scene: &Scene,
    si: u16,
    actions: &ActionSet,
    p: &ExtractParams,
) -> (Vec<Example>, Vec<Instance>) {
    let remap: Vec<u16> = (0..scene.actions.len() as u16)
        .map(|id| {
            actions
                .id(scene.actions.name(id))
                .unwrap_or(crowdfit_traj::NONE)
        })
        .collect();
    let tags: Vec<Vec<u16>> = scene
        .people
        .iter()
        .map(|t| {
            t.tags
                .iter()
                .map(|&g| remap.get(g as usize).copied().unwrap_or(0))
                .collect()
        })
        .collect();
    let headings: Vec<Vec<Vec2>> = scene
        .people
        .iter()
        .map(|t| p.heading.track(&t.positions, scene.fps))
        .collect();
    // Each track's group (the scene's groups), for the companion type.
    let group_index = scene.group_index();
    let group_of: Vec<Option<usize>> = scene
        .people
        .iter()
        .map(|t| group_index.get(t.id.as_str()).copied())
        .collect();
    // Who is present at each frame someone is (sparse frames cost nothing), and a grid
    // over them. A track's frames are consecutive entries of `frames`.
    let frames = scene.frames();
    let first_index: Vec<usize> = scene
        .people
        .iter()
        .map(|t| frames.partition_point(|&f| f < t.start_frame))
        .collect();
    let mut present: Vec<Vec<u32>> = vec![Vec::new(); frames.len()];
    for (ti, t) in scene.people.iter().enumerate() {
        for k in 0..t.len() {
            present[first_index[ti] + k].push(ti as u32);
        }
    }
    let grids: Vec<Grid> = present
        .iter()
        .enumerate()
        .map(|(fi, ids)| {
            let f = frames[fi];
            Grid::new(
                crowdfit_traj::NEIGHBOUR_CELL_M,
                ids.iter().map(|&ti| {
                    let t = &scene.people[ti as usize];
                    t.positions[(f - t.start_frame) as usize]
                }),
            )
        })
        .collect();
    // The configuration of track `ti` at its index `k`.
    let config_at = |ti: usize, k: usize, near: &mut Vec<u32>, included: &mut Vec<usize>| {
        let t = &scene.people[ti];
        let f = t.start_frame + k as i64;
        let fi = first_index[ti] + k;
        let frame = LocalFrame::new(t.positions[k], headings[ti][k]);
        grids[fi].near(frame.origin, p.region.bound_m(), near);
        let people = near
            .iter()
            .map(|&g| present[fi][g as usize] as usize)
            .filter(|&o| o != ti)
            .map(|o| {
                let tr = &scene.people[o];
                let companion = group_of[ti].is_some() && group_of[ti] == group_of[o];
                (
                    if companion {
                        StimKind::Companion
                    } else {
                        StimKind::Person
                    },
                    Candidate::Person(Recorded {
                        track: tr,
                        tags: &tags[o],
                        idx_t: (f - tr.start_frame) as usize,
                    }),
                )
            });
        let pois = scene
            .pois
            .iter()
            .map(|poi| (StimKind::Poi, Candidate::Poi(Fixed(poi.pos))));
        let subject = Recorded {
            track: t,
            tags: &tags[ti],
            idx_t: k,
        };
        let mut config = Config::default();
        build_config(
            p,
            &frame,
            &subject,
            people.chain(pois),
            &mut config,
            included,
        );
        config
    };
    let one = |ti: usize| -> (Vec<Example>, Vec<Instance>) {
        let t = &scene.people[ti];
        let tg = &tags[ti];
        let (hist, hor) = (p.history_frames as usize, p.delta_frames as usize);
        let mut out = Vec::new();
        let mut near = Vec::new();
        let mut included = Vec::new();
        if t.len() > hist + hor {
            for k in hist..t.len() - hor {
                out.push(Example {
                    from: tg[k],
                    to: tg[k + hor],
                    next: tg[k + 1],
                    scene: si,
                    track: ti as u32,
                    frame: t.start_frame + k as i64,
                    config: config_at(ti, k, &mut near, &mut included),
                });
            }
        }
        let mut instances = Vec::new();
        let mut k = 0;
        while k < tg.len() {
            let end = k + tg[k..].iter().take_while(|&&g| g == tg[k]).count();
            if tg[k] != crowdfit_traj::NONE {
                instances.push(Instance {
                    action: tg[k],
                    scene: si,
                    track: ti as u32,
                    start: t.start_frame + k as i64,
                    len: (end - k) as u32,
                    left_censored: k == 0,
                    after: (end < tg.len())
                        .then(|| (tg[end], config_at(ti, end, &mut near, &mut included))),
                });
            }
            k = end;
        }
        (out, instances)
    };
    #[cfg(feature = "parallel")]
    let per_track: Vec<(Vec<Example>, Vec<Instance>)> = {
        use rayon::prelude::*;
        (0..scene.people.len()).into_par_iter().map(one).collect()
    };
    #[cfg(not(feature = "parallel"))]
    let per_track: Vec<(Vec<Example>, Vec<Instance>)> = (0..scene.people.len()).map(one).collect();
    let mut examples = Vec::new();
    let mut instances = Vec::new();
    for (e, i) in per_track {
        examples.extend(e);
        instances.extend(i);
    }
    (examples, instances)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crowdfit_traj::Poi;

    fn walker(id: &str, start: i64, len: usize, y: f64, tags: Vec<u16>) -> Track {
        Track {
            id: id.into(),
            start_frame: start,
            positions: (0..len).map(|i| Vec2::new(0.05 * i as f64, y)).collect(),
            tags,
            gaze_deg: None,
        }
    }

    #[test]
    fn example_count_of_known_tracks() {
        let mut s = Scene::new("t", 25.0);
        s.actions = ActionSet::from_names(&["talk_left"]);
        // 100 frames: examples for t in [12, 100 - 25) → 63; 30 frames: t in [12, 5) → 0.
        s.people.push(walker("a", 0, 100, 0.0, vec![0; 100]));
        s.people.push(walker("b", 10, 30, 0.8, vec![1; 30]));
        let body = extract(&[&s], &ExtractParams::default()).unwrap();
        assert_eq!(body.examples.len(), 63);
        // b walks beside a (on its left, +y while walking +x) during frames 10..40.
        let e = body.examples.iter().find(|e| e.frame == 15).unwrap();
        assert_eq!(e.config.stimuli(), 1);
        assert!(
            e.config.stim_at_t(0).x < 0.0,
            "left neighbour has negative x"
        );
        // b appeared at frame 10: its history before that holds its first sample.
        assert_eq!(e.config.traj_pos(1)[0], e.config.traj_pos(1)[1]);
        assert_eq!(e.config.traj_tags(1), &[1; 5]);
        let counts = body.transition_counts();
        assert_eq!(counts.get(&(0, 0)), Some(&63));
        // b's one instance runs its whole track: begun before it was seen, never ended.
        assert_eq!(body.instances.len(), 1);
        let i = &body.instances[0];
        assert_eq!((i.action, i.start, i.len), (1, 10, 30));
        assert!(i.left_censored && i.after.is_none());
    }

    #[test]
    fn pois_are_stimuli_with_tag_none_and_scenes_do_not_mix() {
        let mut a = Scene::new("a", 25.0);
        a.actions = ActionSet::from_names(&["phone"]);
        a.people.push(walker("x", 0, 50, 0.0, vec![1; 50]));
        a.pois.push(Poi {
            id: "w".into(),
            pos: Vec2::new(1.0, -1.0),
        });
        let mut b = Scene::new("b", 25.0);
        b.actions = ActionSet::from_names(&["comb_hair"]);
        b.people.push(walker("y", 0, 50, 0.5, vec![1; 50]));
        let body = extract(&[&a, &b], &ExtractParams::default()).unwrap();
        assert_eq!(body.actions.names(), &["none", "comb_hair", "phone"]);
        let ea: Vec<_> = body.examples.iter().filter(|e| e.scene == 0).collect();
        let eb: Vec<_> = body.examples.iter().filter(|e| e.scene == 1).collect();
        assert_eq!(ea.len(), 13);
        assert!(
            ea.iter()
                .all(|e| e.from == 2 && e.config.kinds.iter().all(|k| *k == StimKind::Poi))
        );
        assert!(ea.iter().any(|e| e.config.stimuli() == 1));
        assert!(
            eb.iter().all(|e| e.from == 1 && e.config.stimuli() == 0),
            "no one crosses scenes"
        );
        assert!(
            ea.iter()
                .flat_map(|e| e.config.traj_tags(1).iter())
                .all(|&g| g == 0)
        );
    }
}
