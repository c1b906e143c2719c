//! The maps as graphs of schema 8 and 9 hold them: two stimulus types (person, POI),
//! before companions. Decoded only to be brought up to date ([`MapsV3::current`]).

use crowdfit_extract::Region;
use crowdfit_traj::ActionSet;
use serde::{Deserialize, Serialize};

use crate::{ActionMaps, CellGrid, Circle, Locomotion, MapParams, Maps, StimuliMap};

/// [`ActionMaps`] of maps schema 3.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ActionMapsV3 {
    pub examples: u64,
    pub share_with_kind: [f64; 2],
    pub stimuli: [StimuliMap; 2],
    pub validity: [Option<Vec<Circle>>; 2],
}

/// [`Maps`] of maps schema 3.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapsV3 {
    pub params: MapParams,
    pub region: Region,
    pub grid: CellGrid,
    pub actions: ActionSet,
    pub per_action: Vec<ActionMapsV3>,
    pub locomotion: Vec<Locomotion>,
}

impl MapsV3 {
    /// The same maps with an empty companion type: no examples had companions, so
    /// companions are never weighted and never required.
    pub fn current(self) -> Maps {
        Maps {
            params: self.params,
            region: self.region,
            grid: self.grid,
            actions: self.actions,
            per_action: self
                .per_action
                .into_iter()
                .map(|a| {
                    let [sp, so] = a.share_with_kind;
                    let [mp, mo] = a.stimuli;
                    let [vp, vo] = a.validity;
                    ActionMaps {
                        examples: a.examples,
                        share_with_kind: [sp, so, 0.0],
                        stimuli: [mp, mo, StimuliMap { values: Vec::new() }],
                        validity: [vp, vo, None],
                    }
                })
                .collect(),
            locomotion: self.locomotion,
        }
    }
}
