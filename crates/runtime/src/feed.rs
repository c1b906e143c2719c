//! Feeding a recorded scene to a fitter.

use crowdfit_traj::{HeadingParams, Scene, Vec2};

use crate::{AgentInput, PoiInput, id_of};

/// Feeds a recorded or simulated scene to a fitter frame by frame: every track present at a
/// frame becomes an agent (id: [`id_of`] its name), every POI a POI. The heading is derived
/// by the fitter from motion ([`SceneFeed::new`]), or, since a recorded path's future is
/// known, given as the centred heading of the whole track ([`SceneFeed::centred`]).
#[derive(Debug)]
pub struct SceneFeed<'a> {
    scene: &'a Scene,
    /// Agent id of each track, in track order.
    pub ids: Vec<u64>,
    /// The scene's POIs as fitter input.
    pub pois: Vec<PoiInput>,
    /// Per track, the heading to hand the fitter at each frame (`None`: derive it).
    headings: Option<Vec<Vec<Vec2>>>,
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
            headings: None,
        }
    }

    /// A feed of `scene` that hands the fitter each track's centred heading
    /// ([`HeadingParams::centred_track`] with `p`): the direction through each frame, which
    /// does not lag behind a turn as the causal rule a live agent needs does.
    pub fn centred(scene: &'a Scene, p: &HeadingParams) -> Self {
        let mut feed = Self::new(scene);
        feed.headings = Some(
            scene
                .people
                .iter()
                .map(|t| p.centred_track(&t.positions, scene.fps))
                .collect(),
        );
        feed
    }

    /// The agents present at `frame`, into `out`.
    pub fn agents_at(&self, frame: i64, out: &mut Vec<AgentInput>) {
        out.clear();
        for (ti, (t, &id)) in self.scene.people.iter().zip(&self.ids).enumerate() {
            if let Some(k) = t.index_of(frame) {
                out.push(AgentInput {
                    id,
                    pos: t.positions[k],
                    heading: self.headings.as_ref().map(|h| h[ti][k]),
                });
            }
        }
    }
}
