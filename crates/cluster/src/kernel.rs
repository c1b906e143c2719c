//! The kernel that turns a similarity into a share of a cluster's weight.

use serde::{Deserialize, Serialize};

/// κ(s) = clamp((s − floor) / (1 − floor), 0, 1) ^ power: 0 at the similarity floor, 1 at
/// Sim = 1; a power above 1 favours the closest representatives more.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Kernel {
    pub floor: f64,
    pub power: f64,
}

impl Default for Kernel {
    fn default() -> Self {
        Self {
            floor: 0.8,
            power: 1.0,
        }
    }
}

impl Kernel {
    #[inline]
    pub fn eval(&self, s: f64) -> f64 {
        let k = ((s - self.floor) / (1.0 - self.floor)).clamp(0.0, 1.0);
        if self.power == 1.0 {
            k
        } else {
            k.powf(self.power)
        }
    }
}
