//! ETH/EWAP `obsmat.txt`: `frame id pos_x pos_z pos_y v_x v_z v_y`, metres, whitespace
//! separated, annotated every 0.4 s (frame steps of 6 at 15 fps or 10 at 25 fps).
//!
//! The source frame rate is inferred as 2.5 × the median frame step unless given.
//! Observations are resampled to every output frame with a cubic Hermite spline; gaps
//! of more than `max_gap_s` between observations split a track.

use std::collections::BTreeMap;
use std::path::Path;

use crate::csv_io::{bad, stem};
use crate::points::{Sample, Samples, usual_step};
use crate::resample::{Obs, Resampling, tracks_from_obs};
use crate::{Error, ImportReport, Scene, Vec2};

/// Options of the obsmat reader.
#[derive(Debug, Clone, Copy)]
pub struct EthOptions {
    /// Output frame rate.
    pub fps: f64,
    /// Video frame rate of the source; inferred from the frame step when `None`.
    pub source_fps: Option<f64>,
    /// Longer gaps between observations split a track.
    pub max_gap_s: f64,
}

impl Default for EthOptions {
    fn default() -> Self {
        Self {
            fps: 25.0,
            source_fps: None,
            max_gap_s: 1.0,
        }
    }
}

/// Reads an obsmat file.
pub fn read_eth(path: &Path, opts: EthOptions) -> Result<(Scene, ImportReport), Error> {
    let bytes = std::fs::read(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let text = crate::limits::utf8(path, bytes)?;
    read_eth_str(path, &text, opts)
}

/// Reads obsmat text; `path` names the source in errors.
pub fn read_eth_str(
    path: &Path,
    text: &str,
    opts: EthOptions,
) -> Result<(Scene, ImportReport), Error> {
    crate::limits::check_lines(path, text.as_bytes())?;
    let mut rows: BTreeMap<i64, Vec<(f64, Vec2, u64)>> = BTreeMap::new();
    let mut report = ImportReport::default();
    const COLS: [&str; 5] = ["frame", "id", "pos_x", "pos_z", "pos_y"];
    for (i, raw) in text.split('\n').enumerate() {
        let line = i as u64 + 1;
        let l = raw.trim();
        if l.is_empty() {
            continue;
        }
        let v: Vec<&str> = l.split_whitespace().collect();
        if v.len() < 5 {
            return Err(Error::Malformed {
                path: path.to_path_buf(),
                line,
                message: format!(
                    "expected 8 columns `frame id pos_x pos_z pos_y v_x v_z v_y`, found {}",
                    v.len()
                ),
            });
        }
        let mut num = [0.0f64; 5];
        for (k, col) in COLS.iter().enumerate() {
            num[k] = match v[k].parse::<f64>() {
                Ok(x) if x.is_finite() => x,
                _ => return Err(bad(path, line, col, "a finite number", v[k])),
            };
        }
        if num[1].fract() != 0.0 {
            return Err(bad(path, line, "id", "an integer id", v[1]));
        }
        if num[0].fract() != 0.0 || num[0].abs() > crate::resample::MAX_FRAME as f64 {
            return Err(bad(
                path,
                line,
                "frame",
                "a whole frame number within ±2^53",
                v[0],
            ));
        }
        report.rows += 1;
        rows.entry(num[1] as i64)
            .or_default()
            .push((num[0], Vec2::new(num[2], num[4]), line));
    }
    if report.rows == 0 {
        return Err(Error::Empty {
            path: path.to_path_buf(),
            expected: "obsmat rows `frame id pos_x pos_z pos_y v_x v_z v_y`".to_owned(),
        });
    }
    for (id, obs) in rows.iter_mut() {
        obs.sort_by(|a, b| a.0.total_cmp(&b.0));
        for w in obs.windows(2) {
            if w[0].0 == w[1].0 {
                return Err(Error::DuplicateRow {
                    path: path.to_path_buf(),
                    line: w[1].2.max(w[0].2),
                    id: id.to_string(),
                    frame: w[1].0 as i64,
                    first_line: w[1].2.min(w[0].2),
                });
            }
        }
    }
    // The annotation step is the most frequent one (ties: the smallest). A median would
    // let a few far-apart rows stand for it and squash every track.
    let frames: Samples = rows
        .iter()
        .map(|(id, obs)| {
            let s = obs.iter().map(|&(t, pos, line)| Sample {
                t,
                pos,
                line,
                tag: crate::NONE,
            });
            (id.to_string(), s.collect())
        })
        .collect();
    let step = usual_step(&frames).unwrap_or(10.0);
    let source_fps = opts.source_fps.unwrap_or(2.5 * step);
    let scale = opts.fps / source_fps;
    let how = Resampling {
        nominal_step: step * scale,
        max_gap: opts.max_gap_s * opts.fps,
        smooth: true,
    };
    let mut scene = Scene::new(&stem(path), opts.fps);
    if scene.name == "obsmat"
        && let Some(dir) = path.parent().and_then(|d| d.file_name())
    {
        scene.name = dir.to_string_lossy().into_owned();
    }
    for (id, obs) in rows {
        let obs: Vec<Obs> = obs
            .iter()
            .map(|&(f, pos, _)| Obs {
                t: f * scale,
                pos,
                tag: crate::NONE,
                gaze_deg: None,
            })
            .collect();
        let tracks =
            tracks_from_obs(&id.to_string(), &obs, how, &mut report).map_err(|message| {
                Error::Invalid {
                    path: path.to_path_buf(),
                    message,
                }
            })?;
        scene.people.extend(tracks);
    }
    scene.canonicalize();
    Ok((scene, report))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resamples_step_6_at_15fps_to_25fps() {
        let text = "   7.8e+02   1.0e+00   1.0e+00   0.0e+00   2.0e+00   0 0 0\r\n   7.86e+02   1.0e+00   2.0e+00   0.0e+00   2.0e+00 0 0 0\r\n 7.92e+02 1.0 3.0 0.0 2.0 0 0 0\r\n";
        let (s, rep) =
            read_eth_str(Path::new("seq/obsmat.txt"), text, EthOptions::default()).unwrap();
        assert_eq!(s.name, "seq");
        let t = &s.people[0];
        // 780 / 15 fps = 52 s = frame 1300 at 25 fps; steps of 10 output frames.
        assert_eq!(t.start_frame, 1300);
        assert_eq!(t.len(), 21);
        assert!((t.positions[10].x - 2.0).abs() < 1e-9);
        assert_eq!(rep.rows, 3);
        assert_eq!(rep.gaps_interpolated, 0);
    }

    #[test]
    fn nan_is_an_error_with_line() {
        let text = "1 1 0 0 0 0 0 0\n11 1 NaN 0 0 0 0 0\n";
        let e = read_eth_str(Path::new("o.txt"), text, EthOptions::default()).unwrap_err();
        assert_eq!(
            e.to_string(),
            "o.txt:2: column `pos_x`: expected a finite number, found `NaN`"
        );
    }
}
