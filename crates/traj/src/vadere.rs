//! Vadere's `postvis.traj`: a header naming the columns, then one footstep per row,
//! whitespace separated: `pedestrianId simTime endTime-PID1 startX-PID1 startY-PID1
//! endX-PID1 endY-PID1 targetId-PID2`. A person is at (startX, startY) at simTime and at
//! (endX, endY) at endTime, in metres and seconds; positions between are linear.

use std::collections::BTreeMap;
use std::path::Path;

use crate::points::{Sample, Samples, scene_from_samples, usual_step};
use crate::{ActionSet, Error, ImportReport, NONE, Scene, Vec2};

/// Options of the postvis reader.
#[derive(Debug, Clone, Copy)]
pub struct VadereOptions {
    /// Output frame rate.
    pub fps: f64,
    /// Longer gaps between footsteps split a track, seconds.
    pub max_gap_s: f64,
}

impl Default for VadereOptions {
    fn default() -> Self {
        Self {
            fps: 25.0,
            max_gap_s: 2.0,
        }
    }
}

/// Reads a `postvis.traj` file.
pub fn read_vadere(path: &Path, opts: VadereOptions) -> Result<(Scene, ImportReport), Error> {
    let bytes = std::fs::read(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let text = crate::limits::utf8(path, bytes)?;
    read_vadere_str(path, &text, opts)
}

/// The columns a footstep row needs, by the prefix of their header name.
const COLUMNS: [&str; 7] = [
    "pedestrianId",
    "simTime",
    "endTime",
    "startX",
    "startY",
    "endX",
    "endY",
];

/// Reads postvis text; `path` names the source in errors.
pub fn read_vadere_str(
    path: &Path,
    text: &str,
    opts: VadereOptions,
) -> Result<(Scene, ImportReport), Error> {
    crate::limits::check_lines(path, text.as_bytes())?;
    // A UTF-8 byte-order mark, as some editors write, is no content.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = text
        .split('\n')
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let Some((_, header)) = lines.next() else {
        return Err(Error::Empty {
            path: path.to_path_buf(),
            expected: "a postvis.traj header `pedestrianId simTime endTime-PID1 startX-PID1 …`"
                .to_owned(),
        });
    };
    let head: Vec<&str> = header.split_whitespace().collect();
    let mut col = [0usize; 7];
    for (k, name) in COLUMNS.iter().enumerate() {
        col[k] = head
            .iter()
            .position(|h| h.split('-').next() == Some(*name))
            .ok_or_else(|| Error::MissingColumn {
                path: path.to_path_buf(),
                line: 1,
                column: (*name).to_owned(),
                expected: "Vadere's footstep columns `pedestrianId simTime endTime startX \
                           startY endX endY` (postvis.traj of Vadere 1.x and later)"
                    .to_owned(),
                found: header.trim().to_owned(),
            })?;
    }
    let mut report = ImportReport::default();
    let mut samples: Samples = BTreeMap::new();
    for (i, raw) in lines {
        let line = i as u64 + 1;
        let v: Vec<&str> = raw.split_whitespace().collect();
        let mut num = [0.0f64; 7];
        for (k, name) in COLUMNS.iter().enumerate() {
            let s = v.get(col[k]).copied().unwrap_or("");
            num[k] = match s.parse::<f64>() {
                Ok(x) if x.is_finite() => x,
                _ => return Err(crate::csv_io::bad(path, line, name, "a finite number", s)),
            };
        }
        if num[2] < num[1] {
            return Err(crate::csv_io::bad(
                path,
                line,
                "endTime",
                "a time not before simTime",
                &num[2].to_string(),
            ));
        }
        report.rows += 1;
        let list = samples.entry(format!("{}", num[0])).or_default();
        for (t, x, y) in [(num[1], num[3], num[4]), (num[2], num[5], num[6])] {
            list.push(Sample {
                t,
                pos: Vec2::new(x, y),
                line,
                tag: NONE,
            });
        }
    }
    // One footstep ends where the next starts: keep the first sample read at a time. By
    // sorting, not by comparing each footstep with every earlier one (120,000 footsteps of
    // one pedestrian took 17.7 s that way).
    for list in samples.values_mut() {
        let mut seq: Vec<(usize, Sample)> = list.drain(..).enumerate().collect();
        seq.sort_by(|a, b| a.1.t.total_cmp(&b.1.t).then(a.0.cmp(&b.0)));
        let mut run: Option<(f64, usize)> = None;
        let mut kept: Vec<(usize, Sample)> = Vec::with_capacity(seq.len());
        for (i, s) in seq {
            match run {
                Some((t0, k)) if (s.t - t0).abs() < 1e-9 => {
                    if i < kept[k].0 {
                        kept[k] = (i, s);
                    }
                }
                _ => {
                    run = Some((s.t, kept.len()));
                    kept.push((i, s));
                }
            }
        }
        list.extend(kept.into_iter().map(|(_, s)| s));
    }
    if report.rows == 0 {
        return Err(Error::Empty {
            path: path.to_path_buf(),
            expected: "postvis.traj footstep rows".to_owned(),
        });
    }
    let step = usual_step(&samples).unwrap_or(0.4);
    let mut name = crate::csv_io::stem(path);
    if name == "postvis"
        && let Some(dir) = path.parent().and_then(|d| d.file_name())
    {
        name = dir.to_string_lossy().into_owned();
    }
    let scene = scene_from_samples(
        path,
        {
            let mut s = Scene::new(&name, opts.fps);
            s.actions = ActionSet::from_names::<&str>(&[]);
            s
        },
        samples,
        step,
        opts.max_gap_s,
        &mut report,
    )?;
    Ok((scene, report))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn footsteps_become_frames() {
        let text = "pedestrianId simTime endTime-PID1 startX-PID1 startY-PID1 endX-PID1 endY-PID1 targetId-PID2\n\
                    1 0.0 0.4 1.0 2.0 1.5 2.0 4\n\
                    1 0.4 0.8 1.5 2.0 2.0 2.0 4\n\
                    2 0.0 0.5 5.0 5.0 5.0 5.5 3\n";
        let (s, rep) = read_vadere_str(
            Path::new("out/postvis.traj"),
            text,
            VadereOptions::default(),
        )
        .unwrap();
        assert_eq!(rep.rows, 3);
        assert_eq!(s.name, "out");
        let one = s.people.iter().find(|t| t.id == "1").unwrap();
        assert_eq!((one.start_frame, one.len()), (0, 21));
        assert!(
            (one.positions[5].x - 1.25).abs() < 1e-9,
            "{:?}",
            one.positions[5]
        );
        let e = read_vadere_str(
            Path::new("p.traj"),
            "timeStep pedestrianId x y\n1 1 0 0\n",
            VadereOptions::default(),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("simTime") && e.contains("p.traj:1"), "{e}");
    }

    /// Where one footstep ends as the next starts, the sample read first is kept, in any
    /// order of lines (the check once compared every footstep with all earlier ones).
    #[test]
    fn a_shared_time_keeps_the_sample_read_first() {
        let head =
            "pedestrianId simTime endTime-PID1 startX-PID1 startY-PID1 endX-PID1 endY-PID1\n";
        // The second footstep starts at 0.4 from x = 9 (a jump); the first ended there at
        // x = 1.5, and was read first.
        let text = format!("{head}1 0.4 0.8 9.0 2.0 2.0 2.0\n1 0.0 0.4 1.0 2.0 1.5 2.0\n");
        let (s, _) = read_vadere_str(Path::new("v.traj"), &text, VadereOptions::default()).unwrap();
        let t = &s.people[0];
        // Frame 10 is t = 0.4 s: the footstep read first (line 2) started there at x = 9.
        assert!(
            (t.positions[10].x - 9.0).abs() < 1e-9,
            "{:?}",
            t.positions[10]
        );
        assert_eq!(t.len(), 21);
    }
}
