//! What the commands say to the user on stderr, and how much (`-q`, `-v`): one home for
//! the switches and `say!`, which every command uses (as ripgrep keeps its messages in
//! `messages.rs`).

use std::sync::atomic::{AtomicBool, Ordering};

static QUIET: AtomicBool = AtomicBool::new(false);
static VERBOSE: AtomicBool = AtomicBool::new(false);

/// Sets the switches from the command line, once, before any command runs.
pub fn set(quiet: bool, verbose: bool) {
    QUIET.store(quiet, Ordering::Relaxed);
    VERBOSE.store(verbose, Ordering::Relaxed);
}

/// True under `-q`.
pub fn quiet() -> bool {
    QUIET.load(Ordering::Relaxed)
}

/// True under `-v`.
pub fn verbose() -> bool {
    VERBOSE.load(Ordering::Relaxed)
}

/// A line on stderr for the user, unless `-q`.
#[macro_export]
macro_rules! say {
    ($($t:tt)*) => {
        if !$crate::messages::quiet() {
            eprintln!($($t)*);
        }
    };
}
