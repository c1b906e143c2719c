//! The maps' data: parameters, stimuli maps, validity circles, and the queries the runtime
//! asks of them (weights, the validity test).

use crowdfit_artifact::{ArtifactKind, Body};
use crowdfit_extract::{Config, Region, StimKind};
use crowdfit_traj::{ActionSet, Vec2};
use serde::{Deserialize, Serialize};

use crate::CellGrid;

/// Parameters of the maps (defaults of `docs/method.md`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MapParams {
    /// Stimuli-map resolution over the region's bounding rectangle (paper: 200 × 400).
    pub cells_x: u32,
    pub cells_y: u32,
    /// Square Gaussian kernel, in cells (paper: 9), and its standard deviation.
    pub kernel_cells: u32,
    pub sigma_cells: f64,
    /// Share of an action's examples a required circle must serve (paper: 95%; crowdfit:
    /// 90%, chosen on the fidelity matrix's worst rows, where an action that starts as its
    /// stimulus arrives has it in under 95% of its examples a horizon earlier and so got
    /// no region at all: `docs/results.md`).
    pub validity_threshold: f64,
    /// Cell size of the validity grid, metres (every cell centre grows a circle).
    pub validity_cell_m: f64,
    /// Circles within this relative tolerance of the smallest radius form the region.
    pub validity_tolerance: f64,
    /// Share of the frames of an action under way that each of its circles, grown to its
    /// keeping radius, must serve: an action already begun continues while a stimulus
    /// is inside the grown circles (hysteresis), so a partner drifting a little does not
    /// end a conversation that the start region would not begin.
    pub keep_threshold: f64,
    /// At most this many circles are kept per region (the smallest).
    pub max_circles: u32,
}

impl Default for MapParams {
    fn default() -> Self {
        Self {
            cells_x: 200,
            cells_y: 400,
            kernel_cells: 9,
            sigma_cells: 2.0,
            validity_threshold: 0.9,
            validity_cell_m: 0.1,
            validity_tolerance: 0.1,
            keep_threshold: 0.99,
            max_circles: 32,
        }
    }
}

/// A Gaussian-filtered density grid of one stimulus type for one action.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StimuliMap {
    /// Row-major values over the maps' [`CellGrid`].
    pub values: Vec<f32>,
}

/// A circle of a validity region, local frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Circle {
    pub centre: [f64; 2],
    /// The radius a stimulus must be within for the action to begin.
    pub radius_m: f64,
    /// The radius within which an action under way continues (at least `radius_m`,
    /// never reaching the subject).
    pub keep_radius_m: f64,
}

impl Circle {
    /// Whether `p` is inside the circle (grown to its keeping radius with `keep`).
    pub fn holds(&self, p: Vec2, keep: bool) -> bool {
        let r = if keep {
            self.keep_radius_m
        } else {
            self.radius_m
        };
        (p - Vec2::new(self.centre[0], self.centre[1])).length_squared() <= r * r
    }

    /// Whether `p` is inside the start circle.
    pub fn contains(&self, p: Vec2) -> bool {
        self.holds(p, false)
    }
}

/// The verdict of an action's validity test on a configuration.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Validity {
    /// Some stimulus type with a required region has no stimulus inside it.
    Invalid,
    /// Valid, and the action has no required region: it is directed at nothing.
    Undirected,
    /// Valid, directed at this external stimulus (index into the configuration's stimuli).
    Directed(usize),
}

impl Validity {
    /// The stimulus a valid action is directed at.
    pub fn target(self) -> Option<usize> {
        match self {
            Validity::Directed(i) => Some(i),
            _ => None,
        }
    }
}

/// The maps of one target action.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ActionMaps {
    /// Examples leading to the action.
    pub examples: u64,
    /// Per stimulus type (index = `StimKind::index`): share of those examples with at least
    /// one stimulus of that type.
    pub share_with_kind: [f64; StimKind::COUNT],
    /// Per stimulus type: the stimuli map (empty when the action has no examples).
    pub stimuli: [StimuliMap; StimKind::COUNT],
    /// Per stimulus type: the required region, or `None` for no constraint.
    pub validity: [Option<Vec<Circle>>; StimKind::COUNT],
}

/// Below this speed a person counts as standing, m/s.
pub const STANDING_MPS: f64 = 0.2;

/// One action's effect on locomotion, measured over the training frames that do it
/// (`locomotion.rs`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Locomotion {
    /// Training frames (examples whose subject does the action at t) measured.
    pub frames: u64,
    /// Mean speed while doing it, m/s (over the last sample step of each example).
    pub mean_speed_mps: f64,
    /// That speed over the mean speed while doing nothing (`none`): below 1, slower.
    pub speed_factor: f64,
    /// Share of those frames standing (under [`STANDING_MPS`]).
    pub stop_share: f64,
    /// For a directed action: the mean cosine between the heading and the direction to
    /// its target (1: faces it squarely, 0: side on, −1: back to it). `None` for an
    /// action without a validity region, or when no frame had its target.
    pub facing: Option<f64>,
    /// The same mean cosine toward the stimulus the action's validity test would pick,
    /// over frames doing nothing: what facing it by chance looks like.
    pub facing_by_chance: Option<f64>,
}

/// All maps, by target action id.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Maps {
    pub params: MapParams,
    pub region: Region,
    pub grid: CellGrid,
    pub actions: ActionSet,
    pub per_action: Vec<ActionMaps>,
    /// Per action id, its effect on walking in the training data.
    pub locomotion: Vec<Locomotion>,
}

/// The `maps` artifact.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapsBody {
    pub maps: Maps,
}

impl Body for MapsBody {
    const KIND: ArtifactKind = ArtifactKind {
        magic: *b"CFMP",
        name: "maps",
        // 4: a third stimulus type, companions (`StimKind::Companion`).
        schema_version: 4,
        remake: "crowdfit maps examples.bin --out maps.bin",
    };
}

impl Maps {
    /// Map value of a stimulus of `kind` at local point `l` for `action`.
    pub fn value(&self, action: u16, kind: StimKind, l: Vec2) -> f64 {
        let Some(am) = self.per_action.get(action as usize) else {
            return 0.0;
        };
        let m = &am.stimuli[kind.index()];
        match self.grid.cell_of(l) {
            Some(i) if i < m.values.len() => f64::from(m.values[i]),
            _ => 0.0,
        }
    }

    /// Influence weights of `cfg` for candidate `action`: `out[0]` is the subject's w_p,
    /// `out[1 + i]` stimulus i's w_i. Raw w_i are map values at the stimuli's cells at t;
    /// w_p is their mean (1 when there are none); all are then divided by their sum. When
    /// every raw weight is 0 the weights are equal (the limit of equal raw weights).
    pub fn weights(&self, action: u16, cfg: &Config, out: &mut Vec<f64>) {
        out.clear();
        out.push(0.0);
        let mut sum = 0.0;
        for (i, &k) in cfg.kinds.iter().enumerate() {
            let w = self.value(action, k, cfg.stim_at_t(i));
            out.push(w);
            sum += w;
        }
        normalise_weights(out, sum);
    }

    /// True when `cfg` passes `action`'s validity test: for each stimulus type with a
    /// required region, some stimulus of that type (at t) is inside it.
    pub fn valid(&self, action: u16, cfg: &Config) -> bool {
        self.passes(action, cfg, false)
    }

    /// Whether `action`'s test passes on `cfg` (its keeping test with `keep`): what
    /// [`Maps::validity`] or [`Maps::keeping`] say, without finding the stimulus it is
    /// directed at.
    pub fn passes(&self, action: u16, cfg: &Config, keep: bool) -> bool {
        let Some(am) = self.per_action.get(action as usize) else {
            return true;
        };
        StimKind::ALL.iter().all(|&kind| {
            am.validity[kind.index()].as_ref().is_none_or(|circles| {
                (0..cfg.stimuli()).any(|i| {
                    cfg.kinds[i] == kind && {
                        let p = cfg.stim_at_t(i);
                        circles.iter().any(|c| c.holds(p, keep))
                    }
                })
            })
        })
    }

    /// `action`'s validity test on `cfg`, naming the stimulus the action is directed at:
    /// the one inside the smallest circle of the action's region. An action that needs
    /// both a person and a POI (pointing at a window with a companion beside) is directed
    /// at the POI: the person is company, the POI what is acted toward.
    pub fn validity(&self, action: u16, cfg: &Config) -> Validity {
        self.test(action, cfg, false)
    }

    /// The test an action already under way must pass to continue: [`Maps::validity`]
    /// with every circle grown to its keeping radius.
    pub fn keeping(&self, action: u16, cfg: &Config) -> Validity {
        self.test(action, cfg, true)
    }

    fn test(&self, action: u16, cfg: &Config, keep: bool) -> Validity {
        let Some(am) = self.per_action.get(action as usize) else {
            return Validity::Undirected;
        };
        let mut target = None;
        for kind in StimKind::ALL {
            let Some(circles) = &am.validity[kind.index()] else {
                continue;
            };
            let hit = circles.iter().find_map(|c| {
                (0..cfg.stimuli())
                    .filter(|&i| cfg.kinds[i] == kind && c.holds(cfg.stim_at_t(i), keep))
                    .min_by(|&a, &b| {
                        let ca = Vec2::new(c.centre[0], c.centre[1]);
                        (cfg.stim_at_t(a) - ca)
                            .length()
                            .total_cmp(&(cfg.stim_at_t(b) - ca).length())
                    })
            });
            match hit {
                Some(i) if kind == StimKind::Poi => target = Some(i),
                Some(i) => {
                    target.get_or_insert(i);
                }
                None => return Validity::Invalid,
            }
        }
        match target {
            Some(i) => Validity::Directed(i),
            None => Validity::Undirected,
        }
    }

    /// True when `action` has a required region for some stimulus type.
    pub fn constrained(&self, action: u16) -> bool {
        self.per_action
            .get(action as usize)
            .is_some_and(|am| am.validity.iter().any(Option::is_some))
    }
}

/// Sets `w[0]` (the subject) to the mean of `w[1..]` (1 when empty) and normalises.
pub(crate) fn normalise_weights(w: &mut [f64], raw_sum: f64) {
    let k = w.len() - 1;
    if k == 0 {
        w[0] = 1.0;
        return;
    }
    if raw_sum <= 0.0 {
        let e = 1.0 / (k + 1) as f64;
        w.iter_mut().for_each(|x| *x = e);
        return;
    }
    w[0] = raw_sum / k as f64;
    let total = w[0] + raw_sum;
    w.iter_mut().for_each(|x| *x /= total);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_sum_to_one_with_subject_share_of_the_mean() {
        let mut w = vec![0.0, 2.0, 6.0];
        normalise_weights(&mut w, 8.0);
        // w_p = mean(2, 6) = 4 → 4 / 12, 2 / 12, 6 / 12.
        assert!((w[0] - 4.0 / 12.0).abs() < 1e-12);
        assert!((w[1] - 2.0 / 12.0).abs() < 1e-12);
        assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        let mut only = vec![0.0];
        normalise_weights(&mut only, 0.0);
        assert_eq!(only, vec![1.0]);
        let mut zeros = vec![0.0, 0.0, 0.0, 0.0];
        normalise_weights(&mut zeros, 0.0);
        assert!(zeros.iter().all(|&x| (x - 0.25).abs() < 1e-12));
    }
}
