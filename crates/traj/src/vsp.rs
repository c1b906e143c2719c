//! UCY "Crowds by Example" `.vsp` spline files.
//!
//! Line 1 gives the number of splines N; each spline is a count line K followed by K lines
//! `x y frame gaze`. Comments start at `" - "`. Lines end in CRLF. Positions are pixels
//! with the origin at the image centre, x right and y up; frames are 25 fps video frames.
//! Control points are sparse and are resampled to every frame with a cubic Hermite
//! spline. Anything after the N splines (the obstacle section of `students003.vsp`) is
//! skipped and counted. Spline i (1-based) becomes track id `i`.

use std::path::Path;

use crate::csv_io::{bad, stem};
use crate::resample::{Obs, Resampling, tracks_from_obs};
use crate::{Error, ImportReport, Scene, Vec2};

/// An affine pixel-to-metre conversion: `X = ax·x + bx`, `Y = ay·y + by`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PxToM {
    pub ax: f64,
    pub bx: f64,
    pub ay: f64,
    pub by: f64,
}

impl PxToM {
    /// TrajNet (2018) / OpenTraj `students03/H.txt`, applied to raw vsp pixels: the default.
    pub const TRAJNET: Self = Self {
        ax: 0.021_046_51,
        bx: 7.576_763_55,
        ay: 0.023_865_98,
        by: 6.873_402_24,
    };
    /// TrajNet++: scale only, no offset.
    pub const TRAJNETPP: Self = Self {
        ax: 0.0210,
        bx: 0.0,
        ay: 0.0239,
        by: 0.0,
    };
    /// Keep pixels.
    pub const PIXELS: Self = Self {
        ax: 1.0,
        bx: 0.0,
        ay: 1.0,
        by: 0.0,
    };

    /// Names of the presets, for help texts.
    pub const PRESETS: &'static str = "trajnet (default), trajnetpp, px";

    /// A preset name or four numbers `ax,bx,ay,by`.
    pub fn parse(s: &str) -> Result<Self, String> {
        match s {
            "trajnet" => return Ok(Self::TRAJNET),
            "trajnetpp" => return Ok(Self::TRAJNETPP),
            "px" => return Ok(Self::PIXELS),
            _ => {}
        }
        let v: Vec<f64> = s
            .split(',')
            .map(|t| t.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| {
                format!(
                    "expected a preset ({}) or four numbers ax,bx,ay,by, found `{s}`",
                    Self::PRESETS
                )
            })?;
        match v[..] {
            [ax, bx, ay, by] if v.iter().all(|x| x.is_finite()) => Ok(Self { ax, bx, ay, by }),
            _ => Err(format!(
                "expected a preset ({}) or four finite numbers ax,bx,ay,by, found `{s}`",
                Self::PRESETS
            )),
        }
    }

    /// Converts a vsp pixel position.
    pub fn apply(&self, x: f64, y: f64) -> Vec2 {
        Vec2::new(self.ax * x + self.bx, self.ay * y + self.by)
    }
}

/// Options of the vsp reader.
#[derive(Debug, Clone, Copy)]
pub struct VspOptions {
    /// Output frame rate (vsp frames are 25 fps).
    pub fps: f64,
    pub px_to_m: PxToM,
}

impl Default for VspOptions {
    fn default() -> Self {
        Self {
            fps: 25.0,
            px_to_m: PxToM::TRAJNET,
        }
    }
}

const VSP_FPS: f64 = 25.0;

/// Reads a `.vsp` file.
pub fn read_vsp(path: &Path, opts: VspOptions) -> Result<(Scene, ImportReport), Error> {
    let bytes = std::fs::read(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let text = String::from_utf8_lossy(&bytes);
    read_vsp_str(path, &text, opts)
}

fn content(line: &str) -> &str {
    let line = line.trim_end_matches('\r');
    match line.find(" - ") {
        Some(i) => line[..i].trim(),
        None => line.trim(),
    }
}

/// Reads vsp text; `path` names the source in errors.
pub fn read_vsp_str(
    path: &Path,
    text: &str,
    opts: VspOptions,
) -> Result<(Scene, ImportReport), Error> {
    crate::limits::check_lines(path, text.as_bytes())?;
    let mut lines = text
        .split('\n')
        .enumerate()
        .map(|(i, l)| (i as u64 + 1, content(l)));
    let mut next_nonempty = || lines.by_ref().find(|(_, l)| !l.is_empty());
    let Some((line, first)) = next_nonempty() else {
        return Err(Error::Empty {
            path: path.to_path_buf(),
            expected: "a spline count on line 1".to_owned(),
        });
    };
    let n: usize = first
        .split_whitespace()
        .next()
        .and_then(|t| t.parse().ok())
        .ok_or_else(|| bad(path, line, "spline count", "an integer", first))?;
    let mut report = ImportReport::default();
    let mut scene = Scene::new(&stem(path), opts.fps);
    let how = Resampling {
        nominal_step: f64::INFINITY,
        max_gap: f64::INFINITY,
        smooth: true,
    };
    for s in 0..n {
        // At an early end, name the last line of the file.
        let (line, count_line) = next_nonempty().ok_or_else(|| Error::Malformed {
            path: path.to_path_buf(),
            line: text.trim_end().split('\n').count() as u64,
            message: format!("file ends after {s} of {n} splines"),
        })?;
        let k: usize = count_line
            .split_whitespace()
            .next()
            .and_then(|t| t.parse().ok())
            .ok_or_else(|| bad(path, line, "control point count", "an integer", count_line))?;
        // The count is the file's word: reserve no more than a real spline has.
        let mut obs: Vec<Obs> = Vec::with_capacity(k.min(1024));
        for _ in 0..k {
            let (line, l) = next_nonempty().ok_or_else(|| Error::Malformed {
                path: path.to_path_buf(),
                line,
                message: format!("spline {} ends before its {k} control points", s + 1),
            })?;
            let v: Vec<&str> = l.split_whitespace().collect();
            if v.len() < 4 {
                return Err(Error::Malformed {
                    path: path.to_path_buf(),
                    line,
                    message: format!("expected `x y frame gaze`, found `{l}`"),
                });
            }
            let num = |i: usize, col: &str| -> Result<f64, Error> {
                match v[i].parse::<f64>() {
                    Ok(x) if x.is_finite() => Ok(x),
                    _ => Err(bad(path, line, col, "a finite number", v[i])),
                }
            };
            let (x, y, frame, gaze) = (
                num(0, "x")?,
                num(1, "y")?,
                num(2, "frame")?,
                num(3, "gaze")?,
            );
            if frame.fract() != 0.0 || frame.abs() > crate::resample::MAX_FRAME as f64 {
                return Err(bad(
                    path,
                    line,
                    "frame",
                    "a whole frame number within ±2^53",
                    v[2],
                ));
            }
            if let Some(prev) = obs.last()
                && frame * opts.fps / VSP_FPS <= prev.t
            {
                return Err(bad(
                    path,
                    line,
                    "frame",
                    "frames strictly increasing within a spline",
                    v[2],
                ));
            }
            report.rows += 1;
            obs.push(Obs {
                t: frame * opts.fps / VSP_FPS,
                pos: opts.px_to_m.apply(x, y),
                tag: crate::NONE,
                gaze_deg: Some(gaze),
            });
        }
        let tracks =
            tracks_from_obs(&(s + 1).to_string(), &obs, how, &mut report).map_err(|message| {
                Error::Invalid {
                    path: path.to_path_buf(),
                    message,
                }
            })?;
        scene.people.extend(tracks);
    }
    report.lines_skipped = lines.filter(|(_, l)| !l.is_empty()).count() as u64;
    scene.canonicalize();
    Ok((scene, report))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_comments_crlf_and_skips_trailing_section() {
        let text = "2 - the number of splines\r\n2 - Num of control points\r\n0.0 0.0 0 90.0 - (2D point, m_id)\r\n10.0 0.0 10 450.0 - (2D point, m_id)\r\n2\r\n-18.5 -3.8 5 148.6\r\n-17.5 -3.8 7 148.6\r\n1 - number of line obstacles\r\n1 2 3 4 0 - left(x,y) right(x,y), type\r\n136.0 -270.0 (center)\r\n";
        let (s, rep) = read_vsp_str(
            Path::new("t.vsp"),
            text,
            VspOptions {
                fps: 25.0,
                px_to_m: PxToM::PIXELS,
            },
        )
        .unwrap();
        assert_eq!(s.people.len(), 2);
        assert_eq!(s.people[0].id, "1");
        assert_eq!(s.people[0].len(), 11);
        assert!((s.people[0].positions[10].x - 10.0).abs() < 1e-9);
        let g = s.people[0].gaze_deg.as_ref().unwrap();
        assert_eq!(g[10], 90.0); // 450 wrapped
        assert_eq!(rep.rows, 4);
        assert_eq!(rep.lines_skipped, 3);
    }

    #[test]
    fn bad_number_names_line() {
        let text = "1\n1\n0.0 abc 0 0\n";
        let e = read_vsp_str(Path::new("t.vsp"), text, VspOptions::default()).unwrap_err();
        assert_eq!(
            e.to_string(),
            "t.vsp:3: column `y`: expected a finite number, found `abc`"
        );
    }

    #[test]
    fn px_to_m_parses_presets_and_affine() {
        assert_eq!(PxToM::parse("trajnet").unwrap(), PxToM::TRAJNET);
        let a = PxToM::parse("0.5,1,2,-3").unwrap();
        assert_eq!(a.apply(2.0, 1.0), Vec2::new(2.0, -1.0));
        assert!(PxToM::parse("1,2,3").is_err());
        assert!(PxToM::parse("nan,0,1,0").is_err());
    }
}
