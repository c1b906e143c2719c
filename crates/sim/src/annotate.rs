//! The store-front behaviour model: tags a scene's tracks the way a human annotator would
//! have tagged the video. See `docs/storefront.md` for the rules and their defaults.
//!
//! Every action needs its stimulus at every frame it lasts (talk: a party member beside
//! on that side; look/point: a window POI on that side inside the region of influence;
//! look back: someone closing in from behind, or, rarely, nothing); solo actions (phone,
//! comb hair, watch, look down) are for people walking alone. An action starts with a
//! per-second hazard while its stimulus is present, lasts a log-normal duration, and ends
//! early when its stimulus goes.

use crowdfit_traj::{ActionSet, HeadingParams, Scene, Vec2};

use crate::Rng;
use crate::tagging::{Doing, Target, tag_frames};

/// One action of the behaviour model: when it may start and how long it lasts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rule {
    /// Starts per second while the stimulus is present.
    pub rate_per_s: f64,
    /// Mean duration in frames, and its log-normal spread.
    pub mean_frames: f64,
    pub sigma: f64,
}

const fn rule(rate_per_s: f64, mean_frames: f64, sigma: f64) -> Rule {
    Rule {
        rate_per_s,
        mean_frames,
        sigma,
    }
}

/// The behaviour model's parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct BehaviourParams {
    pub talk: Rule,
    pub look_window: Rule,
    pub point: Rule,
    pub look_back_approach: Rule,
    pub look_back_random: Rule,
    pub phone: Rule,
    pub comb_hair: Rule,
    pub look_at_watch: Rule,
    pub look_down: Rule,
    /// Frames of `none` after any action before another may start.
    pub cooldown_frames: u32,
    /// A window is looked at or pointed to only after it has been in view (inside the
    /// region, on one side) for this many frames: people notice, then look.
    pub notice_frames: u32,
    /// Shortest action, frames.
    pub min_frames: u32,
}

impl BehaviourParams {
    /// Names of the rules, for `--rate NAME=R` and `--mean-frames NAME=F`.
    pub const RULE_NAMES: [&'static str; 9] = [
        "talk",
        "look_window",
        "point",
        "look_back_approach",
        "look_back_random",
        "phone",
        "comb_hair",
        "look_at_watch",
        "look_down",
    ];

    /// The rule called `name`.
    pub fn rule_mut(&mut self, name: &str) -> Option<&mut Rule> {
        Some(match name {
            "talk" => &mut self.talk,
            "look_window" => &mut self.look_window,
            "point" => &mut self.point,
            "look_back_approach" => &mut self.look_back_approach,
            "look_back_random" => &mut self.look_back_random,
            "phone" => &mut self.phone,
            "comb_hair" => &mut self.comb_hair,
            "look_at_watch" => &mut self.look_at_watch,
            "look_down" => &mut self.look_down,
            _ => return None,
        })
    }
}

impl Default for BehaviourParams {
    fn default() -> Self {
        Self {
            talk: rule(0.10, 60.0, 0.35),
            look_window: rule(0.9, 62.0, 0.35),
            point: rule(0.05, 40.0, 0.3),
            look_back_approach: rule(0.5, 50.0, 0.3),
            look_back_random: rule(0.01, 50.0, 0.3),
            phone: rule(0.15, 260.0, 0.3),
            comb_hair: rule(0.06, 85.0, 0.3),
            look_at_watch: rule(0.02, 45.0, 0.3),
            look_down: rule(0.005, 40.0, 0.3),
            cooldown_frames: 12,
            notice_frames: 25,
            min_frames: 8,
        }
    }
}

/// The region of influence: an ellipse with these semi-axes in the local frame.
pub(crate) const REGION_HALF_X_M: f64 = 1.75;
pub(crate) const REGION_HALF_Y_M: f64 = 3.5;

pub(crate) fn in_region(l: Vec2) -> bool {
    let u = l.x / REGION_HALF_X_M;
    let v = l.y / REGION_HALF_Y_M;
    u * u + v * v <= 1.0
}

/// Side tests of the behaviour model, in the subject's local frame (metres).
pub mod side {
    use crowdfit_traj::Vec2;

    /// A party member beside on the left: x in [-1.4, -0.3], |y| <= 0.8.
    pub fn talk_left(l: Vec2) -> bool {
        (-1.4..=-0.3).contains(&l.x) && l.y.abs() <= 0.8
    }
    /// A party member beside on the right: x in [0.3, 1.4], |y| <= 0.8.
    pub fn talk_right(l: Vec2) -> bool {
        (0.3..=1.4).contains(&l.x) && l.y.abs() <= 0.8
    }
    /// A window on the left inside the region, not behind: x < -0.3, y > -1.5.
    pub fn window_left(l: Vec2) -> bool {
        super::in_region(l) && l.x < -0.3 && l.y > -1.5
    }
    /// A window on the right inside the region, not behind: x > 0.3, y > -1.5.
    pub fn window_right(l: Vec2) -> bool {
        super::in_region(l) && l.x > 0.3 && l.y > -1.5
    }
    /// Someone behind: y < -0.6, |x| < 1.2, inside the region.
    pub fn behind(l: Vec2) -> bool {
        super::in_region(l) && l.y < -0.6 && l.x.abs() < 1.2
    }
}

/// Ids of the model's actions in `ActionSet::paper()`.
mod ids {
    pub const TALK_RIGHT: u16 = 1;
    pub const TALK_LEFT: u16 = 2;
    pub const LOOK_RIGHT: u16 = 3;
    pub const LOOK_LEFT: u16 = 4;
    pub const LOOK_DOWN: u16 = 5;
    pub const LOOK_BACK: u16 = 6;
    pub const POINT_LEFT: u16 = 7;
    pub const POINT_RIGHT: u16 = 8;
    pub const PHONE: u16 = 9;
    pub const COMB_HAIR: u16 = 10;
    pub const LOOK_AT_WATCH: u16 = 11;
}

/// Tags every track of `scene` with the behaviour model; returns the target of every tag
/// (a track or POI id) per track and frame. The scene's action set becomes the paper's.
pub(crate) fn annotate(
    scene: &mut Scene,
    p: &BehaviourParams,
    rng: &mut Rng,
) -> Vec<Vec<Option<String>>> {
    use ids::*;
    scene.actions = ActionSet::paper();
    let fps = scene.fps;
    let hp = HeadingParams::default();
    let headings: Vec<Vec<Vec2>> = scene
        .people
        .iter()
        .map(|t| hp.track(&t.positions, fps))
        .collect();
    let party = scene.group_index();
    let party_of: Vec<Option<usize>> = scene
        .people
        .iter()
        .map(|t| party.get(t.id.as_str()).copied())
        .collect();
    let n = scene.people.len();
    let mut state = vec![Doing::IDLE; n];
    let mut looked: Vec<Vec<bool>> = vec![vec![false; scene.pois.len()]; n];
    let mut in_view: Vec<Vec<u32>> = vec![vec![0; scene.pois.len()]; n];
    let dt = 1.0 / fps;
    let mut others: Vec<(usize, Vec2)> = Vec::new();
    tag_frames(scene, &headings, |scene, v| {
        let (i, f, frame) = (v.i, v.f, &v.frame);
        others.clear();
        others.extend(v.others.iter().copied().filter(|&(_, l)| in_region(l)));
        let others = &others;
        let pois: Vec<(usize, Vec2)> = scene
            .pois
            .iter()
            .enumerate()
            .map(|(pi, poi)| (pi, frame.local_from_world(poi.pos)))
            .collect();
        let mates = |test: fn(Vec2) -> bool| -> Option<usize> {
            others
                .iter()
                .filter(|&&(j, l)| party_of[j].is_some() && party_of[j] == party_of[i] && test(l))
                .min_by(|a, b| a.1.length().total_cmp(&b.1.length()))
                .map(|&(j, _)| j)
        };
        for &(pi, l) in &pois {
            let v = &mut in_view[i][pi];
            *v = if side::window_left(l) || side::window_right(l) {
                *v + 1
            } else {
                0
            };
        }
        let noticed = &in_view[i];
        let window = |test: fn(Vec2) -> bool, fresh: bool| -> Option<usize> {
            pois.iter()
                .filter(|&&(pi, l)| {
                    test(l) && noticed[pi] >= p.notice_frames && (!fresh || !looked[i][pi])
                })
                .min_by(|a, b| a.1.length().total_cmp(&b.1.length()))
                .map(|&(pi, _)| pi)
        };
        let approaching = || -> Option<usize> {
            others
                .iter()
                .filter(|&&(j, l)| {
                    (party_of[j].is_none() || party_of[j] != party_of[i]) && side::behind(l) && {
                        let t = &scene.people[j];
                        let me = &scene.people[i];
                        match (t.index_of(f - 5), me.index_of(f - 5)) {
                            (Some(a), Some(b)) => {
                                let before = (t.positions[a] - me.positions[b]).length();
                                before - l.length() > 0.3 * 5.0 * dt
                            }
                            _ => false,
                        }
                    }
                })
                .map(|&(j, _)| j)
                .next()
        };
        let st = &mut state[i];
        // 1. Continue or end the current action.
        let still = match (st.action, st.target) {
            (TALK_LEFT, Target::Person(j)) => {
                others.iter().any(|&(o, l)| o == j && side::talk_left(l))
            }
            (TALK_RIGHT, Target::Person(j)) => {
                others.iter().any(|&(o, l)| o == j && side::talk_right(l))
            }
            (LOOK_LEFT | POINT_LEFT, Target::Poi(pi)) => side::window_left(pois[pi].1),
            (LOOK_RIGHT | POINT_RIGHT, Target::Poi(pi)) => side::window_right(pois[pi].1),
            (LOOK_BACK, Target::Person(j)) => {
                others.iter().any(|&(o, l)| o == j && side::behind(l))
            }
            _ => true,
        };
        st.keep_or_end(still, p.cooldown_frames);
        // 2. Maybe start one.
        if st.may_start() {
            let alone = party_of[i].is_none();
            let mut options: Vec<(u16, Rule, Target)> = Vec::new();
            if let Some(j) = mates(side::talk_left) {
                options.push((TALK_LEFT, p.talk, Target::Person(j)));
            }
            if let Some(j) = mates(side::talk_right) {
                options.push((TALK_RIGHT, p.talk, Target::Person(j)));
            }
            if let Some(pi) = window(side::window_left, true) {
                options.push((LOOK_LEFT, p.look_window, Target::Poi(pi)));
            }
            if let Some(pi) = window(side::window_right, true) {
                options.push((LOOK_RIGHT, p.look_window, Target::Poi(pi)));
            }
            let with_mate = mates(|l| side::talk_left(l) || side::talk_right(l)).is_some();
            if with_mate {
                if let Some(pi) = window(side::window_left, false) {
                    options.push((POINT_LEFT, p.point, Target::Poi(pi)));
                }
                if let Some(pi) = window(side::window_right, false) {
                    options.push((POINT_RIGHT, p.point, Target::Poi(pi)));
                }
            }
            if let Some(j) = approaching() {
                options.push((LOOK_BACK, p.look_back_approach, Target::Person(j)));
            }
            options.push((LOOK_BACK, p.look_back_random, Target::None));
            if alone {
                options.push((PHONE, p.phone, Target::None));
                options.push((COMB_HAIR, p.comb_hair, Target::None));
                options.push((LOOK_AT_WATCH, p.look_at_watch, Target::None));
                options.push((LOOK_DOWN, p.look_down, Target::None));
            }
            let started = st.start(
                rng,
                dt,
                &options,
                |r| r.rate_per_s,
                |rng, r| {
                    let d = rng.lognormal_mean(r.mean_frames, r.sigma).round() as u32;
                    d.max(p.min_frames)
                },
            );
            if let Some(Target::Poi(pi)) = started {
                looked[i][pi] = true;
            }
        }
        (st.action, st.target)
    })
}
