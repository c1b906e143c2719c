//! Feeding a recorded scene to a fitter.

use crowdfit_traj::Scene;

use crate::{AgentInput, PoiInput, id_of};

/// Feeds a recorded or simulated scene to a fitter frame by frame: every track present at a
/// frame becomes an agent (id: [`id_of`] its name; heading derived from motion), every POI a
/// POI.
#[derive(Debug)]
pub struct SceneFeed<'a> {
    scene: &'a Scene,
    /// Agent id of each track, in track order.
    pub ids: Vec<u64>,
    /// The scene's POIs as fitter input.
    pub pois: Vec<PoiInput>,
}

impl<'a> SceneFeed<'a> {
    /// A feed of `scene`.
    pub fn new(scene: &'a Scene) -> Self {
        Self {
            scene,
            ids: scene.people.iter().map(|t| id_of(&t.id)).collect(),
            pois: scene
                .pois
                .iter()
                .map(|p| PoiInput {
                    id: id_of(&p.id),
                    pos: p.pos,
                })
                .collect(),
        }
    }

    /// The agents present at `frame`, into `out`.
    pub fn agents_at(&self, frame: i64, out: &mut Vec<AgentInput>) {
        out.clear();
        for (t, &id) in self.scene.people.iter().zip(&self.ids) {
            if let Some(k) = t.index_of(frame) {
                out.push(AgentInput {
                    id,
                    pos: t.positions[k],
                    heading: None,
                });
            }
        }
    }
}
