//! Building per-frame tracks from timed samples: resampling sparse control points,
//! filling short gaps and splitting at long ones.

use crate::{ImportReport, Track, Vec2};

/// One observation of a person at a (possibly fractional) time in output frames.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Obs {
    pub t: f64,
    pub pos: Vec2,
    pub tag: u16,
    pub gaze_deg: Option<f64>,
}

/// How observations become frames.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Resampling {
    /// Spacing of observations that is normal for the format, in output frames; a wider
    /// spacing is reported as a gap.
    pub nominal_step: f64,
    /// Wider spacings than this split the track (infinite: never split).
    pub max_gap: f64,
    /// Cubic Hermite through the observations (finite-difference tangents) instead of
    /// straight lines.
    pub smooth: bool,
}

/// A frame number's largest magnitude: frames pass through f64 time, which is exact up
/// to 2^53. Readers refuse frames beyond it.
pub const MAX_FRAME: i64 = 1 << 53;

/// A resampled track's most frames (2^22: 46 hours at 25 fps). A longer one, which a
/// sparse format can ask for with two control points, is an error, not an allocation.
pub const MAX_TRACK_FRAMES: i64 = 1 << 22;

/// Tracks (one, or several when split) from one person's observations, sorted by `t`;
/// an error message when a track would exceed [`MAX_TRACK_FRAMES`].
pub(crate) fn tracks_from_obs(
    id: &str,
    obs: &[Obs],
    how: Resampling,
    report: &mut ImportReport,
) -> Result<Vec<Track>, String> {
    let mut out = Vec::new();
    let mut start = 0;
    for i in 1..=obs.len() {
        let split = i == obs.len() || obs[i].t - obs[i - 1].t > how.max_gap;
        if split {
            if i < obs.len() {
                report.tracks_split += 1;
            }
            let piece_id = if out.is_empty() {
                id.to_owned()
            } else {
                format!("{id}~{}", out.len() + 1)
            };
            if let Some(t) = one_track(&piece_id, &obs[start..i], how, report)? {
                out.push(t);
            }
            start = i;
        }
    }
    Ok(out)
}

fn one_track(
    id: &str,
    obs: &[Obs],
    how: Resampling,
    report: &mut ImportReport,
) -> Result<Option<Track>, String> {
    let (Some(first), Some(last)) = (obs.first(), obs.last()) else {
        return Ok(None);
    };
    if !(first.t.is_finite() && last.t.is_finite()) {
        return Err(format!(
            "track `{id}` has a time that is not a finite number"
        ));
    }
    if last.t - first.t > MAX_TRACK_FRAMES as f64 {
        return Err(format!(
            "track `{id}` spans {} frames from frame {} (at most {MAX_TRACK_FRAMES} frames per \
             track, 46 hours at 25 fps)",
            last.t - first.t,
            first.t
        ));
    }
    let f0 = first.t.ceil() as i64;
    let f1 = last.t.floor() as i64;
    if f1 < f0 {
        return Ok(None);
    }
    for w in obs.windows(2) {
        let gap = w[1].t - w[0].t;
        if gap > how.nominal_step * 1.5 {
            report.gaps_interpolated += 1;
            report.frames_interpolated += (gap / how.nominal_step).round() as u64 - 1;
        }
    }
    let has_gaze = obs.iter().all(|o| o.gaze_deg.is_some());
    let n = (f1 - f0 + 1) as usize;
    let mut positions = Vec::with_capacity(n);
    let mut tags = Vec::with_capacity(n);
    let mut gaze = Vec::with_capacity(if has_gaze { n } else { 0 });
    let mut seg = 0;
    for f in f0..=f1 {
        let t = f as f64;
        while seg + 1 < obs.len() && obs[seg + 1].t <= t {
            seg += 1;
        }
        let a = obs[seg];
        let (pos, g) = if seg + 1 < obs.len() && t > a.t {
            let b = obs[seg + 1];
            let s = (t - a.t) / (b.t - a.t);
            let pos = if how.smooth {
                let h = b.t - a.t;
                let ma = tangent(obs, seg);
                let mb = tangent(obs, seg + 1);
                hermite(a.pos, b.pos, ma * h, mb * h, s)
            } else {
                a.pos.lerp(b.pos, s)
            };
            let g = match (a.gaze_deg, b.gaze_deg) {
                (Some(ga), Some(gb)) => Some(ga + (gb - ga) * s),
                _ => None,
            };
            (pos, g)
        } else {
            (a.pos, a.gaze_deg)
        };
        positions.push(pos);
        tags.push(a.tag);
        if has_gaze {
            gaze.push(wrap_deg(g.unwrap_or(0.0)) as f32);
        }
    }
    Ok(Some(Track {
        id: id.to_owned(),
        start_frame: f0,
        positions,
        tags,
        gaze_deg: has_gaze.then_some(gaze),
    }))
}

/// Finite-difference tangent (per output frame) at observation `i`.
fn tangent(obs: &[Obs], i: usize) -> Vec2 {
    let lo = i.saturating_sub(1);
    let hi = (i + 1).min(obs.len() - 1);
    let dt = obs[hi].t - obs[lo].t;
    if dt > 0.0 {
        (obs[hi].pos - obs[lo].pos) / dt
    } else {
        Vec2::ZERO
    }
}

fn hermite(p0: Vec2, p1: Vec2, m0: Vec2, m1: Vec2, s: f64) -> Vec2 {
    let s2 = s * s;
    let s3 = s2 * s;
    p0 * (2.0 * s3 - 3.0 * s2 + 1.0)
        + m0 * (s3 - 2.0 * s2 + s)
        + p1 * (-2.0 * s3 + 3.0 * s2)
        + m1 * (s3 - s2)
}

/// Wraps degrees to (-180, 180].
pub(crate) fn wrap_deg(g: f64) -> f64 {
    let mut w = g.rem_euclid(360.0);
    if w > 180.0 {
        w -= 360.0;
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    fn obs(t: f64, x: f64) -> Obs {
        Obs {
            t,
            pos: Vec2::new(x, 0.0),
            tag: 0,
            gaze_deg: None,
        }
    }

    #[test]
    fn fills_short_gap_and_splits_long_one() {
        let mut rep = ImportReport::default();
        let o = [
            obs(0.0, 0.0),
            obs(1.0, 1.0),
            obs(4.0, 4.0),
            obs(20.0, 0.0),
            obs(21.0, 1.0),
        ];
        let how = Resampling {
            nominal_step: 1.0,
            max_gap: 10.0,
            smooth: false,
        };
        let t = tracks_from_obs("p", &o, how, &mut rep).unwrap();
        assert_eq!(t.len(), 2);
        assert_eq!(t[0].len(), 5);
        assert!((t[0].positions[2].x - 2.0).abs() < 1e-12);
        assert_eq!(t[1].id, "p~2");
        assert_eq!(t[1].start_frame, 20);
        assert_eq!(
            (
                rep.gaps_interpolated,
                rep.frames_interpolated,
                rep.tracks_split
            ),
            (1, 2, 1)
        );
    }

    #[test]
    fn hermite_passes_through_control_points() {
        let mut rep = ImportReport::default();
        let o = [obs(0.0, 0.0), obs(10.0, 3.0), obs(25.0, 4.0)];
        let how = Resampling {
            nominal_step: 30.0,
            max_gap: f64::INFINITY,
            smooth: true,
        };
        let t = &tracks_from_obs("p", &o, how, &mut rep).unwrap()[0];
        assert_eq!(t.len(), 26);
        assert!((t.positions[10].x - 3.0).abs() < 1e-12);
        assert!((t.positions[25].x - 4.0).abs() < 1e-12);
        assert_eq!(rep.gaps_interpolated, 0);
    }

    #[test]
    fn wraps_degrees() {
        assert_eq!(wrap_deg(540.0), 180.0);
        assert_eq!(wrap_deg(-190.0), 170.0);
        assert_eq!(wrap_deg(-819.0), -99.0);
    }
}
