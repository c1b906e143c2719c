//! The matrix's tables, CSV, plots and targets.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::{COLUMNS, MatrixReport, Row, Seeds, clearly_below};
use crowdfit_pipeline::Result;
use crowdfit_pipeline::context::{CONTEXT_KEYS, CONTEXTS};
use crowdfit_pipeline::eval::Summary;
use crowdfit_pipeline::tune::{Candidate, objective};

/// One figure of a fit, read from its summary (and its row, for the longest action).
#[derive(Debug, Clone, Copy)]
pub struct Figure {
    /// Column header.
    pub name: &'static str,
    /// CSV column.
    pub key: &'static str,
    /// Decimals in the tables.
    pub decimals: usize,
    pub of: fn(&Row, &Summary) -> f64,
}

/// The figures every table and the CSV report.
pub const FIGURES: [Figure; 8] = [
    Figure {
        name: "TV",
        key: "tv_distance",
        decimals: 3,
        of: |_, s| s.tv_distance,
    },
    Figure {
        name: "context TV",
        key: "context_tv",
        decimals: 3,
        of: |_, s| s.context.tv,
    },
    Figure {
        name: "mean length err",
        key: "mean_length_error",
        decimals: 3,
        of: |_, s| s.mean_length_error,
    },
    Figure {
        name: "longest action's length err",
        key: "longest_length_error",
        decimals: 3,
        of: |r, s| {
            r.longest
                .as_deref()
                .and_then(|a| s.length_error(a))
                .unwrap_or(0.0)
        },
    },
    Figure {
        name: "thin-air",
        key: "thin_air_rate",
        decimals: 3,
        of: |_, s| s.thin_air_rate,
    },
    Figure {
        name: "instances fitted/true",
        key: "instance_ratio",
        decimals: 2,
        of: |_, s| s.instance_ratio,
    },
    Figure {
        name: "worst none gap (points)",
        key: "worst_none_gap_points",
        decimals: 1,
        of: |_, s| 100.0 * s.context.worst_none_gap(),
    },
    Figure {
        name: "objective",
        key: "objective",
        decimals: 2,
        of: |_, s| objective(s),
    },
];

/// `mean ± sd` of a figure over a column's seeds.
fn mean_sd(r: &Row, x: &Seeds, f: &Figure) -> String {
    let g = |s: &Summary| (f.of)(r, s);
    let d = f.decimals;
    if x.runs.len() < 2 {
        format!("{:.d$}", x.mean(g))
    } else {
        format!("{:.d$} ± {:.d$}", x.mean(g), x.sd(g))
    }
}

/// The mean over the seeds of a column's `none` share in context `c`.
fn none_share(x: &Seeds, c: usize) -> f64 {
    x.mean(|s| s.context.rows.get(c).map_or(0.0, |r| r.none_fitted))
}

/// The targets (`docs/results.md`, "Learning when") a row's default graph misses, judged
/// on its means over the seeds: context TV at most 0.7× the better of `prior` and
/// `random-vm`; `none` share within 5 points of the truth's in every context; TV ≤ 0.08;
/// mean length error ≤ 0.15 (rows of ≥ 300 true instances); the longest action's mean
/// length within 20%; thin-air ≤ 1%; instances 0.8–1.25×; and the tuned graph not worse
/// than the default beyond 2 standard errors of the objective.
pub fn verdict(r: &Row) -> Vec<&'static str> {
    let d = r.column("default");
    let ctx = |x: &Seeds| x.mean(|s| s.context.tv);
    let mut miss = Vec::new();
    if ctx(d) > 0.7 * ctx(r.column("prior")).min(ctx(r.column("random-vm"))) {
        miss.push("context TV");
    }
    let truth_rows = d
        .runs
        .first()
        .map(|s| s.context.rows.clone())
        .unwrap_or_default();
    if truth_rows
        .iter()
        .enumerate()
        .any(|(c, t)| t.frames > 0 && (none_share(d, c) - t.none_truth).abs() > 0.05)
    {
        miss.push("none share");
    }
    if d.mean(|s| s.tv_distance) > 0.08 {
        miss.push("TV");
    }
    if r.true_instances >= 300 && d.mean(|s| s.mean_length_error) > 0.15 {
        miss.push("length");
    }
    if d.mean(|s| (FIGURES[3].of)(r, s)) > 0.2 {
        miss.push("longest");
    }
    if d.mean(|s| s.thin_air_rate) > 0.01 {
        miss.push("thin-air");
    }
    if !(0.8..=1.25).contains(&d.mean(|s| s.instance_ratio)) {
        miss.push("instances");
    }
    if clearly_below(d, r.column("tuned"), objective) {
        miss.push("tuned loses");
    }
    miss
}

impl MatrixReport {
    /// Defaults for the worst row: each stage-1 candidate's regret on a row is its
    /// cross-validation objective over the row's best (on the row's training data only);
    /// returns every candidate with its worst regret and the row it is worst on, best first.
    pub fn worst_row_regret(&self) -> Vec<(Candidate, f64, String)> {
        let Some(first) = self.rows.first() else {
            return Vec::new();
        };
        let mut out: Vec<(Candidate, f64, String)> = first
            .cv
            .iter()
            .map(|(c, _)| {
                let mut worst = (0.0_f64, String::new());
                for r in &self.rows {
                    let best =
                        r.cv.iter()
                            .filter_map(|x| x.1)
                            .fold(f64::INFINITY, f64::min);
                    let mine = r.cv.iter().find(|x| x.0 == *c).and_then(|x| x.1);
                    let regret = match mine {
                        Some(m) if best > 0.0 => m / best,
                        Some(_) => 1.0,
                        None => f64::INFINITY,
                    };
                    if regret > worst.0 {
                        worst = (regret, r.name.clone());
                    }
                }
                (c.clone(), worst.0, worst.1)
            })
            .collect();
        out.sort_by(|a, b| a.1.total_cmp(&b.1));
        out
    }

    /// The matrix as markdown.
    pub fn to_markdown(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "Each cell: mean ± standard deviation over {} fitter seeds ({}). A difference \
             between two columns counts only beyond 2 standard errors of the difference \
             (standard error = sd / √{}).\n",
            self.fit_seeds.len(),
            self.fit_seeds
                .iter()
                .map(u64::to_string)
                .collect::<Vec<_>>()
                .join(", "),
            self.fit_seeds.len()
        );
        let _ = write!(s, "| row | column |");
        for f in &FIGURES {
            let _ = write!(s, " {} |", f.name);
        }
        let _ = writeln!(s);
        let _ = writeln!(s, "|---|---|{}", "---:|".repeat(FIGURES.len()));
        for r in &self.rows {
            for (c, x) in COLUMNS.iter().zip(&r.results) {
                let _ = write!(
                    s,
                    "| {} | {c} |",
                    if *c == "default" { r.name.as_str() } else { "" }
                );
                for f in &FIGURES {
                    let _ = write!(s, " {} |", mean_sd(r, x, f));
                }
                let _ = writeln!(s);
            }
        }
        let _ = writeln!(
            s,
            "\n*When*: the share of person-frames in `none` per stimulus context (`docs/results.md`, \
             \"Learning when\"), the truth's and each column's mean over the seeds.\n"
        );
        let shown = ["default", "tuned", "paper", "prior", "random-vm"];
        let _ = write!(s, "| row | context | frames | truth none % |");
        for c in shown {
            let _ = write!(s, " {c} |");
        }
        let _ = writeln!(s);
        let _ = writeln!(s, "|---|---|---:|---:|{}", "---:|".repeat(shown.len()));
        for r in &self.rows {
            let truth = r.results[0]
                .runs
                .first()
                .map(|x| x.context.rows.clone())
                .unwrap_or_default();
            for (c, name) in CONTEXTS.iter().enumerate() {
                let Some(t) = truth.get(c).filter(|t| t.frames > 0) else {
                    continue;
                };
                let _ = write!(
                    s,
                    "| {} | {name} | {} | {:.1} |",
                    if c == 0 { r.name.as_str() } else { "" },
                    t.frames,
                    100.0 * t.none_truth
                );
                for col in shown {
                    let _ = write!(s, " {:.1} |", 100.0 * none_share(r.column(col), c));
                }
                let _ = writeln!(s);
            }
        }
        let _ = writeln!(s);
        let _ = writeln!(
            s,
            "| row | train / test people | true instances | longest action | train tags vs test tags: TV, length err, context TV, worst none gap | tuned choice | tune s | default misses |"
        );
        let _ = writeln!(s, "|---|---:|---:|---|---:|---|---:|---|");
        for r in &self.rows {
            let v = verdict(r);
            let _ = writeln!(
                s,
                "| {} | {} / {} | {} | {} | {:.3}, {:.3}, {:.3}, {:.1} | {} | {:.1} | {} |",
                r.name,
                r.train_people,
                r.test_people,
                r.true_instances,
                r.longest.as_deref().unwrap_or("—"),
                r.reference.tv_distance,
                r.reference.mean_length_error,
                r.reference.context.tv,
                100.0 * r.reference.context.worst_none_gap(),
                r.tuned.label(),
                r.tune_seconds,
                if v.is_empty() {
                    "none".to_owned()
                } else {
                    v.join(", ")
                }
            );
        }
        let _ = writeln!(
            s,
            "\nDo the validity regions travel? Per constrained action, the share of true \
             instance starts that pass the default graph's start test and of true frames under \
             way that pass its keeping test, on the training scene and on the test scene.\n"
        );
        let _ = writeln!(
            s,
            "| row | action | train starts | train start pass % | train keep pass % | test starts | test start pass % | test keep pass % |"
        );
        let _ = writeln!(s, "|---|---|---:|---:|---:|---:|---:|---:|");
        for r in &self.rows {
            for (i, t) in r.travel.iter().enumerate() {
                let _ = writeln!(
                    s,
                    "| {} | {} | {} | {:.1} | {:.1} | {} | {:.1} | {:.1} |",
                    if i == 0 { r.name.as_str() } else { "" },
                    t.action,
                    t.train.starts,
                    100.0 * t.train.start_share(),
                    100.0 * t.train.keep_share(),
                    t.test.starts,
                    100.0 * t.test.start_share(),
                    100.0 * t.test.keep_share(),
                );
            }
        }
        self.whom_table(&mut s);
        for (n, why) in &self.skipped {
            let _ = writeln!(s, "\nSkipped: {n} ({why}).");
        }
        let regret = self.worst_row_regret();
        if !regret.is_empty() {
            let _ = writeln!(
                s,
                "\nDefaults for the worst row: each scoring setting's cross-validation objective on a row's training data over the row's best, at its worst row (lower is better).\n"
            );
            let _ = writeln!(s, "| setting | worst regret | on row |\n|---|---:|---|");
            for (c, r, row) in regret {
                let _ = writeln!(s, "| {} | {r:.2} | {row} |", c.label());
            }
        }
        s
    }

    /// *Whom*, on the rows whose test scene has groups: the share of talk frames toward
    /// the talker's own group, by people in no group, and answered (the one talked to
    /// talking back), for the truth, the training tags, and the default graph with the
    /// groups given and inferred (means ± sd over the seeds).
    fn whom_table(&self, s: &mut String) {
        let rows: Vec<&Row> = self.rows.iter().filter(|r| r.truth_whom.grouped).collect();
        if rows.is_empty() {
            return;
        }
        let _ = writeln!(
            s,
            "\n*Whom*: of the talk frames, the share toward the talker's own group, by people in \
             no group, and answered (%), by the test scene's human groups; `default` is given \
             them, `inferred` infers companions from motion.\n"
        );
        let _ = writeln!(
            s,
            "| row | source | talk frames | toward own group % | by no group % | answered % |"
        );
        let _ = writeln!(s, "|---|---|---:|---:|---:|---:|");
        let pct = |x: Option<f64>| x.map_or("-".to_owned(), |v| format!("{:.1}", 100.0 * v));
        let cell = |x: &Seeds, f: fn(&crowdfit_pipeline::whom::Whom) -> Option<f64>| {
            let v: Vec<f64> = x.runs.iter().filter_map(|r| f(&r.whom)).collect();
            if v.is_empty() {
                return "-".to_owned();
            }
            let n = v.len() as f64;
            let m = v.iter().sum::<f64>() / n;
            let sd = if v.len() > 1 {
                (v.iter().map(|a| (a - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
            } else {
                0.0
            };
            format!("{:.1} ± {:.1}", 100.0 * m, 100.0 * sd)
        };
        for r in rows {
            for (k, (name, w)) in [("truth", &r.truth_whom), ("training tags", &r.train_whom)]
                .into_iter()
                .enumerate()
            {
                let _ = writeln!(
                    s,
                    "| {} | {name} | {} | {} | {} | {} |",
                    if k == 0 { r.name.as_str() } else { "" },
                    w.talk_frames,
                    pct(w.own_share()),
                    pct(w.no_group_share()),
                    pct(w.reciprocity())
                );
            }
            for c in ["default", "inferred", "clocked", "random-vm"] {
                let x = r.column(c);
                let frames = x.mean(|v| v.whom.talk_frames as f64);
                let _ = writeln!(
                    s,
                    "| | {c} | {frames:.0} | {} | {} | {} |",
                    cell(x, crowdfit_pipeline::whom::Whom::own_share),
                    cell(x, crowdfit_pipeline::whom::Whom::no_group_share),
                    cell(x, crowdfit_pipeline::whom::Whom::reciprocity)
                );
            }
        }
    }

    /// One CSV line per matrix row, column and fitter seed.
    pub fn to_csv(&self) -> String {
        let mut s = String::from("row,column,seed");
        for f in &FIGURES {
            let _ = write!(s, ",{}", f.key);
        }
        for k in CONTEXT_KEYS {
            let _ = write!(s, ",frames_{k},truth_none_{k}_pct,none_{k}_pct");
        }
        s.push_str(",talk_frames,own_group_talk,no_group_talk,reciprocity\n");
        for r in &self.rows {
            for (c, x) in COLUMNS.iter().zip(&r.results) {
                for (seed, run) in self.fit_seeds.iter().zip(&x.runs) {
                    let _ = write!(
                        s,
                        "{},{c},{seed}",
                        crowdfit_pipeline::eval::csv_field(&r.name)
                    );
                    for f in &FIGURES {
                        let _ = write!(s, ",{:.6}", (f.of)(r, run));
                    }
                    for row in &run.context.rows {
                        let _ = write!(
                            s,
                            ",{},{:.3},{:.3}",
                            row.frames,
                            100.0 * row.none_truth,
                            100.0 * row.none_fitted
                        );
                    }
                    let opt = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v:.6}"));
                    let _ = writeln!(
                        s,
                        ",{},{},{},{}",
                        run.whom.talk_frames,
                        opt(run.whom.own_share()),
                        opt(run.whom.no_group_share()),
                        opt(run.whom.reciprocity())
                    );
                }
            }
        }
        s
    }
}

/// Writes `matrix.md`, `matrix.csv` and three plots of the means (`matrix_context.png`,
/// `matrix_tv.png`, `matrix_length.png`, each also as SVG) into `dir`.
pub fn write_matrix(r: &MatrixReport, dir: &Path) -> Result<Vec<PathBuf>> {
    let md = dir.join("matrix.md");
    let csv = dir.join("matrix.csv");
    crowdfit_artifact::write_atomic(&md, r.to_markdown().as_bytes())?;
    crowdfit_artifact::write_atomic(&csv, r.to_csv().as_bytes())?;
    let mut out = vec![md, csv];
    if r.rows.is_empty() {
        return Ok(out);
    }
    let names: Vec<String> = r.rows.iter().map(|x| x.short.clone()).collect();
    let plotted = ["default", "tuned", "paper", "prior", "random-vm"];
    for (file, title, f) in [
        (
            "matrix_context.png",
            "Context TV to the held-out truth, per row (mean over seeds; lower is better)",
            &FIGURES[1],
        ),
        (
            "matrix_tv.png",
            "TV distance to the held-out truth, per row (mean over seeds; lower is better)",
            &FIGURES[0],
        ),
        (
            "matrix_length.png",
            "Mean length error against the held-out truth, per row (mean over seeds)",
            &FIGURES[2],
        ),
    ] {
        let series: Vec<(String, Vec<f64>)> = plotted
            .iter()
            .map(|label| {
                (
                    (*label).to_owned(),
                    r.rows
                        .iter()
                        .map(|row| row.column(label).mean(|s| (f.of)(row, s)))
                        .collect(),
                )
            })
            .collect();
        let p = dir.join(file);
        crate::plot::grouped_bars(&p, title, f.name, &names, &series)?;
        out.push(p);
    }
    Ok(out)
}
