//! The lab: the fast query against the exhaustive reference, and the viewer page's and
//! the SQLite writer's handling of hostile names.

mod hostile;
mod query;
