//! The second built-in scene family, whose behaviour differs from the store-front's on
//! purpose: a wider, denser walkway with windows on one side and stalls on the other,
//! fewer groups, and the [`Convention::plaza`] annotator (anyone walking abreast may be
//! talked to; exponential, fixed and heavy-tailed lengths; centred heading). A graph tuned
//! on the store front meets here a model it was not chosen on.

use crate::conventions::{Convention, annotate_with};
use crate::storefront::{Generated, StorefrontParams, finish, walk};
use crate::{Rng, World};

/// Parameters of the plaza scene.
#[derive(Debug, Clone, PartialEq)]
pub struct PlazaParams {
    pub seconds: f64,
    /// Walkers, densities and world (its behaviour field is unused).
    pub walk: StorefrontParams,
    pub convention: Convention,
}

impl Default for PlazaParams {
    fn default() -> Self {
        Self {
            seconds: 300.0,
            walk: StorefrontParams {
                world: World {
                    length_m: 30.0,
                    width_m: 5.0,
                    window_offset_m: 0.3,
                    window_x_m: vec![4.0, 12.5, 21.0, 26.0],
                    stall_x_m: vec![8.0, 17.0, 24.0],
                },
                arrivals_per_s: 0.45,
                max_people: 30,
                group_share: 0.3,
                speed_mean_mps: 1.2,
                speed_sd_mps: 0.2,
                abreast_m: 0.8,
                ..StorefrontParams::default()
            },
            convention: Convention::plaza(),
        }
    }
}

/// Generates the plaza scene.
pub fn generate(p: &PlazaParams, seed: u64) -> Generated {
    let mut rng = Rng::new(seed);
    let w = StorefrontParams {
        seconds: p.seconds,
        ..p.walk.clone()
    };
    let (tracks, parties, frames) = walk(&w, &mut rng);
    let mut g = finish(
        tracks,
        parties,
        w.fps,
        &w.world,
        frames,
        &mut rng,
        |s, rng| annotate_with(s, &p.convention, rng),
    );
    g.scene.name = "plaza".to_owned();
    g
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plaza_has_its_own_pois_and_actions() {
        let g = generate(
            &PlazaParams {
                seconds: 120.0,
                ..PlazaParams::default()
            },
            5,
        );
        let s = &g.scene;
        assert_eq!(s.pois.len(), 7);
        assert!(s.pois.iter().any(|p| p.id == "stall2" && p.pos.y < 0.0));
        let st = s.action_stats();
        let count = |n: &str| s.actions.id(n).map_or(0, |a| st.instances[a as usize]);
        assert!(count("talk_left") + count("talk_right") > 5, "{st:?}");
        assert!(count("look_left") + count("look_right") > 5, "{st:?}");
        // Looks are fixed at 1.6 s (40 frames) unless the POI leaves the side first.
        let look = s.actions.id("look_left").unwrap();
        let longest = s
            .people
            .iter()
            .flat_map(|t| t.tags.chunk_by(|a, b| a == b))
            .filter(|run| run[0] == look)
            .map(<[u16]>::len)
            .max()
            .unwrap();
        assert_eq!(longest, 40);
        let again = generate(
            &PlazaParams {
                seconds: 120.0,
                ..PlazaParams::default()
            },
            5,
        );
        assert_eq!(again.scene, g.scene, "deterministic");
    }
}
