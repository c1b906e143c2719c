//! `crowdfit companions`: groups inferred from motion, and how well they match human ones.

use std::path::PathBuf;

use anyhow::Result;
use crowdfit_pipeline::inputs::{check_outputs, load_scene};
use crowdfit_pipeline::params::ImportParams;
use crowdfit_pipeline::traj::DetectorParams;

/// Infer who walks together from trajectories alone, as the fitter does for a host that
/// has no groups.
///
/// Two people are companions once they have been at most --near-m apart, at velocities
/// at most --speed-diff-mps apart, for --together-s seconds (docs/method.md,
/// "Companions"). Writes the groups (the connected companions) in the ETH/UCY group
/// format that --groups reads; with --truth, scores the inferred pairs against a human
/// group annotation: precision, recall and F1 over the pairs present together.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Trajectories: any input format.
    pub input: PathBuf,
    /// Human groups to score against (one group per line, ids separated by spaces).
    #[arg(long, value_name = "FILE")]
    pub truth: Option<PathBuf>,
    /// Write the inferred groups here (one group per line).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Together: at most this far apart, metres.
    #[arg(long, default_value_t = DetectorParams::default().near_m)]
    pub near_m: f64,
    /// Together: velocities at most this far apart, m/s.
    #[arg(long, default_value_t = DetectorParams::default().speed_diff_mps)]
    pub speed_diff_mps: f64,
    /// Companions after this long together, seconds.
    #[arg(long, default_value_t = DetectorParams::default().together_s)]
    pub together_s: f64,
    /// Velocities are measured over this many seconds.
    #[arg(long, default_value_t = DetectorParams::default().velocity_s)]
    pub velocity_s: f64,
    /// Below this speed, m/s, a person stands: a pair's clock then holds.
    #[arg(long, default_value_t = DetectorParams::default().moving_mps)]
    pub moving_mps: f64,
    /// Frames per second of a CSV input.
    #[arg(long, default_value_t = 25.0)]
    pub fps: f64,
}

pub fn run(a: Args) -> Result<()> {
    if let Some(out) = &a.out {
        let mut read = vec![("INPUT", a.input.as_path())];
        read.extend(a.truth.as_deref().map(|p| ("--truth", p)));
        check_outputs(&read, &[("--out", out)])?;
    }
    let p = DetectorParams {
        near_m: a.near_m,
        speed_diff_mps: a.speed_diff_mps,
        together_s: a.together_s,
        velocity_s: a.velocity_s,
        moving_mps: a.moving_mps,
        ..DetectorParams::default()
    };
    p.validate().map_err(anyhow::Error::msg)?;
    let read = ImportParams {
        fps: a.fps,
        ..ImportParams::default()
    };
    let scene = load_scene(&a.input, &read, a.truth.as_deref())?.scene;
    let groups = crowdfit_pipeline::whom::inferred_groups(&scene, &p);
    let members: usize = groups.iter().map(Vec::len).sum();
    let mut line = format!(
        "{}: {} inferred ({} people)",
        a.input.display(),
        crowdfit_pipeline::count(groups.len(), "group", "groups"),
        members
    );
    if let Some(t) = &a.truth {
        let sc = crowdfit_pipeline::traj::companions::score_pairs(&scene, &p);
        line.push_str(&format!(
            "; against {}: {} true pairs, {} inferred, precision {:.3}, recall {:.3}, F1 {:.3}",
            t.display(),
            sc.true_pairs,
            sc.inferred,
            sc.precision(),
            sc.recall(),
            sc.f1()
        ));
    }
    println!("{line}");
    if let Some(out) = &a.out {
        let text: String = groups.iter().map(|g| g.join(" ") + "\n").collect();
        crowdfit_pipeline::artifact::write_atomic(out, text.as_bytes())?;
        crate::say!("companions: wrote {}", out.display());
    }
    Ok(())
}
