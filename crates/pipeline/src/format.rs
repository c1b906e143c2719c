//! The trajectory formats crowdfit reads and writes, and how a file's name suggests one.

use std::path::Path;

use serde::{Deserialize, Serialize};

/// Input formats. They serialise (in provenance) by the names `--format` takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Format {
    /// crowdfit's annotated CSV (`frame,id,kind,x,y,action`)
    #[serde(rename = "csv")]
    Csv,
    /// UCY "Crowds by Example" spline file
    #[serde(rename = "vsp")]
    Vsp,
    /// ETH/EWAP obsmat.txt
    #[serde(rename = "eth")]
    Eth,
    /// a crowdfit scene artifact (`.bin`)
    #[serde(rename = "scene")]
    Scene,
    /// JuPedSim's SQLite trajectory file (`.sqlite`, `.db`)
    #[serde(rename = "sqlite")]
    Jupedsim,
    /// TrajNet++ ndjson (`.ndjson`)
    #[serde(rename = "ndjson")]
    Trajnet,
    /// Vadere's `postvis.traj` (`.traj`)
    #[serde(rename = "vadere")]
    Vadere,
    /// CVAT's "CVAT for video 1.1" XML export (`.xml`), in pixels
    #[serde(rename = "cvat")]
    Cvat,
    /// MOTChallenge text (`gt.txt`, `det.txt`), in pixels
    #[serde(rename = "mot")]
    Mot,
    /// DIVA KPF (`NAME.geom.yml`, `.types.yml`, `.activities.yml`), in pixels
    #[serde(rename = "kpf")]
    Kpf,
}

impl Format {
    /// Every format crowdfit reads.
    pub const ALL: [Format; 10] = [
        Format::Csv,
        Format::Vsp,
        Format::Eth,
        Format::Scene,
        Format::Jupedsim,
        Format::Trajnet,
        Format::Vadere,
        Format::Cvat,
        Format::Mot,
        Format::Kpf,
    ];

    /// The formats tagged tracks are written in.
    pub const WRITTEN: [Format; 3] = [Format::Csv, Format::Trajnet, Format::Jupedsim];

    /// What it is as an input, in a line (`--format`'s help).
    pub fn about(self) -> &'static str {
        match self {
            Self::Csv => "crowdfit's annotated CSV (`frame,id,kind,x,y,action`)",
            Self::Vsp => "UCY \"Crowds by Example\" spline file",
            Self::Eth => "ETH/EWAP obsmat.txt",
            Self::Scene => "a crowdfit scene artifact (`.bin`)",
            Self::Jupedsim => "JuPedSim's SQLite trajectory file (`.sqlite`, `.db`)",
            Self::Trajnet => "TrajNet++ ndjson (`.ndjson`)",
            Self::Vadere => "Vadere's postvis.traj (`.traj`)",
            Self::Cvat => {
                "CVAT's \"CVAT for video 1.1\" XML (`.xml`), in pixels: give --homography or --camera, and --fps"
            }
            Self::Mot => {
                "MOTChallenge text (`gt.txt`, `det.txt`), in pixels: give --homography or --camera, and --fps"
            }
            Self::Kpf => {
                "DIVA KPF (`NAME.geom.yml`, with `.types.yml` and `.activities.yml` beside it), in pixels: give --homography or --camera, and --fps"
            }
        }
    }

    /// What it holds as an output of tagged tracks, in a line (`--out-format`'s help).
    pub fn written_as(self) -> &'static str {
        match self {
            Self::Csv => "annotated CSV with a `target` column",
            Self::Trajnet => "TrajNet++ ndjson with `action` and `target` on the track lines",
            Self::Jupedsim => "JuPedSim SQLite with the `crowdfit_*` tables (a file, not `-`)",
            _ => "not written",
        }
    }

    /// Whether its coordinates are image pixels (a homography takes them to the ground).
    pub fn pixels(self) -> bool {
        matches!(self, Self::Cvat | Self::Mot | Self::Kpf)
    }

    /// The format `text` (the start of a file) shows by its content, for the formats a
    /// name does not tell apart (`.txt`): MOTChallenge, CVAT XML or KPF geometry.
    pub fn sniff(text: &str) -> Option<Self> {
        if crowdfit_traj::looks_like_cvat(text) {
            Some(Self::Cvat)
        } else if crowdfit_traj::looks_like_kpf(text) {
            Some(Self::Kpf)
        } else if crowdfit_traj::looks_like_mot(text) {
            Some(Self::Mot)
        } else {
            None
        }
    }

    /// The format a file name suggests.
    pub fn guess(path: &Path) -> Option<Self> {
        let name = path.file_name()?.to_string_lossy().to_ascii_lowercase();
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        if crowdfit_traj::is_kpf_name(path) {
            return Some(Self::Kpf);
        }
        match ext.as_deref() {
            Some("csv") => Some(Self::Csv),
            Some("vsp") => Some(Self::Vsp),
            Some("bin") => Some(Self::Scene),
            Some("sqlite" | "sqlite3" | "db") => Some(Self::Jupedsim),
            Some("ndjson") => Some(Self::Trajnet),
            Some("traj") => Some(Self::Vadere),
            Some("xml") => Some(Self::Cvat),
            _ if name.starts_with("obsmat") => Some(Self::Eth),
            _ if name == "gt.txt" || name == "det.txt" => Some(Self::Mot),
            _ => None,
        }
    }

    /// What the format is, for people.
    pub fn description(self) -> &'static str {
        match self {
            Self::Csv => "annotated CSV",
            Self::Vsp => "UCY vsp spline file",
            Self::Eth => "ETH obsmat file",
            Self::Scene => "crowdfit scene artifact",
            Self::Jupedsim => "JuPedSim SQLite trajectory file",
            Self::Trajnet => "TrajNet++ ndjson",
            Self::Vadere => "Vadere postvis.traj",
            Self::Cvat => "CVAT video XML export",
            Self::Mot => "MOTChallenge text",
            Self::Kpf => "KPF annotation",
        }
    }

    /// The format's name as the command line spells it.
    pub fn name(self) -> &'static str {
        match self {
            Self::Csv => "csv",
            Self::Vsp => "vsp",
            Self::Eth => "eth",
            Self::Scene => "scene",
            Self::Jupedsim => "sqlite",
            Self::Trajnet => "ndjson",
            Self::Vadere => "vadere",
            Self::Cvat => "cvat",
            Self::Mot => "mot",
            Self::Kpf => "kpf",
        }
    }
}
