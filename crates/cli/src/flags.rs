//! The stage flags shared by the stage commands and `preprocess`: each flag's default is
//! read from the pipeline's parameter structs, the one place defaults are written.

use crowdfit_pipeline::extract::{ExtractParams, Region};
use crowdfit_pipeline::maps::MapParams;
use std::path::PathBuf;

use crowdfit_pipeline::inputs::PixelFiles;
use crowdfit_pipeline::params::{
    ClusterOptions, ExtractOptions, PixelParams, PreprocessOptions, Similarity, WeightSource,
    parse_assignments,
};
use crowdfit_pipeline::runtime::build::GraphParams;
use crowdfit_pipeline::runtime::{TimingMode, TimingParams};
use crowdfit_pipeline::traj::HeadingParams;
use crowdfit_pipeline::tune::{TuneGrid, TuneOptions};

fn ex() -> ExtractOptions {
    ExtractOptions::default()
}
fn mp() -> MapParams {
    MapParams::default()
}
fn cl() -> ClusterOptions {
    ClusterOptions::default()
}
fn gr() -> GraphParams {
    GraphParams::default()
}

/// Example-extraction parameters.
#[derive(Debug, Clone, clap::Args)]
pub struct ExtractFlags {
    /// Horizon Δ in frames: an example's transition is (tag at t, tag at t+Δ).
    #[arg(long, default_value_t = ex().extract.delta_frames)]
    pub delta_frames: u32,
    /// History δ in frames: trajectories cover [t-δ, t].
    #[arg(long, default_value_t = ex().extract.history_frames)]
    pub history_frames: u32,
    /// Sample the history every this many frames (t included).
    #[arg(long, default_value_t = ex().extract.stride_frames)]
    pub stride_frames: u32,
    /// Half-width (across, x) of the elliptical region of influence, metres.
    #[arg(long, default_value_t = ex().extract.region.half_x_m)]
    pub region_half_x_m: f64,
    /// Half-length (along the heading, y) of the region of influence, metres.
    #[arg(long, default_value_t = ex().extract.region.half_y_m)]
    pub region_half_y_m: f64,
    /// Headings come from the displacement over this many frames.
    #[arg(long, default_value_t = ex().extract.heading.window_frames)]
    pub heading_window_frames: usize,
    /// Below this speed a person is standing and keeps its heading, m/s.
    #[arg(long, default_value_t = ex().extract.heading.min_speed_mps)]
    pub heading_min_speed_mps: f64,
    /// Frames per second of CSV inputs.
    #[arg(long, default_value_t = ex().csv_fps)]
    pub fps: f64,
}

impl ExtractFlags {
    pub fn options(&self) -> ExtractOptions {
        ExtractOptions {
            extract: ExtractParams {
                delta_frames: self.delta_frames,
                history_frames: self.history_frames,
                stride_frames: self.stride_frames,
                region: Region {
                    half_x_m: self.region_half_x_m,
                    half_y_m: self.region_half_y_m,
                },
                heading: HeadingParams {
                    window_frames: self.heading_window_frames,
                    min_speed_mps: self.heading_min_speed_mps,
                },
            },
            csv_fps: self.fps,
        }
    }
}

/// Map parameters.
#[derive(Debug, Clone, clap::Args)]
pub struct MapFlags {
    /// Stimuli-map cells across (x) the region's bounding rectangle.
    #[arg(long, default_value_t = mp().cells_x)]
    pub cells_x: u32,
    /// Stimuli-map cells along (y).
    #[arg(long, default_value_t = mp().cells_y)]
    pub cells_y: u32,
    /// Size of the square Gaussian filter, cells.
    #[arg(long, default_value_t = mp().kernel_cells)]
    pub kernel_cells: u32,
    /// Standard deviation of the Gaussian filter, cells.
    #[arg(long, default_value_t = mp().sigma_cells)]
    pub sigma_cells: f64,
    /// Share of an action's examples a required circle must serve.
    #[arg(long, default_value_t = mp().validity_threshold)]
    pub validity_threshold: f64,
    /// Every cell centre of a grid this fine (metres) grows a validity circle.
    #[arg(long, default_value_t = mp().validity_cell_m)]
    pub validity_cell_m: f64,
    /// Circles within this relative tolerance of the smallest radius form the region.
    #[arg(long, default_value_t = mp().validity_tolerance)]
    pub validity_tolerance: f64,
    /// At most this many circles per region.
    #[arg(long, default_value_t = mp().max_circles)]
    pub max_circles: u32,
    /// Share of an action's frames under way that its circles, grown, must serve: an
    /// action already begun continues while its stimulus stays inside the grown circles
    /// (1: as far as the subject allows; the start threshold's circles are never shrunk).
    #[arg(long, default_value_t = mp().keep_threshold)]
    pub keep_threshold: f64,
}

impl MapFlags {
    pub fn params(&self) -> MapParams {
        MapParams {
            cells_x: self.cells_x,
            cells_y: self.cells_y,
            kernel_cells: self.kernel_cells,
            sigma_cells: self.sigma_cells,
            validity_threshold: self.validity_threshold,
            validity_cell_m: self.validity_cell_m,
            validity_tolerance: self.validity_tolerance,
            max_circles: self.max_circles,
            keep_threshold: self.keep_threshold,
        }
    }
}

library_values!(
    /// How a query is compared with a representative: the pipeline's [`Similarity`].
    SimilarityArg(Similarity)
);

library_values!(
    /// Where stimulus weights come from: the pipeline's [`WeightSource`].
    WeightsArg(WeightSource)
);

/// `--alpha`: a number in [0, 1], or `paper` for the paper's 2/3.
fn parse_alpha(v: &str) -> Result<f64, String> {
    if v.eq_ignore_ascii_case("paper") {
        return Ok(crowdfit_pipeline::cluster::SimParams::PAPER_ALPHA);
    }
    match v.parse::<f64>() {
        Ok(a) if (0.0..=1.0).contains(&a) => Ok(a),
        _ => Err(format!("expected a number in [0, 1] or `paper`, got `{v}`")),
    }
}

fn similarity_default() -> SimilarityArg {
    SimilarityArg(cl().similarity)
}

fn weights_default() -> WeightsArg {
    WeightsArg(cl().weights)
}

/// Similarity, kernel and clustering parameters.
#[derive(Debug, Clone, clap::Args)]
pub struct ClusterFlags {
    /// Weight of the position term of S (the tag term gets 1 − alpha), in [0, 1]. The
    /// default 1 scores a stimulus beyond r_max 0; `paper` is the paper's 2/3 (a far
    /// stimulus with the same tags scores 1/3; see docs/method.md, "Similarity").
    #[arg(long, default_value_t = cl().alpha, value_parser = parse_alpha)]
    pub alpha: f64,
    /// Time weights c_t, oldest sample first, comma separated (normalised to sum 1)
    /// [default: rising linearly toward t, c_t ∝ t+1].
    #[arg(long, value_delimiter = ',')]
    pub c_t: Option<Vec<f64>>,
    /// r_min = k_min × the stimulus' distance to the subject.
    #[arg(long, default_value_t = cl().k_min)]
    pub k_min: f64,
    /// Beyond r_max (m) a sample's position penalty is full.
    #[arg(long, default_value_t = cl().r_max_m)]
    pub r_max_m: f64,
    /// r_min is capped at this fraction of r_max.
    #[arg(long, default_value_t = cl().r_min_cap)]
    pub r_min_cap: f64,
    /// Kernel floor: a representative adds weight × (Sim − floor)/(1 − floor) when Sim
    /// exceeds it.
    #[arg(long, default_value_t = cl().kernel_floor)]
    pub kernel_floor: f64,
    /// The kernel's shape: κ = clamp((Sim − floor) / (1 − floor), 0, 1) ^ power; above 1
    /// the closest representatives count more.
    #[arg(long, default_value_t = cl().kernel_power)]
    pub kernel_power: f64,
    /// An example joins a cluster when its similarity to the representative is at least this.
    #[arg(long, default_value_t = cl().cluster_threshold)]
    pub cluster_threshold: f64,
    /// Seed of the order examples are clustered in.
    #[arg(long, default_value_t = cl().cluster_seed)]
    pub cluster_seed: u64,
    /// Representatives compared per example while clustering (nearest by descriptor).
    #[arg(long, default_value_t = cl().cluster_candidates)]
    pub cluster_candidates: usize,
    /// Score transitions to `none` like any other edge (calibrated, the default), or give
    /// each source node one constant `none` score as the paper did (e.g. `--none-constant 1`).
    #[arg(long)]
    pub none_constant: Option<f64>,
    /// How a query is compared with a representative (docs/matching.md measures both).
    #[arg(long, value_enum, default_value_t = similarity_default())]
    pub similarity: SimilarityArg,
    /// Where stimulus weights come from.
    #[arg(long, value_enum, default_value_t = weights_default())]
    pub weights: WeightsArg,
}

impl ClusterFlags {
    pub fn options(&self) -> ClusterOptions {
        ClusterOptions {
            alpha: self.alpha,
            c_t: self.c_t.clone(),
            k_min: self.k_min,
            r_max_m: self.r_max_m,
            r_min_cap: self.r_min_cap,
            kernel_floor: self.kernel_floor,
            kernel_power: self.kernel_power,
            cluster_threshold: self.cluster_threshold,
            cluster_seed: self.cluster_seed,
            cluster_candidates: self.cluster_candidates,
            none_constant: self.none_constant,
            similarity: self.similarity.0,
            weights: self.weights.0,
        }
    }
}

/// Graph-building parameters.
#[derive(Debug, Clone, clap::Args)]
pub struct GraphFlags {
    /// Minimal length (frames) of one action, `ACTION=F` (repeatable): its shortest
    /// animation cycle. An action never ends earlier unless its validity fails.
    #[arg(long = "min-len", value_name = "ACTION=F")]
    pub min_len: Vec<String>,
    /// Minimal length of every other action, frames.
    #[arg(long, default_value_t = gr().default_min_len_frames)]
    pub default_min_len_frames: u32,
    /// The graph's own W_none: multiplies the score of `none` for every fitter of the
    /// graph (`fit --none-weight` multiplies it again). `--tune` chooses it.
    #[arg(long = "graph-none-weight", default_value_t = gr().none_weight)]
    pub none_weight: f64,
    /// How decisions weigh when and for how long (docs/method.md, "When and for how
    /// long").
    #[arg(long, value_enum, default_value_t = timing_default())]
    pub timing: TimingArg,
    /// Learned timing: how many training frames of kernel evidence weigh as much as the
    /// learned rates (larger: closer to the training's own rates; 0: the evidence alone).
    #[arg(long, default_value_t = gr().timing.evidence_prior)]
    pub evidence_prior: f64,
    /// Learned timing: how many training frames of a coarse configuration (people and
    /// POIs in the region) weigh as much as the node's own start rate.
    #[arg(long, default_value_t = gr().timing.coarse_prior)]
    pub coarse_prior: f64,
}

library_values!(
    /// Decision timing modes: the runtime's [`TimingMode`].
    TimingArg(TimingMode)
);

fn timing_default() -> TimingArg {
    TimingArg(gr().timing.mode)
}

impl GraphFlags {
    pub fn params(&self) -> crowdfit_pipeline::Result<GraphParams> {
        Ok(GraphParams {
            min_len_frames: parse_assignments("--min-len", &self.min_len)?,
            default_min_len_frames: self.default_min_len_frames,
            none_weight: self.none_weight,
            timing: TimingParams {
                mode: self.timing.0,
                evidence_prior: self.evidence_prior,
                coarse_prior: self.coarse_prior,
            },
        })
    }
}

crate::flags::library_values!(
    /// Which pixel coordinate a homography takes first: the library's [`PixelOrder`].
    PixelOrderArg(crowdfit_pipeline::traj::PixelOrder)
);

fn px() -> PixelParams {
    PixelParams::default()
}

/// How the pixel formats (CVAT XML, MOTChallenge text, KPF) reach the ground, shared by
/// `import`, `preprocess` and `fit`.
#[derive(Debug, Clone, clap::Args)]
#[command(next_help_heading = "Pixel inputs (CVAT, MOTChallenge, KPF)")]
pub struct PixelFlags {
    /// Image-to-ground homography: nine numbers, row-major, mapping `[row, col, 1]` to
    /// metres as ETH's and UCY's H.txt do (see --pixel-order).
    #[arg(long, value_name = "H.txt", conflicts_with = "camera")]
    pub homography: Option<PathBuf>,
    /// Which pixel coordinate the homography takes first: `row-col` (ETH, UCY) or
    /// `col-row` (OpenCV's x, y).
    #[arg(long, value_enum, default_value = "row-col")]
    pub pixel_order: PixelOrderArg,
    /// Full camera model instead of a homography, a KRTD file (K, R, t, distortion; as
    /// MEVA and VIRAT ship them): rays from the camera centre meet the ground z = 0, and
    /// each box's implied height is checked against a person's.
    #[arg(long, value_name = "FILE.krtd")]
    pub camera: Option<PathBuf>,
    /// Action map of a CVAT export or a KPF file: lines `attribute NAME VALUE TAG`,
    /// `label NAME TAG` and `activity NAME TAG` (TAG `skip` drops them). Without it, a
    /// CVAT attribute named `action`, or a KPF activity, gives the tag by its name.
    #[arg(long, value_name = "FILE")]
    pub actions: Option<PathBuf>,
    /// Smooth each track's foot points: a centred moving average over this many seconds
    /// (0 turns it off).
    #[arg(long, value_name = "SECONDS", default_value_t = px().smooth_s)]
    pub smooth: f64,
    /// Keep the fragments the tool split a person into apart (by default one that starts
    /// within --max-gap-frames of another's end, where that one was heading, is joined
    /// to it; co-actors never are).
    #[arg(long)]
    pub no_join: bool,
}

impl PixelFlags {
    /// The files the flags name.
    pub fn files(&self) -> PixelFiles<'_> {
        PixelFiles {
            homography: self.homography.as_deref(),
            order: self.pixel_order.0,
            camera: self.camera.as_deref(),
            actions: self.actions.as_deref(),
        }
    }

    /// The pipeline's pixel parameters, the files read.
    pub fn params(&self) -> crowdfit_pipeline::Result<PixelParams> {
        let mut p = PixelParams {
            smooth_s: self.smooth,
            join_fragments: !self.no_join,
            ..PixelParams::default()
        };
        self.files().apply(&mut p)?;
        Ok(p)
    }
}

/// Every stage's flags, as `preprocess` takes them.
#[derive(Debug, Clone, clap::Args)]
pub struct PreprocessFlags {
    #[command(flatten)]
    pub extract: ExtractFlags,
    #[command(flatten)]
    pub maps: MapFlags,
    #[command(flatten)]
    pub cluster: ClusterFlags,
    #[command(flatten)]
    pub graph: GraphFlags,
    #[command(flatten)]
    pub pixels: PixelFlags,
}

impl PreprocessFlags {
    pub fn options(&self) -> crowdfit_pipeline::Result<PreprocessOptions> {
        Ok(PreprocessOptions {
            extract: self.extract.options(),
            maps: self.maps.params(),
            cluster: self.cluster.options(),
            graph: self.graph.params()?,
            pixels: self.pixels.params()?,
        })
    }
}

/// Grids of `tune`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum GridArg {
    /// the documented grid (docs/tuning.md): 24 scoring settings, then W_none × minimal
    /// length (3 × 3) around the best
    Default,
    /// similarity mode, then W_none 1 or 1.4: for smoke tests
    Tiny,
}

/// Tuning flags (`tune`, `preprocess --tune`).
#[derive(Debug, Clone, clap::Args)]
pub struct TuneFlags {
    /// Folds of a single training input (blocks of whole tracks by start time); with two
    /// or more inputs each input is held out in turn instead.
    #[arg(long, default_value_t = TuneOptions::default().folds)]
    pub folds: usize,
    /// Stop starting candidates after this many seconds (the choice is then among those
    /// that finished, and may depend on the machine's speed).
    #[arg(long, value_name = "SECONDS")]
    pub budget: Option<f64>,
    /// The grid searched.
    #[arg(long, value_enum, default_value_t = GridArg::Default)]
    pub grid: GridArg,
    /// Seed of the cross-validation fits.
    #[arg(long = "tune-seed", default_value_t = TuneOptions::default().seed)]
    pub seed: u64,
}

impl TuneFlags {
    /// Tuning options over the base `base`.
    pub fn options(&self, base: PreprocessOptions) -> crowdfit_pipeline::Result<TuneOptions> {
        if let Some(b) = self.budget.filter(|b| !(*b > 0.0 && b.is_finite())) {
            return Err(crowdfit_pipeline::Error::param(
                "--budget",
                "a positive number of seconds",
                b,
            ));
        }
        Ok(TuneOptions {
            base,
            grid: match self.grid {
                GridArg::Default => TuneGrid::default(),
                GridArg::Tiny => TuneGrid::tiny(),
            },
            folds: self.folds,
            seed: self.seed,
            budget_s: self.budget,
        })
    }
}

library_values!(
    /// Formats tagged tracks are written in (`--out-format`): the pipeline's [`Format`]s
    /// that can be written.
    OutFormatArg(crowdfit_pipeline::inputs::Format),
    crowdfit_pipeline::inputs::Format::WRITTEN,
    crowdfit_pipeline::inputs::Format::written_as
);

impl OutFormatArg {
    /// The pipeline's format.
    pub fn format(self) -> crowdfit_pipeline::inputs::Format {
        self.0
    }
}

/// A clap value type over a library enum that has `ALL`, `name()` and `about()`: its values
/// and their help are read from the library, so a new variant touches the library alone
/// (`fit --method`, `--kernel`, `--out-format`, `simulate KIND`, `import --format`,
/// `eval --format`, `--similarity`, `--weights`, `--timing`). A second form takes the
/// values and their help from other tables of the type (`--out-format`).
macro_rules! library_values {
    ($(#[$m:meta])* $arg:ident($ty:ty)) => {
        $crate::flags::library_values!($(#[$m])* $arg($ty), <$ty>::ALL, <$ty>::about);
    };
    ($(#[$m:meta])* $arg:ident($ty:ty), $all:expr, $about:expr) => {
        $(#[$m])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub struct $arg(pub $ty);

        impl clap::ValueEnum for $arg {
            fn value_variants<'a>() -> &'a [Self] {
                const ALL: [$arg; $all.len()] = {
                    let mut out = [$arg($all[0]); $all.len()];
                    let mut i = 0;
                    while i < out.len() {
                        out[i] = $arg($all[i]);
                        i += 1;
                    }
                    out
                };
                &ALL
            }

            fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
                let about: fn($ty) -> &'static str = $about;
                Some(clap::builder::PossibleValue::new(self.0.name()).help(about(self.0)))
            }
        }
    };
}
pub(crate) use library_values;
