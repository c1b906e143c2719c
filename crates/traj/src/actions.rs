//! The action set: names by id, `none` = 0, the paper's actions in its order.

use serde::{Deserialize, Serialize};

/// The id of `none`, the no-action tag.
pub const NONE: u16 = 0;

/// The paper's action set, letters A..K of its Table 1, after `none`.
pub const PAPER_ACTIONS: [&str; 12] = [
    "none",
    "talk_right",
    "talk_left",
    "look_right",
    "look_left",
    "look_down",
    "look_back",
    "point_left",
    "point_right",
    "phone",
    "comb_hair",
    "look_at_watch",
];

/// Action names by id. Id 0 is always `none`; the rest is data, any names work.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ActionSet {
    names: Vec<String>,
}

impl Default for ActionSet {
    fn default() -> Self {
        Self::new()
    }
}

impl ActionSet {
    /// A set holding only `none`.
    pub fn new() -> Self {
        Self {
            names: vec!["none".to_owned()],
        }
    }

    /// The paper's twelve actions, in its order.
    pub fn paper() -> Self {
        Self {
            names: PAPER_ACTIONS.iter().map(|s| (*s).to_owned()).collect(),
        }
    }

    /// A set from names; `none` is put first whether or not it is listed.
    pub fn from_names<S: AsRef<str>>(names: &[S]) -> Self {
        let mut set = Self::new();
        for n in names {
            set.intern(n.as_ref());
        }
        set
    }

    /// The id of `name`, if known. The empty name means `none`.
    pub fn id(&self, name: &str) -> Option<u16> {
        if name.is_empty() {
            return Some(NONE);
        }
        self.names.iter().position(|n| n == name).map(|i| i as u16)
    }

    /// The id of `name`, adding it if new.
    pub fn intern(&mut self, name: &str) -> u16 {
        if let Some(id) = self.id(name) {
            return id;
        }
        self.names.push(name.to_owned());
        (self.names.len() - 1) as u16
    }

    /// The name of `id` (`?` for an id out of range).
    pub fn name(&self, id: u16) -> &str {
        self.names.get(id as usize).map_or("?", |s| s.as_str())
    }

    /// Number of actions, `none` included.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Never true: `none` is always there.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// All names by id.
    pub fn names(&self) -> &[String] {
        &self.names
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn none_is_zero_and_empty_name_is_none() {
        let mut s = ActionSet::from_names(&["phone", "none", "talk_left"]);
        assert_eq!(s.id("none"), Some(0));
        assert_eq!(s.id(""), Some(0));
        assert_eq!(s.id("phone"), Some(1));
        assert_eq!(s.intern("talk_left"), 2);
        assert_eq!(s.intern("wave"), 3);
        assert_eq!(s.name(3), "wave");
        assert_eq!(s.name(99), "?");
    }
}
