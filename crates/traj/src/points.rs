//! Scenes from timed position samples, as simulators and data sets write them (JuPedSim,
//! TrajNet++, Vadere): one person's samples at times in seconds become a track at the
//! output frame rate, linearly between samples, split at long gaps.

use std::collections::BTreeMap;
use std::path::Path;

use crate::resample::{Obs, Resampling, tracks_from_obs};
use crate::{Error, ImportReport, Scene, Vec2};

/// One sample: time in seconds, position in metres, the line (or row) it was read from,
/// and its action (an id of the scene's action set; `NONE` for formats without actions).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Sample {
    pub t: f64,
    pub pos: Vec2,
    pub line: u64,
    pub tag: u16,
}

/// Each person's samples, by id.
pub(crate) type Samples = BTreeMap<String, Vec<Sample>>;

/// Fills `scene` (named, with its frame rate and action set) with tracks from `samples`. `step_s` is the format's normal
/// sampling interval (a longer one is reported as a gap); gaps over `max_gap_s` split a
/// track. Two samples of one person at one time are an error naming both lines.
pub(crate) fn scene_from_samples(
    path: &Path,
    mut scene: Scene,
    samples: Samples,
    step_s: f64,
    max_gap_s: f64,
    report: &mut ImportReport,
) -> Result<Scene, Error> {
    let fps = scene.fps;
    let how = Resampling {
        nominal_step: step_s * fps,
        max_gap: max_gap_s.max(step_s) * fps * (1.0 + 1e-9),
        smooth: false,
    };
    for (id, mut obs) in samples {
        obs.sort_by(|a, b| a.t.total_cmp(&b.t).then(a.line.cmp(&b.line)));
        if let Some(w) = obs.windows(2).find(|w| (w[1].t - w[0].t).abs() < 1e-9) {
            return Err(Error::DuplicateRow {
                path: path.to_path_buf(),
                line: w[1].line.max(w[0].line),
                id,
                frame: (w[1].t * fps).round() as i64,
                first_line: w[1].line.min(w[0].line),
            });
        }
        let obs: Vec<Obs> = obs
            .iter()
            .map(|o| Obs {
                // Times on a frame land on it exactly, whatever the rounding of t × fps.
                t: (o.t * fps * 1e6).round() / 1e6,
                pos: o.pos,
                tag: o.tag,
                gaze_deg: None,
            })
            .collect();
        let tracks = tracks_from_obs(&id, &obs, how, report).map_err(|message| Error::Invalid {
            path: path.to_path_buf(),
            message,
        })?;
        scene.people.extend(tracks);
    }
    scene.canonicalize();
    Ok(scene)
}

/// The most frequent positive step between consecutive samples of a person (ties: the
/// smallest), in the samples' own unit; `None` with fewer than two samples.
pub(crate) fn usual_step(samples: &Samples) -> Option<f64> {
    let mut counts: BTreeMap<i64, usize> = BTreeMap::new();
    for obs in samples.values() {
        let mut t: Vec<f64> = obs.iter().map(|o| o.t).collect();
        t.sort_by(f64::total_cmp);
        for w in t.windows(2) {
            let d = w[1] - w[0];
            if d > 0.0 {
                // Microsecond bins, so float noise does not split one step into many.
                *counts.entry((d * 1e6).round() as i64).or_default() += 1;
            }
        }
    }
    counts
        .iter()
        .max_by(|a, b| a.1.cmp(b.1).then(b.0.cmp(a.0)))
        .map(|(s, _)| *s as f64 / 1e6)
}
