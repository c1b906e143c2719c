//! Measuring fitted behaviour against the truth (paper Table 1), and the report of
//! `crowdfit eval`.

use std::fmt::Write as _;

use crowdfit_traj::{ActionStats, HeadingParams, LocalFrame, NONE, Scene, Vec2};

use crate::context::{CONTEXT_KEYS, CONTEXTS, ContextFrames, ContextSummary, context_summary};
use crate::fit::Targets;
use crate::whom::Whom;

/// Per-file measurements.
#[derive(Debug, Clone)]
pub struct Measured {
    pub label: String,
    pub stats: ActionStats,
    /// Directed frames (talk, point, look left/right) and those with nothing there.
    pub directed_frames: u64,
    pub thin_air_frames: u64,
    /// The same per directed action: (name, directed frames, thin-air frames).
    pub thin_by_action: Vec<(String, u64, u64)>,
    /// Person-frames per stimulus context and action (`crate::context`).
    pub contexts: ContextFrames,
    /// Whom the talk is toward (`crate::whom`), by the scene's groups.
    pub whom: Whom,
}

impl Measured {
    /// Measures `s`; `targets` (per track and frame, what each action is directed at, as
    /// the `target` column holds it) make the thin-air test check the named target.
    pub fn of(label: &str, s: &Scene, targets: Option<&Targets>) -> Self {
        let thin_by_action = thin_air_by_action(s, targets);
        let directed_frames = thin_by_action.iter().map(|x| x.1).sum();
        let thin_air_frames = thin_by_action.iter().map(|x| x.2).sum();
        Self {
            label: label.to_owned(),
            stats: s.action_stats(),
            directed_frames,
            thin_air_frames,
            thin_by_action,
            contexts: ContextFrames::of(s),
            whom: Whom::of(s, targets),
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

    /// The measurements of several files together, as if they were one (actions matched
    /// by name): cross-validation pools its folds' held-out fits this way.
    pub fn pooled(label: &str, parts: &[&Measured]) -> Self {
        let mut actions = crowdfit_traj::ActionSet::new();
        for m in parts {
            for n in m.stats.actions.names() {
                actions.intern(n);
            }
        }
        let mut instances = vec![0u64; actions.len()];
        let mut frames = vec![0u64; actions.len()];
        let (mut directed_frames, mut thin_air_frames) = (0, 0);
        let mut thin_by_action: Vec<(String, u64, u64)> = Vec::new();
        for m in parts {
            for (i, n) in m.stats.actions.names().iter().enumerate() {
                let j = actions.intern(n) as usize;
                instances[j] += m.stats.instances[i];
                frames[j] += m.stats.frames[i];
            }
            directed_frames += m.directed_frames;
            thin_air_frames += m.thin_air_frames;
            for (n, d, t) in &m.thin_by_action {
                match thin_by_action
                    .iter_mut()
                    .find(|x: &&mut (String, u64, u64)| &x.0 == n)
                {
                    Some(x) => {
                        x.1 += d;
                        x.2 += t;
                    }
                    None => thin_by_action.push((n.clone(), *d, *t)),
                }
            }
        }
        Self {
            label: label.to_owned(),
            stats: ActionStats {
                actions,
                instances,
                frames,
            },
            directed_frames,
            thin_air_frames,
            thin_by_action,
            contexts: ContextFrames::pooled(parts.iter().map(|m| &m.contexts)),
            whom: parts.iter().fold(Whom::default(), |a, m| a.plus(&m.whom)),
        }
    }

    pub fn thin_air_rate(&self) -> f64 {
        if self.directed_frames == 0 {
            0.0
        } else {
            self.thin_air_frames as f64 / self.directed_frames as f64
        }
    }
}

/// Action instances (not `none`) per minute of person presence: how busy a crowd is,
/// comparable between crowds of any size and length (0 for a scene without people).
pub fn per_agent_minute(s: &Scene) -> f64 {
    let frames: usize = s.people.iter().map(|t| t.len()).sum();
    if frames == 0 || !(s.fps > 0.0) {
        return 0.0;
    }
    s.action_stats().total_action_instances() as f64 / (frames as f64 / s.fps / 60.0)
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

/// The talking region on one side: |x| in [0.2, 2.5], |y| <= 1.75 (a person there can be
/// talked to); the viewing region for POIs: the region of influence on that side.
fn on_side(l: Vec2, side: f64, person: bool) -> bool {
    let sx = l.x * side;
    let in_ellipse = (l.x / 1.75).powi(2) + (l.y / 3.5).powi(2) <= 1.0;
    if person {
        (0.2..=2.5).contains(&sx) && l.y.abs() <= 1.75
    } else {
        in_ellipse && sx > 0.2
    }
}

/// (directed frames, thin-air frames). A directed frame (talk, point, look left/right) is
/// thin air when what it needs is not on its side within reach: the named target when
/// `targets` names one at that frame, else anyone (a person) or any POI. Sides are judged
/// with the centred heading of the recorded path ([`HeadingParams::centred_track`]), not
/// the fitter's causal heading nor its validity maps, so the test is independent of both.
pub fn thin_air(s: &Scene, targets: Option<&Targets>) -> (u64, u64) {
    thin_air_by_action(s, targets)
        .iter()
        .fold((0, 0), |(d, t), x| (d + x.1, t + x.2))
}

/// [`thin_air`] per directed action: (name, directed frames, thin-air frames), in action
/// id order, for the actions with directed frames.
pub fn thin_air_by_action(s: &Scene, targets: Option<&Targets>) -> Vec<(String, u64, u64)> {
    let hp = HeadingParams::default();
    let need: Vec<Option<(bool, f64)>> = (0..s.actions.len() as u16)
        .map(|a| needs(s.actions.name(a)))
        .collect();
    // Tracks by id; the pieces `ID~k` of a split track under `ID` too.
    let mut by_id: std::collections::HashMap<&str, Vec<usize>> = Default::default();
    for (i, o) in s.people.iter().enumerate() {
        by_id.entry(o.id.as_str()).or_default().push(i);
        if let Some((b, _)) = o.id.split_once('~') {
            by_id.entry(b).or_default().push(i);
        }
    }
    let person_at = |id: &str, f: i64| -> Option<Vec2> {
        by_id.get(id)?.iter().find_map(|&i| {
            let o = &s.people[i];
            o.index_of(f).map(|j| o.positions[j])
        })
    };
    let mut directed = vec![0u64; s.actions.len()];
    let mut thin = vec![0u64; s.actions.len()];
    for (ti, t) in s.people.iter().enumerate() {
        let heads = hp.centred_track(&t.positions, s.fps);
        for (k, &tag) in t.tags.iter().enumerate() {
            if tag == NONE {
                continue;
            }
            let Some((person, side)) = need[tag as usize] else {
                continue;
            };
            directed[tag as usize] += 1;
            let f = t.start_frame + k as i64;
            let frame = LocalFrame::new(t.positions[k], heads[k]);
            let named = targets
                .and_then(|tg| tg.get(ti))
                .and_then(|row| row.get(k))
                .and_then(|x| x.as_deref());
            let found = match named {
                Some(id) => {
                    let at = if person {
                        person_at(id, f)
                    } else {
                        s.pois.iter().find(|p| p.id == id).map(|p| p.pos)
                    };
                    at.is_some_and(|p| on_side(frame.local_from_world(p), side, person))
                }
                None if person => s.people.iter().any(|o| {
                    o.id != t.id
                        && o.index_of(f).is_some_and(|j| {
                            on_side(frame.local_from_world(o.positions[j]), side, true)
                        })
                }),
                None => s
                    .pois
                    .iter()
                    .any(|p| on_side(frame.local_from_world(p.pos), side, false)),
            };
            if !found {
                thin[tag as usize] += 1;
            }
        }
    }
    (0..s.actions.len())
        .filter(|&a| directed[a] > 0)
        .map(|a| (s.actions.name(a as u16).to_owned(), directed[a], thin[a]))
        .collect()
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

/// `v` as one CSV field: quoted when it holds a comma, a quote or a line break.
pub fn csv_field(v: &str) -> String {
    if v.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", v.replace('"', "\"\""))
    } else {
        v.to_owned()
    }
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

impl ReportFormat {
    /// Every format.
    pub const ALL: [ReportFormat; 3] = [ReportFormat::Md, ReportFormat::Csv, ReportFormat::Json];

    /// Its name (`eval --format`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Md => "md",
            Self::Csv => "csv",
            Self::Json => "json",
        }
    }

    /// What it is, in a line.
    pub fn about(self) -> &'static str {
        match self {
            Self::Md => "markdown tables",
            Self::Csv => "CSV",
            Self::Json => "JSON",
        }
    }
}

/// The report text.
pub fn report(
    truth: &Measured,
    fitted: &[Measured],
    format: ReportFormat,
) -> crate::Result<String> {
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
                "| against {} | TV distance | mean length error | thin-air rate | instances fitted/true | context TV |",
                truth.label
            );
            let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|");
            let _ = writeln!(
                s,
                "| {} (itself) | 0.000 | 0.000 | {:.3} | 1.00 | 0.000 |",
                truth.label,
                truth.thin_air_rate()
            );
            for (m, x) in fitted.iter().zip(&sums) {
                let _ = writeln!(
                    s,
                    "| {} | {:.3} | {:.3} | {:.3} | {:.2} | {:.3} |",
                    m.label,
                    x.tv_distance,
                    x.mean_length_error,
                    x.thin_air_rate,
                    x.instance_ratio,
                    x.context.tv
                );
            }
            context_table(&mut s, truth, fitted, &sums);
            whom_table(&mut s, &all);
            let measured: Vec<&String> = names
                .iter()
                .filter(|n| truth.instances(n) >= MIN_INSTANCES_FOR_LENGTH)
                .collect();
            if !measured.is_empty() {
                let _ = writeln!(s);
                let _ = write!(s, "| length error |");
                for m in fitted {
                    let _ = write!(s, " {} |", m.label);
                }
                let _ = writeln!(s);
                let _ = writeln!(s, "|---|{}", "---:|".repeat(fitted.len()));
                for n in measured {
                    let _ = write!(s, "| {n} |");
                    for x in &sums {
                        let _ = write!(s, " {:.3} |", x.length_error(n).unwrap_or(0.0));
                    }
                    let _ = writeln!(s);
                }
            }
        }
        ReportFormat::Csv => {
            // One table: a row per file and action, with the file's scores against the
            // truth on each of its rows (empty for the truth itself).
            let _ = writeln!(
                s,
                "file,action,share_pct,mean_len_frames,instances,tv_distance,mean_length_error,thin_air_rate,instance_ratio,context_tv{},talk_frames,own_group_talk_pct,no_group_talk_pct,reciprocity_pct",
                CONTEXT_KEYS
                    .iter()
                    .map(|k| format!(",frames_{k},none_{k}_pct"))
                    .collect::<String>()
            );
            for (i, m) in all.iter().enumerate() {
                let scores = match i.checked_sub(1).and_then(|k| sums.get(k)) {
                    Some(x) => format!(
                        "{:.6},{:.6},{:.6},{:.6},{:.6}",
                        x.tv_distance,
                        x.mean_length_error,
                        x.thin_air_rate,
                        x.instance_ratio,
                        x.context.tv
                    ),
                    None => ",,,,".to_owned(),
                };
                let none = m.stats.actions.name(NONE);
                let contexts: String = (0..CONTEXTS.len())
                    .map(|c| {
                        format!(
                            ",{},{:.3}",
                            m.contexts.frames(c),
                            100.0 * m.contexts.share(none, c)
                        )
                    })
                    .collect();
                let pct = |x: Option<f64>| x.map_or(String::new(), |v| format!("{:.3}", 100.0 * v));
                let whom = format!(
                    ",{},{},{},{}",
                    m.whom.talk_frames,
                    pct(m.whom.own_share()),
                    pct(m.whom.no_group_share()),
                    pct(m.whom.reciprocity())
                );
                for n in &names {
                    let _ = writeln!(
                        s,
                        "{},{},{:.3},{:.3},{},{scores}{contexts}{whom}",
                        csv_field(&m.label),
                        csv_field(n),
                        100.0 * m.share(n),
                        m.mean_len(n),
                        m.instances(n)
                    );
                }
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
                        "thin_air_by_action": m.thin_by_action.iter().map(|(n, d, t)| serde_json::json!({
                            "action": n, "directed_frames": d, "thin_air_frames": t
                        })).collect::<Vec<_>>(),
                        "actions": names.iter().map(|n| serde_json::json!({
                            "action": n, "share": m.share(n), "mean_len_frames": m.mean_len(n), "instances": m.instances(n)
                        })).collect::<Vec<_>>(),
                        "contexts": CONTEXTS.iter().enumerate().map(|(c, name)| serde_json::json!({
                            "context": name,
                            "frames": m.contexts.frames(c),
                            "frame_shares": m.contexts.by_action.iter().map(|(n, _)| serde_json::json!({
                                "action": n, "share": m.contexts.share(n, c)
                            })).collect::<Vec<_>>(),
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
            s = serde_json::to_string_pretty(&v)
                .map_err(|e| crate::Error::param("--format json", "a serialisable report", e))?;
            s.push('\n');
        }
    }
    Ok(s)
}

/// The markdown table of *whom*: per file, its talk frames, the shares toward the
/// talker's own group and by people in no group (by the truth's groups), and how often
/// the talked-to person talks back. Left out when nobody talks.
fn whom_table(s: &mut String, all: &[&Measured]) {
    if all.iter().all(|m| m.whom.talk_frames == 0) {
        return;
    }
    let pct = |x: Option<f64>| x.map_or("-".to_owned(), |v| format!("{:.1}", 100.0 * v));
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "| whom | talk frames | toward own group % | by people in no group % | answered % |"
    );
    let _ = writeln!(s, "|---|---:|---:|---:|---:|");
    for m in all {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} |",
            m.label,
            m.whom.talk_frames,
            pct(m.whom.own_share()),
            pct(m.whom.no_group_share()),
            pct(m.whom.reciprocity())
        );
    }
}

/// The markdown table of *when*: per stimulus context, its frames, the truth's `none`
/// share and each fit's, with each fit's TV there; then the frame-weighted context TV.
fn context_table(s: &mut String, truth: &Measured, fitted: &[Measured], sums: &[Summary]) {
    if fitted.is_empty() {
        return;
    }
    let _ = writeln!(s);
    let _ = write!(s, "| context | frames | {} none % |", truth.label);
    for m in fitted {
        let _ = write!(s, " {} none % | {} TV |", m.label, m.label);
    }
    let _ = writeln!(s);
    let _ = writeln!(s, "|---|---:|---:|{}", "---:|---:|".repeat(fitted.len()));
    let none = truth.stats.actions.name(NONE);
    for (c, name) in CONTEXTS.iter().enumerate() {
        let frames = truth.contexts.frames(c);
        let _ = write!(
            s,
            "| {name} | {frames} | {:.1} |",
            100.0 * truth.contexts.share(none, c)
        );
        for x in sums {
            let r = &x.context.rows[c];
            let _ = write!(s, " {:.1} | {:.3} |", 100.0 * r.none_fitted, r.tv);
        }
        let _ = writeln!(s);
    }
    let _ = write!(s, "| context TV (frame-weighted) | | |");
    for x in sums {
        let _ = write!(s, " | {:.3} |", x.context.tv);
    }
    let _ = writeln!(s);
}

/// Summary figures of one fitted file against the truth.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Summary {
    pub tv_distance: f64,
    /// Mean of `length_errors`.
    pub mean_length_error: f64,
    pub thin_air_rate: f64,
    /// The fitted thin-air rate over the truth's, on the actions the truth directs (at
    /// most half of its frames of the action are thin air; an action the truth never
    /// does counts as directed), at least 0: the thin air a fit adds.
    #[serde(default)]
    pub thin_air_excess: f64,
    pub instance_ratio: f64,
    /// Per action with at least [`MIN_INSTANCES_FOR_LENGTH`] true instances: |fitted mean
    /// length − true| / true (1 when the fitted file never does the action).
    pub length_errors: Vec<(String, f64)>,
    /// Per-frame action shares within stimulus contexts, against the truth's.
    pub context: ContextSummary,
    /// Whom the fitted talk is toward.
    #[serde(default)]
    pub whom: Whom,
}

/// Actions with fewer true instances have no length error (their mean is noise).
pub const MIN_INSTANCES_FOR_LENGTH: u64 = 5;

impl Summary {
    /// The length error of `action`, if it has one.
    pub fn length_error(&self, action: &str) -> Option<f64> {
        self.length_errors
            .iter()
            .find(|(n, _)| n == action)
            .map(|x| x.1)
    }
}

pub fn summary(truth: &Measured, fitted: &Measured, names: &[String]) -> Summary {
    let tv = 0.5
        * names
            .iter()
            .map(|n| (truth.share(n) - fitted.share(n)).abs())
            .sum::<f64>();
    let length_errors: Vec<(String, f64)> = names
        .iter()
        .filter(|n| truth.instances(n) >= MIN_INSTANCES_FOR_LENGTH)
        .map(|n| {
            let e = if fitted.instances(n) == 0 {
                1.0
            } else {
                (fitted.mean_len(n) - truth.mean_len(n)).abs() / truth.mean_len(n)
            };
            (n.clone(), e)
        })
        .collect();
    let mle = if length_errors.is_empty() {
        0.0
    } else {
        length_errors.iter().map(|x| x.1).sum::<f64>() / length_errors.len() as f64
    };
    let ti = truth.stats.total_action_instances();
    Summary {
        tv_distance: tv,
        mean_length_error: mle,
        thin_air_rate: fitted.thin_air_rate(),
        thin_air_excess: thin_air_excess(truth, fitted),
        instance_ratio: if ti == 0 {
            0.0
        } else {
            fitted.stats.total_action_instances() as f64 / ti as f64
        },
        length_errors,
        context: context_summary(&truth.contexts, &fitted.contexts),
        whom: fitted.whom,
    }
}

/// [`Summary::thin_air_excess`].
fn thin_air_excess(truth: &Measured, fitted: &Measured) -> f64 {
    let directed = |name: &str| {
        truth
            .thin_by_action
            .iter()
            .find(|x| x.0 == name)
            .is_none_or(|x| 2 * x.2 <= x.1)
    };
    let rate = |m: &Measured| {
        let (d, t) = m
            .thin_by_action
            .iter()
            .filter(|x| directed(&x.0))
            .fold((0u64, 0u64), |(d, t), x| (d + x.1, t + x.2));
        if d == 0 { 0.0 } else { t as f64 / d as f64 }
    };
    (rate(fitted) - rate(truth)).max(0.0)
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
        assert_eq!(thin_air(&s, None), (20, 10));
        // Named targets: a talks to b (beside it, fine), b to a (on its right, not left).
        let named: Targets = vec![vec![Some("b".into()); 10], vec![Some("a".into()); 10]];
        assert_eq!(thin_air(&s, Some(&named)), (20, 10));
        // a talking to someone absent is thin air even though b stands on its left.
        let absent: Targets = vec![vec![Some("zz".into()); 10], vec![None; 10]];
        assert_eq!(thin_air(&s, Some(&absent)), (20, 20));
    }
}
