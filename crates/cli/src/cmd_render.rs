//! `crowdfit render`: pictures of artifacts.

use std::path::PathBuf;

use anyhow::Result;
use crowdfit_pipeline::artifact::Artifact;
use crowdfit_pipeline::maps::MapsBody;
use crowdfit_pipeline::runtime::build::GraphParts;

/// Draw pictures of artifacts.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    pub what: What,
}

#[derive(Debug, clap::Subcommand)]
pub enum What {
    /// One PNG per action and stimulus type, in the style of the paper's Figures 5 and 6:
    /// the stimuli map as a heat map over the region of influence (white = no influence,
    /// red = most, with a colour bar), the subject as an arrow at the centre pointing along
    /// its heading (up), the region's ellipse in grey, the validity circles in blue and a
    /// 1 m scale.
    Maps {
        /// Maps artifact made by `crowdfit maps`, or a graph (which holds its maps).
        maps: PathBuf,
        /// Output folder (created if needed).
        #[arg(long)]
        out: PathBuf,
        /// Pixels per map cell.
        #[arg(long, default_value_t = 1)]
        scale: usize,
    },
    /// One self-contained HTML file that plays tagged trajectories in the browser (no
    /// network, no server): agents as oriented markers coloured by action, POIs, lines to
    /// what each action is directed at, play/pause, a frame slider, speed, keyboard
    /// control (space, arrows). Several tagged files of the same tracks play side by side
    /// in sync (a fit against the truth or a baseline, say). Clicking an agent shows its
    /// action, how long it has lasted and its region of influence; with --graph, its
    /// action's validity region; with --explain, why its last decision went as it did.
    Viewer {
        /// Annotated CSV files of the same tracks (fits, truth; .vsp and obsmat work too).
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Output HTML file.
        #[arg(long)]
        out: PathBuf,
        /// Graph the files were fitted with: draws validity regions.
        #[arg(long)]
        graph: Option<PathBuf>,
        /// JSON lines of `crowdfit fit --explain`, for the first file's fit.
        #[arg(long, value_name = "FILE")]
        explain: Option<PathBuf>,
        /// Panel headings, comma-separated, one per file (default: the file names).
        #[arg(long, value_delimiter = ',', value_name = "A,B,...")]
        labels: Vec<String>,
        /// Frames per second of the files (default: the graph's, or 25).
        #[arg(long)]
        fps: Option<f64>,
        /// The page's title.
        #[arg(long)]
        title: Option<String>,
    },
}

pub fn run(a: Args) -> Result<()> {
    match a.what {
        What::Maps { maps, out, scale } => {
            crowdfit_pipeline::inputs::check_outputs(&[("MAPS", &maps)], &[("--out", &out)])?;
            let kind = crowdfit_pipeline::artifact::read_header(&maps)?.kind_name();
            let files = if kind == Some("graph") {
                let g = crowdfit_pipeline::runtime::Graph::load(&maps)?;
                crowdfit_lab::render::render_maps(g.maps(), &out, scale)?
            } else {
                let m: Artifact<MapsBody> = crowdfit_pipeline::artifact::read(&maps)?;
                crowdfit_lab::render::render_maps(&m.body.maps, &out, scale)?
            };
            crate::say!("wrote {} images to {}", files.len(), out.display());
            Ok(())
        }
        What::Viewer {
            files,
            out,
            graph,
            explain,
            labels,
            fps,
            title,
        } => {
            if !labels.is_empty() && labels.len() != files.len() {
                anyhow::bail!(
                    "--labels gives {} headings for {} files; give one per file",
                    labels.len(),
                    files.len()
                );
            }
            if let Some(f) = fps
                && !(f > 0.0 && f.is_finite())
            {
                anyhow::bail!("--fps must be a positive number of frames per second, found {f}");
            }
            let inputs = crowdfit_lab::viewer::ViewerInputs {
                files,
                labels,
                graph,
                explain,
                fps,
                title,
            };
            let st = crowdfit_lab::viewer::write_viewer(&inputs, &out)?;
            crate::say!(
                "wrote {} ({:.1} MB): {} over {} frames, {}; open it in a browser",
                out.display(),
                st.bytes as f64 / 1e6,
                crowdfit_pipeline::count(st.people, "person", "people"),
                st.frames,
                crowdfit_pipeline::count(st.panels, "panel", "panels")
            );
            Ok(())
        }
    }
}
