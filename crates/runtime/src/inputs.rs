//! What a host passes in and reads back each call: agents and POIs, tags, targets and
//! events.

use crowdfit_traj::Vec2;

use crate::ActionId;

/// One agent's input for a frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AgentInput {
    /// The host's id of the agent (stable across frames).
    pub id: u64,
    /// Position in metres, world frame.
    pub pos: Vec2,
    /// Heading if the simulator knows it; derived from motion (and held while standing)
    /// when `None`.
    pub heading: Option<Vec2>,
}

/// How much of an agent's behaviour the fitter computes: the host's level of detail for
/// it ([`crate::Fitter::set_detail`]; `docs/runtime.md`, "Levels of detail"), as an
/// engine sets a level of detail per entity. It applies under the learned timing on
/// events (the default); decisions on a clock treat every agent as [`Detail::Full`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Detail {
    /// Its stimuli are looked at every graph frame: its actions start and end as soon
    /// as what they depend on changes, and a directed action ends the frame its target
    /// leaves.
    #[default]
    Full,
    /// Its stimuli are looked at every this many seconds (at least every graph frame;
    /// at most an hour). Its history is still recorded every frame, it is seen by
    /// others, and its scheduled starts and ends still happen at their frames.
    Reduced(f64),
    /// Its stimuli are not looked at and it is seen by nobody: nothing is recorded for
    /// it. Its actions go on as if it were fitted, blind to the stimuli: an action ends
    /// at the length drawn for it, and the next starts at the training's start rates
    /// over all its frames in `none`, whatever was around. Its tags name no target. When
    /// it comes back it records a history again, and once that is long enough its
    /// stimuli are looked at: an action they no longer allow ends then.
    Off,
}

/// A point of interest for a frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoiInput {
    /// The host's id of the POI.
    pub id: u64,
    /// Position in metres, world frame.
    pub pos: Vec2,
}

/// What an action is directed at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TargetId {
    /// Another agent, by its id.
    Agent(u64),
    /// A POI, by its id.
    Poi(u64),
}

/// An agent's action tag for a frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Tag {
    /// The action ([`ActionId::NONE`] for no action); its name is
    /// [`Graph::action_name`].
    pub action: ActionId,
    /// For a directed action (talk, look at a window, ...), whom or what it is directed at.
    pub target: Option<TargetId>,
}

/// What happened to an agent's action at a graph frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum EventKind {
    /// The action began (or its target changed: the old one ends, the new one starts).
    Started,
    /// The action ended: a decision left it, its validity test failed, or the agent left.
    Ended,
    /// The action just started (its `Started` comes first) is directed at an agent whose
    /// action is directed back at this one: the one talked to answers, and the two ends
    /// of the conversation are linked (a host turns both heads). One per link.
    Answered,
}

/// An action starting or ending, so a host can trigger animations without diffing tags.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Event {
    /// The graph frame it happened at ([`crate::Fitter::frame`]).
    pub frame: i64,
    /// The agent.
    pub agent: u64,
    /// Started or ended.
    pub kind: EventKind,
    /// The action (never [`ActionId::NONE`]).
    pub action: ActionId,
    /// Whom or what the action is directed at.
    pub target: Option<TargetId>,
}
