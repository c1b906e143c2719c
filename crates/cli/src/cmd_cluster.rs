//! `crowdfit cluster`: examples and maps to clustered edges (paper §6.2).

use std::path::{Path, PathBuf};

use anyhow::{Result, bail};
use crowdfit_artifact::Artifact;
use crowdfit_cluster::{
    ClusterParams, ClustersBody, Kernel, NoneMode, SimParams, Weighting, cluster_examples,
};
use crowdfit_extract::ExamplesBody;
use crowdfit_maps::MapsBody;

use crate::stage;

/// Similarity, kernel and clustering parameters.
#[derive(Debug, Clone, clap::Args)]
pub struct ClusterFlags {
    /// Weight of the position term of S (the tag term gets 1 − alpha).
    #[arg(long, default_value_t = 2.0 / 3.0)]
    pub alpha: f64,
    /// Time weights c_t, oldest sample first, comma separated (normalised to sum 1)
    /// [default: rising linearly toward t, c_t ∝ t+1].
    #[arg(long, value_delimiter = ',')]
    pub c_t: Option<Vec<f64>>,
    /// r_min = k_min × the stimulus' distance to the subject.
    #[arg(long, default_value_t = 0.2)]
    pub k_min: f64,
    /// Beyond r_max (m) a sample's position penalty is full.
    #[arg(long, default_value_t = 1.0)]
    pub r_max_m: f64,
    /// r_min is capped at this fraction of r_max.
    #[arg(long, default_value_t = 0.5)]
    pub r_min_cap: f64,
    /// Kernel floor: a representative adds weight × (Sim − floor)/(1 − floor) when Sim
    /// exceeds it.
    #[arg(long, default_value_t = 0.8)]
    pub kernel_floor: f64,
    /// An example joins a cluster when its similarity to the representative is at least this.
    #[arg(long, default_value_t = 0.97)]
    pub cluster_threshold: f64,
    /// Seed of the order examples are clustered in.
    #[arg(long, default_value_t = 1)]
    pub cluster_seed: u64,
    /// Representatives compared per example while clustering (nearest by descriptor).
    #[arg(long, default_value_t = 12)]
    pub cluster_candidates: usize,
    /// Score transitions to `none` like any other edge (calibrated), or give each source
    /// node one constant `none` score as the paper did (e.g. `--none-constant 1`).
    #[arg(long)]
    pub none_constant: Option<f64>,
    /// How a query is compared with a representative: `symmetric` scores
    /// min(Sim(Q,E), Sim(E,Q)), so stimuli of the representative that the query lacks
    /// count; `spec` scores Sim(Q,E) alone, as SPEC writes it (docs/matching.md measures both).
    #[arg(long, value_enum, default_value_t = SimilarityArg::Symmetric)]
    pub similarity: SimilarityArg,
    /// Where stimulus weights come from: `uniform` (every stimulus and the subject alike,
    /// one scale for all candidate edges) or `map` (the candidate action's stimuli map, as
    /// SPEC writes it).
    #[arg(long, value_enum, default_value_t = WeightsArg::Uniform)]
    pub weights: WeightsArg,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SimilarityArg {
    Symmetric,
    Spec,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum WeightsArg {
    Uniform,
    Map,
}

impl ClusterFlags {
    pub fn params(&self, samples: usize) -> Result<ClusterParams> {
        let mut sim = SimParams::defaults(samples);
        sim.alpha = self.alpha;
        sim.beta = 1.0 - self.alpha;
        if let Some(c) = &self.c_t {
            if c.len() != samples {
                bail!(
                    "--c-t has {} values, the examples have {samples} samples",
                    c.len()
                );
            }
            let sum: f64 = c.iter().sum();
            if !(sum > 0.0) || c.iter().any(|x| !(x.is_finite() && *x >= 0.0)) {
                bail!("--c-t values must be non-negative with a positive sum");
            }
            sim.c_t = c.iter().map(|x| x / sum).collect();
        }
        sim.k_min = self.k_min;
        sim.r_max_m = self.r_max_m;
        sim.r_min_cap = self.r_min_cap;
        if !(0.0..1.0).contains(&self.kernel_floor) {
            bail!(
                "--kernel-floor must be in [0, 1), found {}",
                self.kernel_floor
            );
        }
        if !(self.r_max_m > 0.0) || !(0.0..1.0).contains(&self.r_min_cap) {
            bail!("--r-max-m must be positive and --r-min-cap in [0, 1)");
        }
        Ok(ClusterParams {
            sim,
            kernel: Kernel {
                floor: self.kernel_floor,
            },
            threshold: self.cluster_threshold,
            seed: self.cluster_seed,
            candidates: self.cluster_candidates.max(1),
            symmetric: self.similarity == SimilarityArg::Symmetric,
            weighting: match self.weights {
                WeightsArg::Uniform => Weighting::Uniform,
                WeightsArg::Map => Weighting::TargetMap,
            },
            none_mode: match self.none_constant {
                Some(c) => NoneMode::Constant(c.max(0.0)),
                None => NoneMode::Calibrated,
            },
        })
    }
}

/// Cluster each edge's examples into weighted representatives and index them for the
/// fast query.
///
/// Prints examples and clusters per edge.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Examples artifact (crowdfit extract).
    pub examples: PathBuf,
    /// Maps artifact made from the same examples (crowdfit maps).
    #[arg(long)]
    pub maps: PathBuf,
    #[command(flatten)]
    pub flags: ClusterFlags,
    /// Recompute even when the output is up to date.
    #[arg(long)]
    pub force: bool,
    /// Output clusters artifact.
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs the cluster stage.
pub fn stage(
    examples: &Path,
    maps: &Path,
    flags: &ClusterFlags,
    out: &Path,
    force: bool,
) -> Result<stage::Outcome> {
    // The sample count comes from the examples' parameters, which the provenance of the
    // maps and examples digests already pin; read it cheaply from the examples.
    let ex: Artifact<ExamplesBody> = crowdfit_artifact::read(examples)?;
    let params = flags.params(ex.body.params.samples())?;
    let prov = stage::provenance("cluster", &params.describe())
        .input("examples", stage::input_digest(examples)?)
        .input("maps", stage::input_digest(maps)?);
    stage::run::<ClustersBody>("cluster", out, prov, force, |bar| {
        let m: Artifact<MapsBody> = crowdfit_artifact::read(maps)?;
        if m.body.maps.actions != ex.body.actions {
            bail!(
                "{} and {} disagree on the action set; rebuild the maps from these examples",
                maps.display(),
                examples.display()
            );
        }
        bar.set_message(format!("clustering {} examples", ex.body.examples.len()));
        Ok(cluster_examples(&ex.body, &m.body.maps, &params))
    })
}

pub fn run(a: Args) -> Result<()> {
    stage(&a.examples, &a.maps, &a.flags, &a.out, a.force)?;
    let c: Artifact<ClustersBody> = crowdfit_artifact::read(&a.out)?;
    print!("{}", summary(&c.body));
    Ok(())
}

/// Examples and clusters per edge.
pub fn summary(c: &ClustersBody) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let examples: u64 = c.edges.iter().map(|e| e.examples).sum();
    let not_none: u64 = c
        .edges
        .iter()
        .filter(|e| e.to != 0)
        .map(|e| e.examples)
        .sum();
    let reps_not_none: usize = c
        .edges
        .iter()
        .filter(|e| e.to != 0)
        .map(|e| e.reps.len())
        .sum();
    let _ = writeln!(
        s,
        "{} edges, {examples} examples → {} representatives ({not_none} examples not leading to none → {reps_not_none})",
        c.edges.len(),
        c.total_reps()
    );
    let _ = writeln!(
        s,
        "{:<16} {:<16} {:>9} {:>9}",
        "from", "to", "examples", "clusters"
    );
    for e in &c.edges {
        let clusters = match e.constant {
            Some(w) => format!("const {w}"),
            None => e.reps.len().to_string(),
        };
        let _ = writeln!(
            s,
            "{:<16} {:<16} {:>9} {:>9}",
            c.actions.name(e.from),
            c.actions.name(e.to),
            e.examples,
            clusters
        );
    }
    s
}
