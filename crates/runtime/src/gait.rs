//! How a host walks an agent on an action: the learned locomotion turned into a
//! chance to stand and a walking speed, for a crowd whose idle walkers never stand
//! (`docs/runtime.md`, "Feedback to locomotion"). [`Walking`] is the one answer a caller
//! gets ([`crate::Graph::walking`]); [`crate::Fitter::speed_factor`] applies it to one
//! agent's instance.

use crowdfit_maps::Locomotion;

/// What an action does to walking: what the training tracks measured, and the gait a
/// host whose idle walkers never stand (ORCA, JuPedSim, most game crowds) walks it with.
/// "Speed factor" means one thing: the factor on an agent's preferred speed
/// ([`Walking::walk_factor`] for an instance that walks, [`crate::Fitter::speed_factor`]
/// for one agent now); the measured ratio of mean speeds is [`Walking::speed_ratio`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Walking {
    /// Training frames it was measured on (0: not measured; the gait is then idling's,
    /// `speed_ratio` 1).
    pub frames: u64,
    /// Measured: mean speed while doing it (standing frames included), m/s.
    pub mean_speed_mps: f64,
    /// Measured: that mean speed over the mean speed doing nothing (below 1: slower).
    pub speed_ratio: f64,
    /// Measured: share of its frames standing (under [`crate::STANDING_MPS`]). Idle
    /// people stand too: this is not the chance to stop an agent with ([`Walking::stop_chance`] is).
    pub stop_share: f64,
    /// Measured, for a directed action: the mean cosine between heading and the
    /// direction to its target (1 faces it squarely, 0 side on, −1 back to it).
    pub facing: Option<f64>,
    /// The same cosine toward the stimulus its validity test would pick, over frames
    /// doing nothing: what facing it by chance looks like.
    pub facing_by_chance: Option<f64>,
    /// The chance that an instance stands its agent for the instance's length: the
    /// standing the action adds over idling.
    pub stop_chance: f64,
    /// The factor on the preferred speed of an instance that walks.
    pub walk_factor: f64,
}

impl Walking {
    /// The walking of an action with locomotion `action`, where idling has `idle`.
    pub(crate) fn of(action: &Locomotion, idle: &Locomotion) -> Walking {
        let g = Gait::of(action, idle);
        Walking {
            frames: action.frames,
            mean_speed_mps: action.mean_speed_mps,
            speed_ratio: action.speed_factor,
            stop_share: action.stop_share,
            facing: action.facing,
            facing_by_chance: action.facing_by_chance,
            stop_chance: g.stop_chance,
            walk_factor: g.walk_factor,
        }
    }

    /// The speed factor of an instance whose draw in [0, 1) is `u`: 0 when it stands,
    /// [`Walking::walk_factor`] when it walks.
    pub(crate) fn speed_factor(&self, u: f64) -> f64 {
        Gait {
            stop_chance: self.stop_chance,
            walk_factor: self.walk_factor,
        }
        .speed_factor(u)
    }
}

/// What an instance of an action does to its agent's walking, in a host crowd whose
/// idle walkers never stand (ORCA, JuPedSim, most game crowds).
///
/// The training measures, per action, the mean speed over its frames (standing ones
/// included) against the idle mean (`speed_factor`) and the share of its frames standing
/// (`stop_share`). Idle people stand too (`stop_share` of `none`), so an instance stands
/// with the chance the action *adds* over idling, and an instance that walks walks at the
/// factor that keeps the action's mean speed at `speed_factor` of the idle speed:
///
/// ```text
/// stop_chance = max(0, (s − s_none) / (1 − s_none))
/// walk_factor = min(speed_factor / (1 − stop_chance), max(1, speed_factor))
/// ```
///
/// The cap keeps an action that mostly stands (94% of `look_back` frames on zara) from
/// making its few walkers rush: its mean then falls short of `speed_factor`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Gait {
    /// Chance that an instance of the action stops its agent for the instance's length.
    pub stop_chance: f64,
    /// Factor on the preferred speed of an instance that walks.
    pub walk_factor: f64,
}

impl Gait {
    /// Idling: never stands, walks at its own speed.
    #[cfg(test)]
    pub const IDLE: Gait = Gait {
        stop_chance: 0.0,
        walk_factor: 1.0,
    };

    /// The gait of an action with locomotion `action`, where idling has `idle`.
    pub fn of(action: &Locomotion, idle: &Locomotion) -> Gait {
        let f = if action.speed_factor.is_finite() {
            action.speed_factor.max(0.0)
        } else {
            1.0
        };
        if action.frames == 0 {
            return Gait {
                stop_chance: 0.0,
                walk_factor: f,
            };
        }
        let (s, s0) = (action.stop_share, idle.stop_share);
        let stop_chance = if s > s0 && s0 < 1.0 {
            ((s - s0) / (1.0 - s0)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let walk_factor = if stop_chance < 1.0 {
            (f / (1.0 - stop_chance)).min(f.max(1.0))
        } else {
            0.0
        };
        Gait {
            stop_chance,
            walk_factor,
        }
    }

    /// The speed factor of an instance whose draw in [0, 1) is `u`: 0 when it stands.
    pub fn speed_factor(&self, u: f64) -> f64 {
        if u < self.stop_chance {
            0.0
        } else {
            self.walk_factor
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn loco(frames: u64, speed_factor: f64, stop_share: f64) -> Locomotion {
        Locomotion {
            frames,
            speed_factor,
            stop_share,
            ..Locomotion::default()
        }
    }

    #[test]
    fn an_instance_stands_with_the_standing_the_action_adds_and_keeps_the_mean() {
        let idle = loco(1000, 1.0, 0.2);
        let g = Gait::of(&loco(100, 0.4, 0.6), &idle);
        assert!((g.stop_chance - 0.5).abs() < 1e-12, "{g:?}");
        assert!((g.walk_factor - 0.8).abs() < 1e-12, "{g:?}");
        // Over instances the mean factor is the learned one.
        assert!(((1.0 - g.stop_chance) * g.walk_factor - 0.4).abs() < 1e-12);
        assert_eq!(g.speed_factor(0.49), 0.0);
        assert_eq!(g.speed_factor(0.5), 0.8);
    }

    #[test]
    fn idling_standing_less_and_unmeasured_actions_never_stand() {
        let idle = loco(1000, 1.0, 0.2);
        assert_eq!(Gait::of(&idle, &idle), Gait::IDLE);
        let g = Gait::of(&loco(100, 0.5, 0.1), &idle);
        assert_eq!((g.stop_chance, g.walk_factor), (0.0, 0.5));
        let g = Gait::of(&loco(0, 0.7, 0.0), &idle);
        assert_eq!((g.stop_chance, g.walk_factor), (0.0, 0.7));
        let g = Gait::of(&loco(10, f64::NAN, 0.0), &idle);
        assert_eq!(g.walk_factor, 1.0);
    }

    #[test]
    fn a_mostly_standing_action_does_not_make_its_walkers_rush() {
        // zara's look_back: 0.13 of the idle speed, 94% standing, idle 4% standing.
        let g = Gait::of(&loco(100, 0.13, 0.944), &loco(1000, 1.0, 0.043));
        assert!(g.walk_factor <= 1.0, "{g:?}");
        assert!(g.stop_chance > 0.9);
        let g = Gait::of(&loco(100, 0.0, 1.0), &loco(1000, 1.0, 0.0));
        assert_eq!((g.stop_chance, g.walk_factor), (1.0, 0.0));
    }
}
