//! The scene model and the trajectory readers of crowdfit.
//!
//! A [`Scene`] is what was seen or simulated: a frame rate, people tracks with per-frame
//! positions (metres, world frame) and action tags, static points of influence (POIs),
//! the action set (id 0 is always `none`) and optional groups. With the `io` feature this
//! crate reads and writes the annotated CSV interchange format, reads UCY `.vsp` spline
//! files, ETH `obsmat.txt` files and group files, and stores scenes as artifacts.
//!
//! It also owns the two pieces of geometry every later stage must agree on: the heading
//! rule ([`heading`]) and the subject's local frame ([`LocalFrame`]).
//!
//! This crate must not know about examples, maps, graphs or any later stage.

mod actions;
pub mod companions;
mod error;
pub mod grid;
pub mod heading;
mod scene;

#[cfg(feature = "io")]
mod camera;
#[cfg(feature = "io")]
mod csv_io;
#[cfg(feature = "io")]
mod cvat;
#[cfg(feature = "io")]
mod eth;
#[cfg(feature = "io")]
mod groups;
#[cfg(feature = "io")]
mod jupedsim;
#[cfg(feature = "io")]
mod kpf;
#[cfg(feature = "io")]
mod limits;
#[cfg(feature = "io")]
mod mot;
#[cfg(feature = "io")]
mod pixels;
#[cfg(feature = "io")]
mod points;
#[cfg(feature = "io")]
mod resample;
#[cfg(feature = "io")]
mod trajnet;
#[cfg(feature = "io")]
mod vadere;
#[cfg(feature = "io")]
mod vsp;

pub use actions::{ActionSet, NONE, PAPER_ACTIONS};
pub use companions::{DetectorParams, PairClock, PairScore};
pub use error::Error;
pub use grid::{Grid, NEIGHBOUR_CELL_M};
pub use heading::{HeadingParams, LocalFrame};
pub use scene::{ActionStats, ImportReport, Poi, Scene, SceneBody, Track};

#[cfg(feature = "io")]
pub use camera::{Camera, parse_krtd, read_krtd};
#[cfg(feature = "io")]
pub use csv_io::{
    CsvOptions, read_csv, read_csv_str, read_targets_str, write_csv, write_csv_string,
};
#[cfg(feature = "io")]
pub use cvat::{ActionMap, looks_like_cvat, read_cvat_str};
#[cfg(feature = "io")]
pub use eth::{EthOptions, read_eth, read_eth_str};
#[cfg(feature = "io")]
pub use groups::{attach_groups, read_groups};
#[cfg(feature = "io")]
pub use jupedsim::{JupedsimOptions, read_jupedsim, write_jupedsim};
#[cfg(feature = "io")]
pub use kpf::{KpfFiles, is_kpf_name, looks_like_kpf, read_kpf, read_kpf_str};
#[cfg(feature = "io")]
pub use limits::{LineLimit, MAX_ID_BYTES, MAX_LINE_BYTES, check_id, check_lines, read_text};
#[cfg(feature = "io")]
pub use mot::{looks_like_mot, read_mot_str};
#[cfg(feature = "io")]
pub use pixels::{
    Dropped, Ground, HUMAN_HEIGHT_M, Homography, JOIN_RADIUS_M, JOIN_SPEED_CHANGE_MPS, PixelBox,
    PixelOptions, PixelOrder, PixelReport, read_homography,
};
#[cfg(feature = "io")]
pub use trajnet::{TrajnetOptions, read_trajnet, read_trajnet_str, write_trajnet_string};
#[cfg(feature = "io")]
pub use vadere::{VadereOptions, read_vadere, read_vadere_str};
#[cfg(feature = "io")]
pub use vsp::{PxToM, VspOptions, read_vsp, read_vsp_str};

/// A uniform draw in [0, 1) from 64 random bits: their top 53 bits over 2^53. The one
/// conversion every seeded generator of crowdfit uses.
pub fn unit_from_bits(bits: u64) -> f64 {
    (bits >> 11) as f64 / (1u64 << 53) as f64
}

/// Positions are metres in the world frame.
pub type Vec2 = glam::DVec2;
