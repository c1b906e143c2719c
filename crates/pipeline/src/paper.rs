//! The paper's reported figures, quoted for side-by-side tables.

/// Table 1 of the paper: (action, real %, real mean length, action graph %, action graph
/// mean length, random %, random length, random+VM %, random+VM length).
pub const TABLE1: [(&str, [f64; 8]); 11] = [
    (
        "talk_right",
        [18.4, 57.0, 11.7, 65.0, 17.5, 18.0, 10.6, 19.0],
    ),
    ("talk_left", [17.4, 61.0, 9.3, 64.0, 15.5, 19.0, 11.2, 21.0]),
    (
        "look_right",
        [21.3, 67.0, 27.5, 58.0, 20.8, 47.0, 28.9, 45.0],
    ),
    (
        "look_left",
        [14.0, 54.0, 12.4, 71.0, 11.3, 17.0, 12.8, 19.0],
    ),
    ("look_down", [0.7, 38.0, 2.0, 32.0, 0.8, 20.0, 1.3, 12.0]),
    ("look_back", [4.5, 50.0, 5.3, 49.0, 3.2, 19.0, 4.5, 16.0]),
    ("point_left", [0.2, 40.0, 0.0, 21.0, 0.1, 12.0, 0.0, 40.0]),
    ("point_right", [0.7, 38.0, 0.6, 18.0, 0.5, 13.0, 0.2, 18.0]),
    ("phone", [14.0, 212.0, 13.4, 182.0, 21.6, 35.0, 21.6, 32.0]),
    ("comb_hair", [7.0, 78.0, 9.7, 73.0, 6.9, 27.0, 6.9, 16.0]),
    (
        "look_at_watch",
        [1.8, 43.0, 8.1, 44.0, 1.7, 16.0, 2.1, 16.0],
    ),
];

/// The paper's real-data share (%) and mean length of `action`, if it is one of its.
pub fn real(action: &str) -> Option<(f64, f64)> {
    TABLE1
        .iter()
        .find(|(n, _)| *n == action)
        .map(|(_, v)| (v[0], v[1]))
}

/// The paper's Table 2: W_none and the action instances it gave.
pub const TABLE2: [(f64, f64); 5] = [
    (0.0, 642.0),
    (1.0, 625.0),
    (10.0, 530.0),
    (40.0, 245.0),
    (100.0, 124.0),
];

/// The paper's Table 1 action graph against its real data: TV distance and mean length
/// error (computed from Table 1's columns).
pub const TABLE1_GRAPH_TV: f64 = 0.173;
/// See [`TABLE1_GRAPH_TV`].
pub const TABLE1_GRAPH_LENGTH_ERROR: f64 = 0.186;

/// §6.3: talking and solo actions (phone, look down, watch) as % of fitted actions, for a
/// flock, an example-based crowd and a rule-based crowd.
pub const CROWDS: [(&str, f64, f64); 3] = [
    ("flock", 52.8, 10.4),
    ("example-based", 20.4, 12.3),
    ("rule-based", 3.5, 23.6),
];
