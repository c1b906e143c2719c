//! The parameters of every stage, each a plain `Serialize + Default` struct: the one place
//! their defaults are written (the command line reads its defaults from here), and the
//! source of every artifact's provenance ([`provenance_of`]), so a parameter added to a
//! struct is part of freshness without anyone listing it.

use crowdfit_artifact::Provenance;
use crowdfit_cluster::{ClusterParams, Kernel, NoneMode, SimParams, Weighting};
use crowdfit_extract::ExtractParams;
use crowdfit_maps::MapParams;
use crowdfit_runtime::build::GraphParams;
use crowdfit_traj::PxToM;
use serde::{Deserialize, Serialize};

use crate::format::Format;
use crate::{Error, Result};

/// A provenance for `stage` whose parameters are every field of `params`, flattened to
/// dotted names (`region.half_x_m`) with their JSON values.
pub fn provenance_of<T: Serialize>(stage: &str, params: &T) -> Result<Provenance> {
    let v = serde_json::to_value(params)
        .map_err(|e| Error::param(stage, "serialisable parameters", e))?;
    let mut out = Vec::new();
    flatten("", &v, &mut out);
    Ok(out
        .into_iter()
        .fold(Provenance::new(stage), |p, (k, v)| p.param(&k, v)))
}

fn flatten(prefix: &str, v: &serde_json::Value, out: &mut Vec<(String, String)>) {
    match v {
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                let name = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&name, x, out);
            }
        }
        other => out.push((prefix.to_owned(), other.to_string())),
    }
}

/// Parses `ACTION=VALUE` assignments (of `flag`, for messages), keeping their order.
pub fn parse_assignments<T: std::str::FromStr>(
    flag: &str,
    list: &[String],
) -> Result<Vec<(String, T)>> {
    list.iter()
        .map(|kv| {
            let (k, v) = kv
                .split_once('=')
                .ok_or_else(|| Error::param(flag, "NAME=VALUE", format!("`{kv}`")))?;
            let v = v.trim().parse::<T>().map_err(|_| {
                Error::param(
                    flag,
                    format!("a {} after `=`", std::any::type_name::<T>()),
                    format!("`{kv}`"),
                )
            })?;
            Ok((k.trim().to_owned(), v))
        })
        .collect()
}

/// How trajectory files are read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ImportParams {
    /// The input format; guessed from the file name when `None`.
    pub format: Option<Format>,
    /// Frames per second of the scene (CSV), or to resample to (vsp, ETH).
    pub fps: f64,
    /// Pixel-to-metre conversion of `.vsp` files.
    pub px_to_m: PxToM,
    /// Gaps inside a track of at most this many frames are interpolated; longer ones
    /// split the track.
    pub max_gap_frames: i64,
    /// The video frame rate of an obsmat or TrajNet++ file's frame numbers; inferred from
    /// the usual frame step when `None`. For the pixel formats (CVAT, MOTChallenge), the
    /// video's rate (default: `fps`).
    pub source_fps: Option<f64>,
    /// How the pixel formats (CVAT, MOTChallenge, KPF) reach the ground.
    pub pixels: PixelParams,
}

/// How the pixel formats' boxes become tracks on the ground: the camera (a homography or
/// a full model), the action map, smoothing and fragment joining. `import`, `preprocess`,
/// `tune` and `fit` read pixel inputs with them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PixelParams {
    /// The image-to-ground homography, nine numbers row-major (the numbers, not the
    /// file's name, so that freshness follows the file's content).
    pub homography: Option<[f64; 9]>,
    /// Which pixel coordinate the homography takes first.
    pub pixel_order: crowdfit_traj::PixelOrder,
    /// A full camera model (a KRTD file's numbers), instead of a homography.
    pub camera: Option<crowdfit_traj::Camera>,
    /// A CVAT export's or a KPF file's action map (`crowdfit_traj::ActionMap`), as the
    /// file's text.
    pub action_map: Option<String>,
    /// A centred moving average over this many seconds of each track's foot points (0:
    /// none).
    pub smooth_s: f64,
    /// Whether fragments of one person that the tool split are joined.
    pub join_fragments: bool,
}

impl Default for PixelParams {
    fn default() -> Self {
        Self {
            homography: None,
            pixel_order: crowdfit_traj::PixelOrder::RowCol,
            camera: None,
            action_map: None,
            smooth_s: crowdfit_traj::PixelOptions::SMOOTH_S,
            join_fragments: true,
        }
    }
}

impl Default for ImportParams {
    fn default() -> Self {
        Self {
            format: None,
            fps: 25.0,
            px_to_m: PxToM::TRAJNET,
            max_gap_frames: 25,
            source_fps: None,
            pixels: PixelParams::default(),
        }
    }
}

/// The extract stage's parameters: how examples are made, and the frame rate its CSV
/// inputs are read at.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExtractOptions {
    pub extract: ExtractParams,
    /// Frames per second of CSV inputs.
    pub csv_fps: f64,
}

impl Default for ExtractOptions {
    fn default() -> Self {
        Self {
            extract: ExtractParams::default(),
            csv_fps: ImportParams::default().fps,
        }
    }
}

/// How a query is compared with a representative.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Similarity {
    /// min(Sim(Q, E), Sim(E, Q)): stimuli of the representative that the query lacks count.
    Symmetric,
    /// Sim(Q, E) alone, as `docs/method.md` writes it.
    OneWay,
}

impl Similarity {
    /// Both, the default first.
    pub const ALL: [Similarity; 2] = [Similarity::Symmetric, Similarity::OneWay];

    /// What it is, in a line (`--similarity`'s help).
    pub fn about(self) -> &'static str {
        match self {
            Self::Symmetric => {
                "min(Sim(Q,E), Sim(E,Q)): stimuli of the representative that the query lacks count"
            }
            Self::OneWay => "Sim(Q,E) alone, as docs/method.md writes it",
        }
    }

    /// The name `--similarity` takes.
    pub fn name(self) -> &'static str {
        match self {
            Self::Symmetric => "symmetric",
            Self::OneWay => "spec",
        }
    }
}

impl WeightSource {
    /// Both.
    pub const ALL: [WeightSource; 2] = [WeightSource::Uniform, WeightSource::Map];

    /// What it is, in a line (`--weights`' help).
    pub fn about(self) -> &'static str {
        match self {
            Self::Uniform => {
                "every stimulus and the subject alike (one scale for all candidate edges)"
            }
            Self::Map => "the candidate action's stimuli map",
        }
    }

    /// The name `--weights` takes.
    pub fn name(self) -> &'static str {
        match self {
            Self::Uniform => "uniform",
            Self::Map => "map",
        }
    }
}

/// Where stimulus weights come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum WeightSource {
    /// Every stimulus and the subject alike, one scale for all candidate edges.
    Uniform,
    /// The candidate action's stimuli map.
    Map,
}

/// The cluster stage's choices, before they are fitted to the examples' sample count.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClusterOptions {
    /// Weight of the position term of S (the tag term gets 1 − alpha).
    pub alpha: f64,
    /// Time weights c_t, oldest sample first (normalised to sum 1); `None`: rising
    /// linearly toward t.
    pub c_t: Option<Vec<f64>>,
    /// r_min = k_min × the stimulus' distance to the subject.
    pub k_min: f64,
    /// Beyond r_max (m) a sample's position penalty is full.
    pub r_max_m: f64,
    /// r_min is capped at this fraction of r_max.
    pub r_min_cap: f64,
    /// The kernel's similarity floor.
    pub kernel_floor: f64,
    /// The kernel's shape: κ = clamp((s − floor) / (1 − floor), 0, 1) ^ power.
    pub kernel_power: f64,
    /// An example joins a cluster when its similarity to the representative is at least
    /// this.
    pub cluster_threshold: f64,
    /// Seed of the order examples are clustered in.
    pub cluster_seed: u64,
    /// Representatives compared per example while clustering.
    pub cluster_candidates: usize,
    /// `Some(c)`: each source node's `none` edge scores the constant c (the paper's
    /// shortcut); `None`: scored like every other edge.
    pub none_constant: Option<f64>,
    pub similarity: Similarity,
    pub weights: WeightSource,
}

impl Default for ClusterOptions {
    fn default() -> Self {
        let sim = SimParams::defaults(1);
        let c = ClusterParams::defaults(1);
        Self {
            alpha: sim.alpha,
            c_t: None,
            k_min: sim.k_min,
            r_max_m: sim.r_max_m,
            r_min_cap: sim.r_min_cap,
            kernel_floor: c.kernel.floor,
            kernel_power: c.kernel.power,
            cluster_threshold: c.threshold,
            cluster_seed: c.seed,
            cluster_candidates: c.candidates,
            none_constant: None,
            similarity: if c.symmetric {
                Similarity::Symmetric
            } else {
                Similarity::OneWay
            },
            weights: match c.weighting {
                Weighting::Uniform => WeightSource::Uniform,
                Weighting::TargetMap => WeightSource::Map,
            },
        }
    }
}

impl ClusterOptions {
    /// The clustering parameters for examples of `samples` samples per trajectory.
    pub fn params(&self, samples: usize) -> Result<ClusterParams> {
        let mut sim = SimParams::defaults(samples)
            .with_alpha(self.alpha)
            .map_err(|_| Error::param("alpha", "a number in [0, 1]", self.alpha))?;
        if let Some(c) = &self.c_t {
            if c.len() != samples {
                return Err(Error::param(
                    "c_t",
                    format!("{samples} values (the examples' samples)"),
                    c.len(),
                ));
            }
            let sum: f64 = c.iter().sum();
            if !(sum > 0.0) || c.iter().any(|x| !(x.is_finite() && *x >= 0.0)) {
                return Err(Error::param(
                    "c_t",
                    "non-negative values with a positive sum",
                    format!("{c:?}"),
                ));
            }
            sim.c_t = c.iter().map(|x| x / sum).collect();
        }
        sim.k_min = self.k_min;
        sim.r_max_m = self.r_max_m;
        sim.r_min_cap = self.r_min_cap;
        if !(0.0..1.0).contains(&self.kernel_floor) {
            return Err(Error::param(
                "kernel_floor",
                "a value in [0, 1)",
                self.kernel_floor,
            ));
        }
        if !(self.kernel_power > 0.0 && self.kernel_power.is_finite()) {
            return Err(Error::param(
                "kernel_power",
                "a positive number",
                self.kernel_power,
            ));
        }
        if !(self.r_max_m > 0.0) {
            return Err(Error::param("r_max_m", "a positive value", self.r_max_m));
        }
        if !(0.0..1.0).contains(&self.r_min_cap) {
            return Err(Error::param(
                "r_min_cap",
                "a value in [0, 1)",
                self.r_min_cap,
            ));
        }
        Ok(ClusterParams {
            sim,
            kernel: Kernel {
                floor: self.kernel_floor,
                power: self.kernel_power,
            },
            threshold: self.cluster_threshold,
            seed: self.cluster_seed,
            candidates: self.cluster_candidates.max(1),
            symmetric: self.similarity == Similarity::Symmetric,
            weighting: match self.weights {
                WeightSource::Uniform => Weighting::Uniform,
                WeightSource::Map => Weighting::TargetMap,
            },
            none_mode: match self.none_constant {
                Some(c) => NoneMode::Constant(c.max(0.0)),
                None => NoneMode::Calibrated,
            },
        })
    }
}

/// Every parameter of `preprocess`, stage by stage (inputs are imported at the extract
/// stage's `csv_fps`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PreprocessOptions {
    pub extract: ExtractOptions,
    pub maps: MapParams,
    pub cluster: ClusterOptions,
    pub graph: GraphParams,
    /// How pixel inputs reach the ground (the import stage's).
    pub pixels: PixelParams,
}
