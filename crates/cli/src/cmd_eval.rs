//! `crowdfit eval`: the Table 1 comparison of fitted files against the truth.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{Result, bail};

use crate::eval::{Measured, Summary, actions, summary};
use crate::inputs::{ReadOptions, load_scene};

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    Md,
    Csv,
    Json,
}

/// Compare fitted actions with the true ones (the paper's Table 1).
///
/// Per action: share of action instances (%) and mean length (frames) in the truth and in
/// each fitted file; then the total-variation distance between the frequency
/// distributions, the mean relative error of mean lengths (actions with at least 5 true
/// instances), the thin-air rate (directed frames — talk, point, look left/right — with
/// nobody or no POI on that side) and the ratio of fitted to true action instances.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The annotated truth.
    #[arg(long)]
    pub truth: PathBuf,
    /// Fitted files (one column group each), e.g. one per method.
    #[arg(long, required = true, num_args = 1..)]
    pub fitted: Vec<PathBuf>,
    /// Column labels for the fitted files [default: their file stems].
    #[arg(long, value_delimiter = ',')]
    pub labels: Vec<String>,
    #[arg(long, value_enum, default_value_t = Format::Md)]
    pub format: Format,
}

/// The report text.
pub fn report(truth: &Measured, fitted: &[Measured], format: Format) -> String {
    let all: Vec<&Measured> = std::iter::once(truth).chain(fitted.iter()).collect();
    let names = actions(&all);
    let sums: Vec<Summary> = fitted.iter().map(|f| summary(truth, f, &names)).collect();
    let mut s = String::new();
    match format {
        Format::Md => {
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
        Format::Csv => {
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
        Format::Json => {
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
            s = serde_json::to_string_pretty(&v).unwrap_or_default();
            s.push('\n');
        }
    }
    s
}

pub fn run(a: Args) -> Result<()> {
    if !a.labels.is_empty() && a.labels.len() != a.fitted.len() {
        bail!(
            "--labels has {} names for {} fitted files",
            a.labels.len(),
            a.fitted.len()
        );
    }
    let label = |p: &PathBuf| {
        p.file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default()
    };
    let opts = ReadOptions::default();
    let truth = Measured::of("truth", &load_scene(&a.truth, &opts)?.scene);
    let mut fitted = Vec::new();
    for (i, f) in a.fitted.iter().enumerate() {
        let name = a.labels.get(i).cloned().unwrap_or_else(|| label(f));
        fitted.push(Measured::of(&name, &load_scene(f, &opts)?.scene));
    }
    print!("{}", report(&truth, &fitted, a.format));
    Ok(())
}
