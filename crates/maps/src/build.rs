//! Building the stimuli maps (paper §4.2) and the validity regions (§4.3) from examples.

use crowdfit_extract::{ExamplesBody, StimKind};
use crowdfit_traj::{NONE, Vec2};

use crate::{ActionMaps, CellGrid, Circle, Error, MapParams, Maps, StimuliMap};

/// Builds the stimuli and validity maps of every action from the examples.
pub fn build_maps(ex: &ExamplesBody, p: &MapParams) -> Result<Maps, Error> {
    if p.cells_x == 0 || p.cells_y == 0 || p.kernel_cells == 0 {
        return Err(Error::Params(
            "grid and kernel sizes must be at least 1".into(),
        ));
    }
    if !(p.validity_cell_m > 0.0)
        || !(0.0..=1.0).contains(&p.validity_threshold)
        || !(0.0..=1.0).contains(&p.keep_threshold)
    {
        return Err(Error::Params(
            "validity cell must be positive and the thresholds in [0, 1]".into(),
        ));
    }
    let region = ex.params.region;
    let grid = CellGrid {
        cells_x: p.cells_x,
        cells_y: p.cells_y,
        half_x_m: region.half_x_m,
        half_y_m: region.half_y_m,
    };
    let n_actions = ex.actions.len();
    // Positions at t of each example's stimuli, by kind: by the action it leads to
    // (`to`, for the maps and start regions) and by the action under way (`from`, for the
    // keeping radii).
    type PerKind = [Vec<Vec<Vec2>>; StimKind::COUNT];
    let mut by_action: Vec<PerKind> = (0..n_actions).map(|_| Default::default()).collect();
    let mut doing: Vec<PerKind> = (0..n_actions).map(|_| Default::default()).collect();
    for e in &ex.examples {
        let mut lists: [Vec<Vec2>; StimKind::COUNT] = Default::default();
        for (i, k) in e.config.kinds.iter().enumerate() {
            lists[k.index()].push(e.config.stim_at_t(i));
        }
        for (slot, a) in [(&mut doing, e.from), (&mut by_action, e.to)] {
            if let Some(slot) = slot.get_mut(a as usize) {
                for k in StimKind::ALL {
                    slot[k.index()].push(lists[k.index()].clone());
                }
            }
        }
    }
    let kernel = gaussian_kernel(p.kernel_cells, p.sigma_cells);
    let per_action = by_action
        .iter()
        .enumerate()
        .map(|(action, lists)| {
            let examples = lists[0].len() as u64;
            let stimuli = StimKind::ALL.map(|k| {
                if examples == 0 {
                    return StimuliMap { values: Vec::new() };
                }
                let mut counts = vec![0f64; grid.len()];
                for l in &lists[k.index()] {
                    for &pos in l {
                        if let Some(i) = grid.cell_of(pos) {
                            counts[i] += 1.0;
                        }
                    }
                }
                StimuliMap {
                    values: blur(
                        &counts,
                        grid.cells_x as usize,
                        grid.cells_y as usize,
                        &kernel,
                    )
                    .into_iter()
                    .map(|v| v as f32)
                    .collect(),
                }
            });
            let share_with_kind = StimKind::ALL.map(|k| {
                let l = &lists[k.index()];
                if l.is_empty() {
                    0.0
                } else {
                    l.iter().filter(|v| !v.is_empty()).count() as f64 / l.len() as f64
                }
            });
            let validity = StimKind::ALL.map(|k| {
                if action as u16 == NONE
                    || examples == 0
                    || share_with_kind[k.index()] < p.validity_threshold
                {
                    None
                } else {
                    let mut circles = required_region(
                        &lists[k.index()],
                        &region_grid(&grid, p.validity_cell_m),
                        p,
                    )?;
                    grow_to_keep(&mut circles, &doing[action][k.index()], p.keep_threshold);
                    Some(circles)
                }
            });
            ActionMaps {
                examples,
                share_with_kind,
                stimuli,
                validity,
            }
        })
        .collect();
    let mut maps = Maps {
        params: *p,
        region,
        grid,
        actions: ex.actions.clone(),
        per_action,
        locomotion: Vec::new(),
    };
    maps.locomotion = crate::locomotion(&maps, ex);
    Ok(maps)
}

fn region_grid(g: &CellGrid, cell_m: f64) -> CellGrid {
    CellGrid {
        cells_x: ((2.0 * g.half_x_m / cell_m).round() as u32).max(1),
        cells_y: ((2.0 * g.half_y_m / cell_m).round() as u32).max(1),
        ..*g
    }
}

/// The smallest circles that hold a stimulus in at least the threshold share of the
/// examples and do not contain the subject. Radius at cell c is the threshold quantile
/// (nearest rank) over examples of the distance from c to the example's nearest stimulus.
fn required_region(examples: &[Vec<Vec2>], vgrid: &CellGrid, p: &MapParams) -> Option<Vec<Circle>> {
    let n = examples.len();
    let rank = ((p.validity_threshold * n as f64).ceil() as usize).clamp(1, n) - 1;
    let radius_at = |i: usize| nearest_quantile(examples, vgrid.centre(i), rank);
    #[cfg(feature = "parallel")]
    let radii: Vec<f64> = {
        use rayon::prelude::*;
        (0..vgrid.len()).into_par_iter().map(radius_at).collect()
    };
    #[cfg(not(feature = "parallel"))]
    let radii: Vec<f64> = (0..vgrid.len()).map(radius_at).collect();
    let mut allowed: Vec<(f64, usize)> = radii
        .iter()
        .enumerate()
        .filter(|&(i, &r)| r.is_finite() && r < vgrid.centre(i).length())
        .map(|(i, &r)| (r, i))
        .collect();
    allowed.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let best = allowed.first()?.0;
    let limit = best * (1.0 + p.validity_tolerance) + 1e-12;
    Some(
        allowed
            .iter()
            .take_while(|(r, _)| *r <= limit)
            .take(p.max_circles.max(1) as usize)
            .map(|&(r, i)| {
                let c = vgrid.centre(i);
                Circle {
                    centre: [c.x, c.y],
                    radius_m: r,
                    keep_radius_m: r,
                }
            })
            .collect(),
    )
}

/// Each circle's keeping radius: the `share` quantile (nearest rank) over the frames of
/// the action under way (`doing`: their stimuli of the circle's type) of the distance from
/// its centre to the nearest stimulus, at least its start radius and short of the subject.
fn grow_to_keep(circles: &mut [Circle], doing: &[Vec<Vec2>], share: f64) {
    let n = doing.len();
    if n == 0 {
        return;
    }
    let rank = ((share * n as f64).ceil() as usize).clamp(1, n) - 1;
    for c in circles {
        let centre = Vec2::new(c.centre[0], c.centre[1]);
        let q = nearest_quantile(doing, centre, rank);
        // Short of the subject: a circle never holds the origin.
        let reach = centre.length() * (1.0 - 1e-9);
        c.keep_radius_m = q.min(reach).max(c.radius_m);
    }
}

/// The `rank`-th smallest, over `examples` (each its stimuli of one type), of the distance
/// from `c` to the example's nearest stimulus (infinite for an example without one).
fn nearest_quantile(examples: &[Vec<Vec2>], c: Vec2, rank: usize) -> f64 {
    let mut d: Vec<f64> = examples
        .iter()
        .map(|l| {
            l.iter()
                .map(|&s| (s - c).length())
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    let (_, r, _) = d.select_nth_unstable_by(rank, f64::total_cmp);
    *r
}

fn gaussian_kernel(size: u32, sigma: f64) -> Vec<f64> {
    let h = (size as i64 - 1) / 2;
    let s = sigma.max(1e-6);
    let k: Vec<f64> = (-h..=h)
        .map(|i| (-(i * i) as f64 / (2.0 * s * s)).exp())
        .collect();
    let sum: f64 = k.iter().sum();
    k.into_iter().map(|v| v / sum).collect()
}

/// Separable convolution with zero padding: along x, then along y.
fn blur(src: &[f64], w: usize, h: usize, k: &[f64]) -> Vec<f64> {
    let tmp = blur_1d(src, w, h, 1, w, k);
    blur_1d(&tmp, h, w, w, 1, k)
}

/// Convolves `lines` lines of `len` cells with `k`; cell i of line l is at
/// `l * line_step + i * step`. Zero cells are skipped (maps are sparse).
fn blur_1d(
    src: &[f64],
    len: usize,
    lines: usize,
    step: usize,
    line_step: usize,
    k: &[f64],
) -> Vec<f64> {
    let r = (k.len() / 2) as i64;
    let mut out = vec![0.0; src.len()];
    for l in 0..lines {
        for i in 0..len {
            let v = src[l * line_step + i * step];
            if v == 0.0 {
                continue;
            }
            for (j, kv) in k.iter().enumerate() {
                let ii = i as i64 + j as i64 - r;
                if (0..len as i64).contains(&ii) {
                    out[l * line_step + ii as usize * step] += v * kv;
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crowdfit_extract::{Config, Example, ExtractParams};
    use crowdfit_traj::ActionSet;

    /// A configuration with the given external stimuli (at t; history constant).
    fn cfg(stims: &[(StimKind, [f64; 2])]) -> Config {
        let n = 5;
        let mut c = Config {
            n: n as u8,
            ..Config::default()
        };
        for k in 0..n {
            c.pos.push([0.0, -0.1 * (n - 1 - k) as f64]);
            c.tags.push(0);
        }
        for &(kind, p) in stims {
            c.kinds.push(kind);
            for _ in 0..n {
                c.pos.push(p);
                c.tags.push(0);
            }
        }
        c
    }

    fn example(to: u16, c: Config) -> Example {
        Example {
            from: 0,
            to,
            next: to,
            scene: 0,
            track: 0,
            frame: 0,
            config: c,
        }
    }

    /// Every talk_left example has a person near (-0.8, 0), plus clutter; phone examples
    /// are alone half the time.
    fn body() -> ExamplesBody {
        let mut examples = Vec::new();
        let mut s = 1u64;
        let mut rnd = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            crowdfit_traj::unit_from_bits(s)
        };
        for i in 0..400 {
            let jitter = [(rnd() - 0.5) * 0.3, (rnd() - 0.5) * 0.4];
            let mut st = vec![(StimKind::Person, [-0.8 + jitter[0], jitter[1]])];
            if i % 3 == 0 {
                st.push((StimKind::Person, [1.0, 2.5 * rnd()]));
            }
            if i % 4 == 0 {
                st.push((StimKind::Poi, [1.2, -1.0]));
            }
            examples.push(example(1, cfg(&st)));
            let alone = if i % 2 == 0 {
                vec![]
            } else {
                vec![(StimKind::Person, [0.5, 2.0 * rnd()])]
            };
            examples.push(example(2, cfg(&alone)));
        }
        ExamplesBody {
            params: ExtractParams::default(),
            fps: 25.0,
            actions: ActionSet::from_names(&["talk_left", "phone"]),
            scenes: vec!["t".into()],
            people: vec![vec![]],
            examples,
            instances: Vec::new(),
        }
    }

    /// Frames of a talk under way, its partner drifting: the keeping circles grow to hold
    /// them (and never the subject), the start circles stay as the starts made them.
    #[test]
    fn keeping_circles_grow_over_the_frames_under_way() {
        let mut b = body();
        let start = build_maps(&b, &MapParams::default()).unwrap();
        for i in 0..400 {
            let drift = [
                -0.55 - 0.5 * (i % 7) as f64 / 6.0,
                0.4 * ((i % 5) as f64 - 2.0) / 2.0,
            ];
            let mut e = example(0, cfg(&[(StimKind::Person, drift)]));
            e.from = 1;
            b.examples.push(e);
        }
        let maps = build_maps(&b, &MapParams::default()).unwrap();
        let region = maps.per_action[1].validity[StimKind::Person.index()]
            .as_ref()
            .unwrap();
        let before = start.per_action[1].validity[StimKind::Person.index()]
            .as_ref()
            .unwrap();
        for (c, o) in region.iter().zip(before) {
            assert_eq!((c.centre, c.radius_m), (o.centre, o.radius_m));
            assert!(c.keep_radius_m > c.radius_m, "{c:?}");
            assert!(Vec2::new(c.centre[0], c.centre[1]).length() > c.keep_radius_m);
        }
        // A partner 1 m to the left and 0.35 m ahead: not to start, but to go on.
        let drifted = cfg(&[(StimKind::Person, [-1.0, 0.35])]);
        assert!(!maps.valid(1, &drifted));
        assert_ne!(maps.keeping(1, &drifted), crate::Validity::Invalid);
        assert_eq!(maps.keeping(1, &cfg(&[])), crate::Validity::Invalid);
    }

    #[test]
    fn talk_left_gets_a_left_region_that_excludes_the_subject() {
        let b = body();
        assert_eq!(b.actions.id("talk_left"), Some(1));
        let maps = build_maps(&b, &MapParams::default()).unwrap();
        let am = &maps.per_action[1];
        let region = am.validity[StimKind::Person.index()]
            .as_ref()
            .expect("person region");
        assert!(
            am.validity[StimKind::Poi.index()].is_none(),
            "POIs only in a quarter"
        );
        for c in region {
            assert!(c.centre[0] < -0.3, "circle on the left: {c:?}");
            assert!(
                Vec2::new(c.centre[0], c.centre[1]).length() > c.radius_m,
                "excludes the subject"
            );
        }
        assert!(maps.valid(1, &cfg(&[(StimKind::Person, [-0.8, 0.05])])));
        assert!(!maps.valid(1, &cfg(&[])), "nobody there fails");
        assert!(
            !maps.valid(1, &cfg(&[(StimKind::Person, [0.8, 0.0])])),
            "someone on the right fails"
        );
        assert!(
            !maps.valid(1, &cfg(&[(StimKind::Poi, [-0.8, 0.0])])),
            "a POI is not a person"
        );
        assert_eq!(
            maps.validity(
                1,
                &cfg(&[
                    (StimKind::Person, [1.0, 1.0]),
                    (StimKind::Person, [-0.8, 0.0])
                ])
            ),
            crate::Validity::Directed(1)
        );
        // Solo action: no region at all.
        assert!(!maps.constrained(2));
        assert!(maps.valid(2, &cfg(&[])));
        assert!(!maps.constrained(0), "none is never constrained");
    }

    #[test]
    fn stimuli_map_peaks_where_stimuli_were_and_weights_normalise() {
        let maps = build_maps(&body(), &MapParams::default()).unwrap();
        let at_left = maps.value(1, StimKind::Person, Vec2::new(-0.8, 0.0));
        let at_right = maps.value(1, StimKind::Person, Vec2::new(0.8, 0.0));
        assert!(
            at_left > 10.0 * at_right.max(1e-9),
            "{at_left} vs {at_right}"
        );
        let c = cfg(&[
            (StimKind::Person, [-0.8, 0.0]),
            (StimKind::Person, [0.8, 0.0]),
        ]);
        let mut w = Vec::new();
        maps.weights(1, &c, &mut w);
        assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert!(
            (w[0] - 1.0 / 3.0).abs() < 1e-12,
            "w_p is the mean of the raw weights"
        );
        assert!(w[1] > w[2]);
    }

    #[test]
    fn locomotion_measures_speed_standing_and_facing() {
        let mut b = body();
        // Subjects do their target action through their history; phoners take half
        // steps (0.05 m per 3 frames at 25 fps: 0.417 m/s against 0.833 m/s).
        for e in &mut b.examples {
            let n = e.config.n as usize;
            for k in 0..n {
                e.config.tags[k] = e.to;
                if e.to == 2 {
                    e.config.pos[k] = [0.0, -0.05 * (n - 1 - k) as f64];
                }
            }
        }
        // People doing nothing: half walk, half stand; a person dead ahead of each.
        for i in 0..100 {
            let mut c = cfg(&[(StimKind::Person, [0.0, 1.0])]);
            if i % 2 == 0 {
                for k in 0..c.n as usize {
                    c.pos[k] = [0.0, 0.0];
                }
            }
            b.examples.push(example(0, c));
        }
        let maps = build_maps(&b, &MapParams::default()).unwrap();
        let l = &maps.locomotion;
        assert_eq!(l.len(), 3);
        assert_eq!(l[0].frames, 100);
        assert!((l[0].stop_share - 0.5).abs() < 1e-12);
        assert!(
            (l[0].mean_speed_mps - 0.1 / 0.12 / 2.0).abs() < 1e-9,
            "{:?}",
            l[0]
        );
        assert!((l[1].speed_factor - 2.0).abs() < 1e-9, "{:?}", l[1]);
        assert!((l[2].speed_factor - 1.0).abs() < 1e-9, "{:?}", l[2]);
        assert_eq!(l[2].stop_share, 0.0);
        // talk_left is directed at the person on the left: side on, cosine near 0.
        let facing = l[1].facing.unwrap();
        assert!(facing.abs() < 0.3, "{facing}");
        assert_eq!(l[2].facing, None, "phone has no validity region");
    }
}
