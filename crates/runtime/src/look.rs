//! The look at an agent's stimuli at t that tells an evaluation on events whether it is
//! due: its coarse configuration and which constrained actions pass their start test, in
//! one pass over the stimuli. The verdicts are `timing::coarse_of`'s and
//! `Maps::valid`'s, circle for circle; a disc around each action's circles rules most
//! stimuli out at once.

use crowdfit_extract::{Config, StimKind};
use crowdfit_maps::Maps;
use crowdfit_traj::Vec2;

/// What an evaluation depends on besides the evidence: the coarse configuration and which
/// constrained actions pass their start test (one bit each; actions beyond 63 share
/// hashed bits, and a start is checked again before it happens).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Sig {
    pub coarse: u8,
    pub valid: u64,
}

/// One constrained action's start circles of one stimulus kind, with a disc that holds
/// them all.
#[derive(Debug, Clone)]
struct Region {
    kind: StimKind,
    centre: Vec2,
    radius_sq: f64,
    circles: Vec<(Vec2, f64)>,
}

/// The start circles of every constrained action, ready for a look.
#[derive(Debug, Clone, Default)]
pub(crate) struct Checker {
    regions: Vec<Region>,
    /// Per constrained action (in `actions`' order): its kinds with a region, as bits
    /// (1 person, 2 POI, 4 companion).
    needs: Vec<(u16, u8)>,
}

impl Checker {
    pub fn of(maps: &Maps, constrained: &[u16]) -> Self {
        let mut regions = Vec::new();
        let mut needs = Vec::new();
        for &k in constrained {
            let Some(am) = maps.per_action.get(usize::from(k)) else {
                continue;
            };
            let mut bits = 0u8;
            for kind in StimKind::ALL {
                let Some(circles) = &am.validity[kind.index()] else {
                    continue;
                };
                bits |= 1 << kind.index();
                let cs: Vec<(Vec2, f64)> = circles
                    .iter()
                    .map(|c| (Vec2::new(c.centre[0], c.centre[1]), c.radius_m))
                    .collect();
                let n = cs.len().max(1) as f64;
                let centre = cs.iter().fold(Vec2::ZERO, |a, c| a + c.0) / n;
                let radius = cs
                    .iter()
                    .map(|c| (c.0 - centre).length() + c.1)
                    .fold(0.0, f64::max);
                // (A little over: the disc only rules out; the circles decide.)
                let r = radius * (1.0 + 1e-9) + 1e-9;
                regions.push(Region {
                    kind,
                    centre,
                    radius_sq: r * r,
                    circles: cs,
                });
            }
            needs.push((k, bits));
        }
        Self { regions, needs }
    }

    /// The signature of a configuration at t: `coarse` the coarse configuration when
    /// `coarse_key` (else 0), and the constrained actions that pass their start test.
    pub fn signature(&self, cfg: &Config, coarse_key: bool) -> Sig {
        // Per region: whether a stimulus of its kind is inside one of its circles.
        let mut hit = [false; 64];
        let mut hits_heap: Vec<bool> = Vec::new();
        let many = self.regions.len() > hit.len();
        if many {
            hits_heap = vec![false; self.regions.len()];
        }
        let (mut people, mut poi) = (0usize, false);
        for i in 0..cfg.stimuli() {
            let kind = cfg.kinds[i];
            if kind.is_person() {
                people += 1;
            } else {
                poi = true;
            }
            let p = cfg.stim_at_t(i);
            for (r, reg) in self.regions.iter().enumerate() {
                let seen = if many { hits_heap[r] } else { hit[r] };
                if seen || reg.kind != kind || (p - reg.centre).length_squared() > reg.radius_sq {
                    continue;
                }
                if reg
                    .circles
                    .iter()
                    .any(|&(c, rad)| (p - c).length_squared() <= rad * rad)
                {
                    if many {
                        hits_heap[r] = true;
                    } else {
                        hit[r] = true;
                    }
                }
            }
        }
        let hit_at = |r: usize| if many { hits_heap[r] } else { hit[r] };
        let mut valid = 0u64;
        let mut companion = false;
        let mut r = 0;
        for &(k, bits) in &self.needs {
            let mut ok = true;
            for kind in StimKind::ALL {
                if bits & (1 << kind.index()) == 0 {
                    continue;
                }
                let h = hit_at(r);
                if kind.is_person() && h {
                    companion = true;
                }
                ok &= h;
                r += 1;
            }
            if ok {
                valid ^= if k < 64 {
                    1u64 << k
                } else {
                    // Hashed: a start is tested again before it happens.
                    (u64::from(k).wrapping_mul(0x9E37_79B9_7F4A_7C15)) | (1 << 63)
                };
            }
        }
        let coarse = if coarse_key {
            crate::timing::coarse_code(people, poi, people > 0 && companion) as u8
        } else {
            0
        };
        Sig { coarse, valid }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::timing::coarse_of;
    use crowdfit_extract::{ExtractParams, extract};
    use crowdfit_maps::{MapParams, build_maps};
    use crowdfit_sim::storefront::{StorefrontParams, generate};

    /// The one-pass look says what `coarse_of` and `Maps::valid` say, on every example
    /// of a store-front scene.
    #[test]
    fn the_look_agrees_with_the_maps_on_every_example() {
        let g = generate(
            &StorefrontParams {
                seconds: 120.0,
                ..StorefrontParams::default()
            },
            4,
        );
        let ex = extract(&[&g.scene], &ExtractParams::default()).unwrap();
        let maps = build_maps(&ex, &MapParams::default()).unwrap();
        let n = maps.actions.len() as u16;
        let constrained: Vec<u16> = (0..n).filter(|&k| maps.constrained(k)).collect();
        assert!(constrained.len() >= 3);
        let c = Checker::of(&maps, &constrained);
        let mut passed = 0;
        for e in &ex.examples {
            let sig = c.signature(&e.config, true);
            assert_eq!(usize::from(sig.coarse), coarse_of(&e.config, &maps));
            for &k in &constrained {
                let v = maps.valid(k, &e.config);
                passed += usize::from(v);
                assert_eq!(sig.valid & (1 << k) != 0, v, "action {k}");
            }
        }
        assert!(passed > 100, "{passed}");
    }
}
