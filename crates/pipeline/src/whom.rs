//! Whom people talk with: of the frames someone talks, the share toward a member of the
//! talker's own group, the share by people in no group, and how often the talked-to
//! person talks back (`docs/results.md`, "Whom"). Groups are the scene's (the truth's,
//! human-annotated), whatever the fitter was told; targets are the `target` column.

use std::collections::{BTreeMap, BTreeSet};

use crowdfit_traj::{NONE, Scene};

use crate::fit::Targets;

/// Talk frames of one scene, counted by whom they are toward.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Whom {
    /// Person-frames of a talk action (an action whose name starts with `talk`).
    pub talk_frames: u64,
    /// Those toward a member of the talker's own group.
    pub toward_own: u64,
    /// Those by people in no group.
    pub by_no_group: u64,
    /// Talk frames with a named target.
    pub named: u64,
    /// Those at which the target talks back toward the talker.
    pub answered: u64,
    /// Whether the scene has groups at all.
    pub grouped: bool,
}

impl Whom {
    /// Counts `s`'s talk frames; `targets` name whom each is toward.
    pub fn of(s: &Scene, targets: Option<&Targets>) -> Self {
        let talk: Vec<bool> = (0..s.actions.len() as u16)
            .map(|a| a != NONE && s.actions.name(a).starts_with("talk"))
            .collect();
        let groups = s.group_index();
        // The group of a track id, or of the track a piece `ID~k` was split from.
        let group = |id: &str| -> Option<usize> {
            groups
                .get(id)
                .or_else(|| id.split_once('~').and_then(|(b, _)| groups.get(b)))
                .copied()
        };
        let mut w = Whom {
            grouped: !s.groups.is_empty(),
            ..Whom::default()
        };
        // (talker, target) → frames, for the answers.
        let mut toward: BTreeMap<(&str, &str), BTreeSet<i64>> = BTreeMap::new();
        for (ti, t) in s.people.iter().enumerate() {
            let own = group(&t.id);
            for (k, &tag) in t.tags.iter().enumerate() {
                if !talk.get(tag as usize).copied().unwrap_or(false) {
                    continue;
                }
                w.talk_frames += 1;
                let target = targets
                    .and_then(|tg| tg.get(ti))
                    .and_then(|v| v.get(k))
                    .and_then(|o| o.as_deref());
                match own {
                    None => w.by_no_group += 1,
                    Some(g) => {
                        if target.is_some_and(|x| group(x) == Some(g)) {
                            w.toward_own += 1;
                        }
                    }
                }
                if let Some(x) = target {
                    w.named += 1;
                    toward
                        .entry((t.id.as_str(), x))
                        .or_default()
                        .insert(t.start_frame + k as i64);
                }
            }
        }
        for ((a, b), fs) in &toward {
            if let Some(back) = toward.get(&(*b, *a)) {
                w.answered += fs.intersection(back).count() as u64;
            }
        }
        w
    }

    /// The counts of two scenes together.
    pub fn plus(&self, o: &Whom) -> Whom {
        Whom {
            talk_frames: self.talk_frames + o.talk_frames,
            toward_own: self.toward_own + o.toward_own,
            by_no_group: self.by_no_group + o.by_no_group,
            named: self.named + o.named,
            answered: self.answered + o.answered,
            grouped: self.grouped || o.grouped,
        }
    }

    fn share(part: u64, of: u64) -> Option<f64> {
        (of > 0).then(|| part as f64 / of as f64)
    }

    /// Share of talk frames toward the talker's own group (`None` without groups or talk).
    pub fn own_share(&self) -> Option<f64> {
        if self.grouped {
            Self::share(self.toward_own, self.talk_frames)
        } else {
            None
        }
    }

    /// Share of talk frames by people in no group (`None` without groups or talk).
    pub fn no_group_share(&self) -> Option<f64> {
        if self.grouped {
            Self::share(self.by_no_group, self.talk_frames)
        } else {
            None
        }
    }

    /// Of the frames A talks toward B, the share at which B talks toward A (`None`
    /// without named talk).
    pub fn reciprocity(&self) -> Option<f64> {
        Self::share(self.answered, self.named)
    }
}

/// Groups inferred from motion ([`crowdfit_traj::companions::infer_pairs`]): the
/// connected components of the companion pairs, by track id, each sorted, in canonical
/// order.
pub fn inferred_groups(s: &Scene, p: &crowdfit_traj::DetectorParams) -> Vec<Vec<String>> {
    let pairs = crowdfit_traj::companions::infer_pairs(s, p);
    let mut parent: Vec<usize> = (0..s.people.len()).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for &(a, b) in &pairs {
        let (ra, rb) = (root(&mut parent, a), root(&mut parent, b));
        if ra != rb {
            parent[ra.max(rb)] = ra.min(rb);
        }
    }
    let mut by_root: BTreeMap<usize, Vec<String>> = BTreeMap::new();
    for i in 0..s.people.len() {
        let r = root(&mut parent, i);
        by_root.entry(r).or_default().push(s.people[i].id.clone());
    }
    let mut out: Vec<Vec<String>> = by_root
        .into_values()
        .filter(|g| g.len() >= 2)
        .map(|mut g| {
            g.sort();
            g
        })
        .collect();
    out.sort();
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crowdfit_traj::{ActionSet, Track, Vec2};

    fn track(id: &str, tags: Vec<u16>) -> Track {
        Track {
            id: id.into(),
            start_frame: 0,
            positions: vec![Vec2::ZERO; tags.len()],
            tags,
            gaze_deg: None,
        }
    }

    #[test]
    fn talk_is_counted_by_whom_it_is_toward() {
        let mut s = Scene::new("t", 25.0);
        s.actions = ActionSet::from_names(&["talk_left", "phone"]);
        // a and b walk together; c alone. a talks to b 4 frames, b answers 2 of them;
        // a talks to c 2 frames; c talks to a 2 frames (alone); b phones.
        s.people.push(track("a", vec![1, 1, 1, 1, 1, 1]));
        s.people.push(track("b", vec![1, 1, 0, 2, 2, 0]));
        s.people.push(track("c", vec![0, 0, 0, 0, 1, 1]));
        s.groups = vec![vec!["a".into(), "b".into()]];
        let t = |v: &[&str]| -> Vec<Option<String>> {
            v.iter()
                .map(|x| (!x.is_empty()).then(|| (*x).to_owned()))
                .collect()
        };
        let targets: Targets = vec![
            t(&["b", "b", "b", "b", "c", "c"]),
            t(&["a", "a", "", "", "", ""]),
            t(&["", "", "", "", "a", "a"]),
        ];
        let w = Whom::of(&s, Some(&targets));
        assert_eq!(w.talk_frames, 10);
        // a → b 4 and b → a 2 are toward their group.
        assert_eq!(w.toward_own, 6);
        assert_eq!(w.by_no_group, 2);
        assert_eq!(w.own_share(), Some(0.6));
        assert_eq!(w.no_group_share(), Some(0.2));
        // Answered: a→b at 0, 1 (b→a there) and b→a at 0, 1; a→c at 4, 5 and c→a at 4, 5.
        assert_eq!((w.named, w.answered), (10, 8));
        s.groups.clear();
        assert_eq!(Whom::of(&s, Some(&targets)).own_share(), None);
    }
}
