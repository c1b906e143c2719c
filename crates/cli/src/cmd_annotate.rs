//! `crowdfit annotate`: tag any trajectories with a rule annotator.

use std::path::PathBuf;

use anyhow::Result;
use crowdfit_pipeline::annotate::{annotate_file, convention};
use crowdfit_pipeline::params::ImportParams;
use crowdfit_pipeline::traj::PxToM;

fn d() -> ImportParams {
    ImportParams::default()
}

/// Tag trajectories (annotated CSV, UCY .vsp, ETH obsmat.txt) with a rule annotator.
///
/// Conventions (docs/annotators.md): `groups` lets the groups of --groups talk (a
/// human annotation of who walks with whom), with log-normal lengths and sides judged on
/// the centred heading; `abreast` lets anyone who walked beside for a second talk, with
/// exponential and fixed lengths and the causal heading; `plaza` is the plaza scene's own
/// model; `glances` is `groups` with untargeted glances left and right (no target).
/// Every convention also tags look-backs at people closing in from behind, looks at
/// POIs on a side and solo actions (phone, watch, look down) for people with nobody to talk
/// to. The output is annotated CSV with a `target` column.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Input file.
    pub input: PathBuf,
    /// The annotator's convention: groups, abreast, plaza or glances.
    #[arg(long)]
    pub convention: String,
    /// Group file: one group per line, member ids separated by spaces (needed by
    /// `groups`).
    #[arg(long)]
    pub groups: Option<PathBuf>,
    /// Seed of the annotator's random draws.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Frames per second of the scene (CSV), or to resample to (vsp, ETH).
    #[arg(long, default_value_t = d().fps)]
    pub fps: f64,
    /// Pixel-to-metre conversion for .vsp: a preset (trajnet, trajnetpp, px) or four
    /// numbers `ax,bx,ay,by`.
    #[arg(long, default_value = "trajnet", value_parser = PxToM::parse)]
    pub px_to_m: PxToM,
    /// Output CSV.
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(a: Args) -> Result<()> {
    let mut read = vec![("INPUT", a.input.as_path())];
    read.extend(a.groups.as_deref().map(|p| ("--groups", p)));
    let outs = crowdfit_pipeline::inputs::scene_outputs("--out", &a.out, None);
    crowdfit_pipeline::inputs::check_outputs(&read, &crowdfit_pipeline::inputs::named(&outs))?;
    let p = ImportParams {
        fps: a.fps,
        px_to_m: a.px_to_m,
        ..d()
    };
    let c = convention(&a.convention)?;
    let (scene, targets) = annotate_file(&a.input, &p, a.groups.as_deref(), &c, a.seed)?;
    crowdfit_pipeline::inputs::write_scene(&a.out, &scene, Some(&targets))?;
    let st = scene.action_stats();
    crate::say!(
        "annotated {} by the `{}` convention: {}, {} action instances; wrote {}",
        a.input.display(),
        c.name,
        crowdfit_pipeline::count(scene.people.len(), "person", "people"),
        st.total_action_instances(),
        a.out.display()
    );
    Ok(())
}
