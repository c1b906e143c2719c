//! Ids: actions ([`ActionId`]) and the stable id of a named agent ([`id_of`]).

/// An action of a graph's action set; [`ActionId::NONE`] is no action.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
pub struct ActionId(pub u16);

impl ActionId {
    /// No action.
    pub const NONE: ActionId = ActionId(crowdfit_traj::NONE);

    /// True for [`ActionId::NONE`].
    pub fn is_none(self) -> bool {
        self == Self::NONE
    }
}

/// A stable 64-bit id for a string id (FNV-1a), for callers whose agents have names.
pub fn id_of(name: &str) -> u64 {
    crowdfit_artifact::digest_bytes(name.as_bytes())
}
