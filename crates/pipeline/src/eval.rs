//! Measuring fitted behaviour against the truth (paper Table 1), and the report of
//! `crowdfit eval`.

use std::fmt::Write as _;

use crowdfit_traj::{ActionStats, HeadingParams, LocalFrame, NONE, Scene, Vec2};

/// Per-file measurements.
#[derive(Debug, Clone)]
pub struct Measured {
    pub label: String,
    pub stats: ActionStats,
    /// Directed frames (talk, point, look left/right) and those with nothing there.
    pub directed_frames: u64,
    pub thin_air_frames: u64,
}

impl Measured {
    pub fn of(label: &str, s: &Scene) -> Self {
        let (directed_frames, thin_air_frames) = thin_air(s);
        Self {
            label: label.to_owned(),
            stats: s.action_stats(),
            directed_frames,
            thin_air_frames,
        }
    }

    pub fn share(&self, action: &str) -> f64 {
        self.stats
            .actions
            .id(action)
            .map_or(0.0, |a| self.stats.share(a))
    }

    pub fn mean_len(&self, action: &str) -> f64 {
        self.stats
            .actions
            .id(action)
            .map_or(0.0, |a| self.stats.mean_len(a))
    }

    pub fn instances(&self, action: &str) -> u64 {
        self.stats
            .actions
            .id(action)
            .map_or(0, |a| self.stats.instances[a as usize])
    }

    pub fn thin_air_rate(&self) -> f64 {
        if self.directed_frames == 0 {
            0.0
        } else {
            self.thin_air_frames as f64 / self.directed_frames as f64
        }
    }
}

/// What a directed action needs, by name: (needs a person, side) or (needs a POI, side).
fn needs(name: &str) -> Option<(bool, f64)> {
    match name {
        "talk_left" => Some((true, -1.0)),
        "talk_right" => Some((true, 1.0)),
        "point_left" | "look_left" => Some((false, -1.0)),
        "point_right" | "look_right" => Some((false, 1.0)),
        _ => None,
    }
}

/// The talking region on one side: |x| in [0.2, 1.75], |y| <= 1.5 (a person there can be
/// talked to); the viewing region for POIs: the region of influence on that side.
fn on_side(l: Vec2, side: f64, person: bool) -> bool {
    let sx = l.x * side;
    let in_ellipse = (l.x / 1.75).powi(2) + (l.y / 3.5).powi(2) <= 1.0;
    if person {
        (0.2..=1.75).contains(&sx) && l.y.abs() <= 1.5
    } else {
        in_ellipse && sx > 0.2
    }
}

/// (directed frames, frames with nobody / no POI on the needed side).
pub fn thin_air(s: &Scene) -> (u64, u64) {
    let hp = HeadingParams::default();
    let need: Vec<Option<(bool, f64)>> = (0..s.actions.len() as u16)
        .map(|a| needs(s.actions.name(a)))
        .collect();
    let (mut directed, mut thin) = (0, 0);
    for t in &s.people {
        let heads = hp.track(&t.positions, s.fps);
        for (k, &tag) in t.tags.iter().enumerate() {
            if tag == NONE {
                continue;
            }
            let Some((person, side)) = need[tag as usize] else {
                continue;
            };
            directed += 1;
            let f = t.start_frame + k as i64;
            let frame = LocalFrame::new(t.positions[k], heads[k]);
            let found = if person {
                s.people.iter().any(|o| {
                    o.id != t.id
                        && o.index_of(f).is_some_and(|j| {
                            on_side(frame.local_from_world(o.positions[j]), side, true)
                        })
                })
            } else {
                s.pois
                    .iter()
                    .any(|p| on_side(frame.local_from_world(p.pos), side, false))
            };
            if !found {
                thin += 1;
            }
        }
    }
    (directed, thin)
}

/// The actions of a table: the truth's, then any only the fitted have, paper order first.
pub fn actions(all: &[&Measured]) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for m in all {
        for n in m.stats.actions.names().iter().skip(1) {
            if !names.contains(n) {
                names.push(n.clone());
            }
        }
    }
    let paper = |n: &str| {
        crowdfit_traj::PAPER_ACTIONS
            .iter()
            .position(|p| *p == n)
            .unwrap_or(99)
    };
    names.sort_by_key(|n| (paper(n), n.clone()));
    names
}

/// How `eval` writes its report.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReportFormat {
    /// Markdown tables.
    Md,
    /// CSV.
    Csv,
    /// JSON.
    Json,
}

/// The report text.
pub fn report(truth: &Measured, fitted: &[Measured], format: ReportFormat) -> String {
    let all: Vec<&Measured> = std::iter::once(truth).chain(fitted.iter()).collect();
    let names = actions(&all);
    let sums: Vec<Summary> = fitted.iter().map(|f| summary(truth, f, &names)).collect();
    let mut s = String::new();
    match format {
        ReportFormat::Md => {
            let _ = write!(s, "| action |");
            for m in &all {
                let _ = write!(s, " {} % | {} len |", m.label, m.label);
            }
            let _ = writeln!(s);
            let _ = writeln!(s, "|---|{}", "---:|---:|".repeat(all.len()));
            for n in &names {
                let _ = write!(s, "| {n} |");
                for m in &all {
                    let _ = write!(s, " {:.1} | {:.0} |", 100.0 * m.share(n), m.mean_len(n));
                }
                let _ = writeln!(s);
            }
            let _ = write!(s, "| instances |");
            for m in &all {
                let _ = write!(s, " {} | |", m.stats.total_action_instances());
            }
            let _ = writeln!(s);
            let _ = writeln!(s);
            let _ = writeln!(
                s,
                "| against {} | TV distance | mean length error | thin-air rate | instances fitted/true |",
                truth.label
            );
            let _ = writeln!(s, "|---|---:|---:|---:|---:|");
            let _ = writeln!(
                s,
                "| {} (itself) | 0.000 | 0.000 | {:.3} | 1.00 |",
                truth.label,
                truth.thin_air_rate()
            );
            for (m, x) in fitted.iter().zip(&sums) {
                let _ = writeln!(
                    s,
                    "| {} | {:.3} | {:.3} | {:.3} | {:.2} |",
                    m.label, x.tv_distance, x.mean_length_error, x.thin_air_rate, x.instance_ratio
                );
            }
        }
        ReportFormat::Csv => {
            let _ = writeln!(s, "file,action,share_pct,mean_len_frames,instances");
            for m in &all {
                for n in &names {
                    let _ = writeln!(
                        s,
                        "{},{n},{:.3},{:.3},{}",
                        m.label,
                        100.0 * m.share(n),
                        m.mean_len(n),
                        m.instances(n)
                    );
                }
            }
            let _ = writeln!(s);
            let _ = writeln!(
                s,
                "file,tv_distance,mean_length_error,thin_air_rate,instance_ratio"
            );
            for (m, x) in fitted.iter().zip(&sums) {
                let _ = writeln!(
                    s,
                    "{},{:.6},{:.6},{:.6},{:.6}",
                    m.label, x.tv_distance, x.mean_length_error, x.thin_air_rate, x.instance_ratio
                );
            }
        }
        ReportFormat::Json => {
            let files: Vec<serde_json::Value> = all
                .iter()
                .map(|m| {
                    serde_json::json!({
                        "label": m.label,
                        "instances": m.stats.total_action_instances(),
                        "thin_air_rate": m.thin_air_rate(),
                        "actions": names.iter().map(|n| serde_json::json!({
                            "action": n, "share": m.share(n), "mean_len_frames": m.mean_len(n), "instances": m.instances(n)
                        })).collect::<Vec<_>>(),
                    })
                })
                .collect();
            let summaries: Vec<serde_json::Value> = fitted
                .iter()
                .zip(&sums)
                .map(|(m, x)| serde_json::json!({"label": m.label, "summary": x}))
                .collect();
            let v = serde_json::json!({"truth": truth.label, "files": files, "against_truth": summaries});
            // A JSON value always serialises.
            s = serde_json::to_string_pretty(&v)
                .unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"));
            s.push('\n');
        }
    }
    s
}

/// Summary figures of one fitted file against the truth.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct Summary {
    pub tv_distance: f64,
    pub mean_length_error: f64,
    pub thin_air_rate: f64,
    pub instance_ratio: f64,
}

pub fn summary(truth: &Measured, fitted: &Measured, names: &[String]) -> Summary {
    let tv = 0.5
        * names
            .iter()
            .map(|n| (truth.share(n) - fitted.share(n)).abs())
            .sum::<f64>();
    let errs: Vec<f64> = names
        .iter()
        .filter(|n| truth.instances(n) >= 5)
        .map(|n| (fitted.mean_len(n) - truth.mean_len(n)).abs() / truth.mean_len(n))
        .collect();
    let mle = if errs.is_empty() {
        0.0
    } else {
        errs.iter().sum::<f64>() / errs.len() as f64
    };
    let ti = truth.stats.total_action_instances();
    Summary {
        tv_distance: tv,
        mean_length_error: mle,
        thin_air_rate: fitted.thin_air_rate(),
        instance_ratio: if ti == 0 {
            0.0
        } else {
            fitted.stats.total_action_instances() as f64 / ti as f64
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crowdfit_traj::{ActionSet, Track};

    #[test]
    fn thin_air_counts_talk_without_anyone_beside() {
        let mut s = Scene::new("t", 25.0);
        s.actions = ActionSet::from_names(&["talk_left"]);
        let walk = |id: &str, y: f64, tag: u16| Track {
            id: id.into(),
            start_frame: 0,
            positions: (0..10).map(|i| Vec2::new(0.05 * i as f64, y)).collect(),
            tags: vec![tag; 10],
            gaze_deg: None,
        };
        s.people.push(walk("a", 0.0, 1)); // talks left; b is on its left (+y when walking +x)
        s.people.push(walk("b", 0.8, 1)); // talks left; nobody on its left
        assert_eq!(thin_air(&s), (20, 10));
    }
}
