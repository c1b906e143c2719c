//! Rule annotators with conventions of their own, for scenes the project did not design:
//! they tag any scene (real trajectories included) so the fitter can be tested on data
//! whose tags come from another hand than the store-front model's. See
//! `docs/annotators.md` for the conventions and how they differ on purpose.
//!
//! Three presets:
//! - [`Convention::groups`]: talking is for the human-annotated groups of the data (who
//!   walks with whom), durations log-normal, sides judged with the centred heading;
//! - [`Convention::abreast`]: no groups; anyone walking beside for a second may be talked
//!   to, durations exponential or fixed, sides judged with the causal heading;
//! - [`Convention::plaza`]: the plaza scene's own model (anyone abreast half a second,
//!   fixed looks at windows and stalls, heavy-tailed phone calls and look-backs).
//!
//! Every action needs its stimulus at every frame it lasts; it starts with a per-second
//! hazard while the stimulus is there, lasts a length drawn from its law, and ends early
//! when the stimulus goes.

use std::collections::HashSet;

use crowdfit_traj::{ActionSet, HeadingParams, NONE, Scene, Vec2};

use crate::Rng;
use crate::tagging::{Doing, Target, tag_frames};

/// How long an action lasts, seconds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Law {
    /// Log-normal with this mean and log-space spread.
    LogNormal { mean_s: f64, sigma: f64 },
    /// Exponential with this mean (memoryless: many short, a few long).
    Exponential { mean_s: f64 },
    /// Always this long.
    Fixed { s: f64 },
    /// Pareto: at least `min_s`, tail exponent `alpha` (> 1; heavier as it nears 1).
    Pareto { min_s: f64, alpha: f64 },
}

impl Law {
    /// One length, seconds.
    pub fn draw(&self, rng: &mut Rng) -> f64 {
        match *self {
            Law::LogNormal { mean_s, sigma } => rng.lognormal_mean(mean_s, sigma),
            Law::Exponential { mean_s } => rng.exponential(mean_s),
            Law::Fixed { s } => s,
            Law::Pareto { min_s, alpha } => min_s * (1.0 - rng.f64()).powf(-1.0 / alpha),
        }
    }

    /// The mean length, seconds.
    pub fn mean_s(&self) -> f64 {
        match *self {
            Law::LogNormal { mean_s, .. } | Law::Exponential { mean_s } => mean_s,
            Law::Fixed { s } => s,
            Law::Pareto { min_s, alpha } => min_s * alpha / (alpha - 1.0),
        }
    }
}

/// When an action may start (per second while its stimulus is there) and how long it
/// lasts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trigger {
    pub rate_per_s: f64,
    pub len: Law,
}

const fn trigger(rate_per_s: f64, len: Law) -> Trigger {
    Trigger { rate_per_s, len }
}

/// Who may be talked to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Talk {
    /// A member of one's own group (the scene's groups) beside.
    Groups,
    /// Anyone who has walked beside at a similar velocity for at least `after_s`.
    Abreast { after_s: f64 },
}

/// How sides are judged.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HeadingRule {
    /// The direction of the last frames' motion, as the fitter sees it.
    Causal,
    /// The direction through the frame, from before to after.
    Centred,
}

/// A rule annotator's convention.
#[derive(Debug, Clone, PartialEq)]
pub struct Convention {
    pub name: &'static str,
    pub heading: HeadingRule,
    pub talk: Talk,
    /// Talk to someone beside on that side.
    pub talk_rule: Trigger,
    /// Look at a POI on that side within reach.
    pub look: Trigger,
    /// Look back at someone closing in from behind.
    pub look_back: Trigger,
    /// Solo actions: for people with nobody to talk to.
    pub phone: Trigger,
    /// While slow (below 0.6 m/s) and alone.
    pub look_down: Trigger,
    pub look_at_watch: Trigger,
    /// Untargeted glances: a look left or right (each side half the rate) at nothing in
    /// particular, by anyone at any time, tagged with no target (as the real zara
    /// annotation tags them). `None`: no such glances.
    pub glance: Option<Trigger>,
    /// `none` after any action before another may start, seconds.
    pub cooldown_s: f64,
    /// Shortest action, seconds.
    pub min_s: f64,
}

impl Convention {
    /// The human-annotated groups talk; log-normal lengths; centred heading.
    pub fn groups() -> Self {
        Self {
            name: "groups",
            heading: HeadingRule::Centred,
            talk: Talk::Groups,
            talk_rule: trigger(
                0.12,
                Law::LogNormal {
                    mean_s: 3.0,
                    sigma: 0.5,
                },
            ),
            look: trigger(
                0.5,
                Law::LogNormal {
                    mean_s: 2.0,
                    sigma: 0.4,
                },
            ),
            look_back: trigger(
                0.4,
                Law::LogNormal {
                    mean_s: 1.6,
                    sigma: 0.3,
                },
            ),
            phone: trigger(
                0.02,
                Law::Pareto {
                    min_s: 4.0,
                    alpha: 2.5,
                },
            ),
            look_down: trigger(
                0.1,
                Law::LogNormal {
                    mean_s: 2.0,
                    sigma: 0.4,
                },
            ),
            look_at_watch: trigger(0.01, Law::Fixed { s: 1.5 }),
            glance: None,
            cooldown_s: 1.0,
            min_s: 0.4,
        }
    }

    /// Anyone abreast for a second talks; exponential and fixed lengths; causal heading.
    pub fn abreast() -> Self {
        Self {
            name: "abreast",
            heading: HeadingRule::Causal,
            talk: Talk::Abreast { after_s: 1.0 },
            talk_rule: trigger(0.2, Law::Exponential { mean_s: 2.5 }),
            look: trigger(0.4, Law::Exponential { mean_s: 1.5 }),
            look_back: trigger(0.25, Law::Exponential { mean_s: 1.2 }),
            phone: trigger(
                0.03,
                Law::LogNormal {
                    mean_s: 8.0,
                    sigma: 0.6,
                },
            ),
            look_down: trigger(0.05, Law::Exponential { mean_s: 3.0 }),
            look_at_watch: trigger(0.02, Law::Fixed { s: 1.0 }),
            glance: None,
            cooldown_s: 0.6,
            min_s: 0.3,
        }
    }

    /// The plaza scene's model: anyone abreast half a second, fixed looks, heavy tails.
    pub fn plaza() -> Self {
        Self {
            name: "plaza",
            heading: HeadingRule::Centred,
            talk: Talk::Abreast { after_s: 0.5 },
            talk_rule: trigger(0.15, Law::Exponential { mean_s: 3.0 }),
            look: trigger(0.5, Law::Fixed { s: 1.6 }),
            look_back: trigger(
                0.3,
                Law::Pareto {
                    min_s: 0.8,
                    alpha: 3.0,
                },
            ),
            phone: trigger(
                0.03,
                Law::Pareto {
                    min_s: 5.0,
                    alpha: 2.2,
                },
            ),
            look_down: trigger(0.02, Law::Exponential { mean_s: 2.0 }),
            look_at_watch: trigger(0.015, Law::Fixed { s: 1.2 }),
            glance: None,
            cooldown_s: 0.8,
            min_s: 0.4,
        }
    }

    /// [`Convention::groups`] with untargeted glances: anyone may look left or right at
    /// nothing in particular (0.15 per second, about a second long), tagged with no target.
    /// The fit's thin air is then judged against a truth that has its own.
    pub fn glances() -> Self {
        Self {
            name: "glances",
            glance: Some(trigger(
                0.15,
                Law::LogNormal {
                    mean_s: 1.0,
                    sigma: 0.4,
                },
            )),
            ..Self::groups()
        }
    }

    /// The preset called `name`.
    pub fn named(name: &str) -> Option<Self> {
        match name {
            "groups" => Some(Self::groups()),
            "abreast" => Some(Self::abreast()),
            "plaza" => Some(Self::plaza()),
            "glances" => Some(Self::glances()),
            _ => None,
        }
    }

    /// The presets' names.
    pub const NAMES: [&'static str; 4] = ["groups", "abreast", "plaza", "glances"];
}

/// Someone beside on `side` (−1 left, +1 right) close enough to talk to, in the local
/// frame: 0.25 ≤ side·x ≤ 1.5 m, |y| ≤ 1.0 m.
fn beside(l: Vec2, side: f64) -> bool {
    (0.25..=1.5).contains(&(l.x * side)) && l.y.abs() <= 1.0
}

/// A POI on `side` within reach: inside 0.9 × the region of influence (1.75 × 3.5 m),
/// at least 0.3 m to that side and not behind.
fn poi_on(l: Vec2, side: f64) -> bool {
    let u = l.x / (0.9 * 1.75);
    let v = l.y / (0.9 * 3.5);
    u * u + v * v <= 1.0 && l.x * side >= 0.3 && l.y > -1.0
}

/// Someone behind, inside the region: y < −0.6, |x| < 1.2.
fn behind(l: Vec2) -> bool {
    let u = l.x / 1.75;
    let v = l.y / 3.5;
    u * u + v * v <= 1.0 && l.y < -0.6 && l.x.abs() < 1.2
}

#[derive(Debug, Clone, Copy)]
struct State {
    /// The action under way, as both annotators keep it.
    doing: Doing,
    /// Who has been abreast, and for how many frames.
    abreast: Option<(usize, u32)>,
}

/// Tags every track of `scene` by convention `c` (the scene's action set becomes the
/// paper's); returns the target of every tag (a track or POI id) per track and frame.
pub fn annotate(scene: &mut Scene, c: &Convention, seed: u64) -> Vec<Vec<Option<String>>> {
    let out = annotate_with(scene, c, &mut Rng::new(seed));
    scene.canonicalize();
    out
}

pub(crate) fn annotate_with(
    scene: &mut Scene,
    c: &Convention,
    rng: &mut Rng,
) -> Vec<Vec<Option<String>>> {
    let actions = ActionSet::paper();
    let id = |n: &str| actions.id(n).unwrap_or(NONE);
    let (talk_l, talk_r) = (id("talk_left"), id("talk_right"));
    let (look_l, look_r) = (id("look_left"), id("look_right"));
    let (look_back, phone) = (id("look_back"), id("phone"));
    let (look_down, watch) = (id("look_down"), id("look_at_watch"));
    scene.actions = actions;
    let fps = scene.fps;
    let frames = |s: f64| (s * fps).round().max(1.0) as u32;
    let hp = HeadingParams::default();
    let headings: Vec<Vec<Vec2>> = scene
        .people
        .iter()
        .map(|t| match c.heading {
            HeadingRule::Causal => hp.track(&t.positions, fps),
            HeadingRule::Centred => hp.centred_track(&t.positions, fps),
        })
        .collect();
    let party = scene.group_index();
    let party_of: Vec<Option<usize>> = scene
        .people
        .iter()
        .map(|t| party.get(t.id.as_str()).copied())
        .collect();
    let n = scene.people.len();
    let mut state = vec![
        State {
            doing: Doing::IDLE,
            abreast: None,
        };
        n
    ];
    let mut looked: Vec<HashSet<usize>> = vec![HashSet::new(); n];
    let dt = 1.0 / fps;
    tag_frames(scene, &headings, |scene, view| {
        let (i, f, frame, others) = (view.i, view.f, &view.frame, view.others);
        let at = |i: usize, f: i64| -> Option<Vec2> {
            let t = &scene.people[i];
            t.index_of(f).map(|k| t.positions[k])
        };
        // Velocity over the last 5 frames (or what the track has).
        let vel = |i: usize, f: i64| -> Vec2 {
            let t = &scene.people[i];
            let Some(k) = t.index_of(f) else {
                return Vec2::ZERO;
            };
            let k0 = k.saturating_sub(5);
            if k == k0 {
                return Vec2::ZERO;
            }
            (t.positions[k] - t.positions[k0]) * (fps / (k - k0) as f64)
        };
        let v_i = vel(i, f);
        let mate = |j: usize| party_of[i].is_some() && party_of[j] == party_of[i];
        // Who is abreast now: nearest beside with a similar velocity.
        let abreast_now = others
            .iter()
            .filter(|&&(j, l)| {
                (beside(l, -1.0) || beside(l, 1.0)) && (vel(j, f) - v_i).length() < 0.4
            })
            .min_by(|a, b| a.1.length().total_cmp(&b.1.length()))
            .map(|&(j, _)| j);
        let st = &mut state[i];
        st.abreast = match (st.abreast, abreast_now) {
            (Some((j, n)), Some(now)) if j == now => Some((j, n + 1)),
            (_, Some(now)) => Some((now, 1)),
            _ => None,
        };
        let abreast = st.abreast;
        let partner = |side: f64| -> Option<usize> {
            match c.talk {
                Talk::Groups => others
                    .iter()
                    .filter(|&&(j, l)| mate(j) && beside(l, side))
                    .min_by(|a, b| a.1.length().total_cmp(&b.1.length()))
                    .map(|&(j, _)| j),
                Talk::Abreast { after_s } => abreast.and_then(|(j, n)| {
                    let l = others.iter().find(|o| o.0 == j)?.1;
                    (n >= frames(after_s) && beside(l, side)).then_some(j)
                }),
            }
        };
        let local_poi = |pi: usize| frame.local_from_world(scene.pois[pi].pos);
        let st = &mut state[i].doing;
        let still = match (st.action, st.target) {
            (a, Target::Person(j)) if a == talk_l || a == talk_r => {
                let side = if a == talk_l { -1.0 } else { 1.0 };
                others.iter().any(|&(o, l)| o == j && beside(l, side))
            }
            (a, Target::Poi(pi)) if a == look_l || a == look_r => {
                poi_on(local_poi(pi), if a == look_l { -1.0 } else { 1.0 })
            }
            (a, Target::Person(j)) if a == look_back => {
                others.iter().any(|&(o, l)| o == j && behind(l))
            }
            _ => true,
        };
        st.keep_or_end(still, frames(c.cooldown_s));
        if st.may_start() {
            let alone = match c.talk {
                Talk::Groups => party_of[i].is_none(),
                Talk::Abreast { .. } => abreast_now.is_none(),
            };
            let mut options: Vec<(u16, Trigger, Target)> = Vec::new();
            if let Some(j) = partner(-1.0) {
                options.push((talk_l, c.talk_rule, Target::Person(j)));
            }
            if let Some(j) = partner(1.0) {
                options.push((talk_r, c.talk_rule, Target::Person(j)));
            }
            for (side, a) in [(-1.0, look_l), (1.0, look_r)] {
                let poi = (0..scene.pois.len())
                    .filter(|&pi| !looked[i].contains(&pi) && poi_on(local_poi(pi), side))
                    .min_by(|&a, &b| local_poi(a).length().total_cmp(&local_poi(b).length()));
                if let Some(pi) = poi {
                    options.push((a, c.look, Target::Poi(pi)));
                }
            }
            let closing = others.iter().find(|&&(j, l)| {
                behind(l)
                    && !mate(j)
                    && match (at(j, f - 5), at(i, f - 5)) {
                        (Some(a), Some(b)) => (a - b).length() - l.length() > 0.15,
                        _ => false,
                    }
            });
            if let Some(&(j, _)) = closing {
                options.push((look_back, c.look_back, Target::Person(j)));
            }
            if let Some(g) = c.glance {
                let half = Trigger {
                    rate_per_s: 0.5 * g.rate_per_s,
                    ..g
                };
                options.push((look_l, half, Target::None));
                options.push((look_r, half, Target::None));
            }
            if alone {
                options.push((phone, c.phone, Target::None));
                options.push((watch, c.look_at_watch, Target::None));
                if v_i.length() < 0.6 {
                    options.push((look_down, c.look_down, Target::None));
                }
            }
            let started = st.start(
                rng,
                dt,
                &options,
                |r| r.rate_per_s,
                |rng, r| {
                    let d = (r.len.draw(rng) * fps).round();
                    d.clamp(f64::from(frames(c.min_s)), 1e6) as u32
                },
            );
            if let Some(Target::Poi(pi)) = started {
                looked[i].insert(pi);
            }
        }
        (st.action, st.target)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crowdfit_traj::Track;

    fn walk(id: &str, y: f64, frames: usize) -> Track {
        Track {
            id: id.into(),
            start_frame: 0,
            positions: (0..frames).map(|i| Vec2::new(0.05 * i as f64, y)).collect(),
            tags: vec![NONE; frames],
            gaze_deg: None,
        }
    }

    #[test]
    fn laws_have_their_means() {
        let mut rng = Rng::new(3);
        for law in [
            Law::Exponential { mean_s: 2.0 },
            Law::Fixed { s: 1.5 },
            Law::Pareto {
                min_s: 1.0,
                alpha: 3.0,
            },
            Law::LogNormal {
                mean_s: 2.0,
                sigma: 0.5,
            },
        ] {
            let n = 40_000;
            let m = (0..n).map(|_| law.draw(&mut rng)).sum::<f64>() / n as f64;
            assert!((m / law.mean_s() - 1.0).abs() < 0.05, "{law:?}: {m}");
        }
    }

    #[test]
    fn groups_talk_only_within_a_group_and_abreast_talks_to_anyone_beside() {
        // a and b walk side by side for 60 s; c walks alone far away.
        let mut s = Scene::new("t", 25.0);
        s.people = vec![
            walk("a", 0.0, 1500),
            walk("b", 0.8, 1500),
            walk("c", 20.0, 1500),
        ];
        let talk = |s: &Scene| {
            let ids: Vec<u16> = ["talk_left", "talk_right"]
                .iter()
                .filter_map(|n| s.actions.id(n))
                .collect();
            s.people
                .iter()
                .map(|t| t.tags.iter().filter(|g| ids.contains(g)).count())
                .collect::<Vec<_>>()
        };
        let mut no_groups = s.clone();
        annotate(&mut no_groups, &Convention::groups(), 1);
        assert_eq!(talk(&no_groups), vec![0, 0, 0], "no groups, no talk");
        let mut grouped = s.clone();
        grouped.groups = vec![vec!["a".into(), "b".into()]];
        let targets = annotate(&mut grouped, &Convention::groups(), 1);
        let t = talk(&grouped);
        assert!(t[0] > 0 && t[1] > 0 && t[2] == 0, "{t:?}");
        // a walks east with b at +y: b is on a's left, and every talk names b.
        let left = grouped.actions.id("talk_left").unwrap();
        for (k, &g) in grouped.people[0].tags.iter().enumerate() {
            if g == left {
                assert_eq!(targets[0][k].as_deref(), Some("b"));
            }
            assert_ne!(g, grouped.actions.id("talk_right").unwrap_or(u16::MAX));
        }
        let mut abreast = s;
        annotate(&mut abreast, &Convention::abreast(), 1);
        let t = talk(&abreast);
        assert!(t[0] > 0 && t[1] > 0 && t[2] == 0, "{t:?}");
        // c has nobody: it only gets solo actions.
        assert!(abreast.people[2].tags.iter().any(|&g| g != NONE));
    }

    #[test]
    fn glances_look_left_and_right_at_nothing_and_groups_does_not() {
        // Nobody and nothing near: every look is an untargeted glance.
        let mut s = Scene::new("t", 25.0);
        s.people = vec![walk("a", 0.0, 25 * 600)];
        let looks = |s: &Scene, targets: &[Vec<Option<String>>]| {
            let ids: Vec<u16> = ["look_left", "look_right"]
                .iter()
                .filter_map(|n| s.actions.id(n))
                .collect();
            let t = &s.people[0];
            let frames: Vec<usize> = (0..t.tags.len())
                .filter(|&k| ids.contains(&t.tags[k]))
                .collect();
            assert!(frames.iter().all(|&k| targets[0][k].is_none()));
            let starts = frames
                .iter()
                .filter(|&&k| k == 0 || !ids.contains(&t.tags[k - 1]))
                .count();
            (frames.len(), starts)
        };
        let mut g = s.clone();
        let targets = annotate(&mut g, &Convention::groups(), 2);
        assert_eq!(looks(&g, &targets).0, 0);
        let targets = annotate(&mut s, &Convention::glances(), 2);
        let (frames, starts) = looks(&s, &targets);
        // 0.15 per second while free (cooldown and other actions take some of the time):
        // 600 s give some 60–90 glances of about a second.
        assert!((40..=110).contains(&starts), "{starts} glances");
        let mean_s = frames as f64 / starts as f64 / 25.0;
        assert!((0.7..1.4).contains(&mean_s), "{mean_s} s");
    }
}
