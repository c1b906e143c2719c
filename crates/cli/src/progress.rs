//! The command line's view of long work: a spinner per stage on stderr (drawn only when
//! stderr is a terminal) and the pipeline's notes as lines on stderr.

use std::sync::Mutex;
use std::time::Duration;

use crowdfit_pipeline::Observer;
use indicatif::{ProgressBar, ProgressStyle};

/// Shows the pipeline's progress on stderr.
#[derive(Debug, Default)]
pub struct Progress {
    bar: Mutex<Option<ProgressBar>>,
}

impl Progress {
    fn with_bar(&self, f: impl FnOnce(&mut Option<ProgressBar>)) {
        // A poisoned lock only means another thread panicked while drawing.
        let mut g = self.bar.lock().unwrap_or_else(|e| e.into_inner());
        f(&mut g);
    }
}

impl Observer for Progress {
    fn begin(&self, name: &str) {
        let bar = if crate::messages::quiet() {
            ProgressBar::hidden()
        } else {
            ProgressBar::new_spinner()
        };
        bar.set_style(
            ProgressStyle::with_template("{spinner} {prefix}: {msg} [{elapsed}]")
                .unwrap_or_else(|_| ProgressStyle::default_spinner()),
        );
        bar.set_prefix(name.to_owned());
        bar.set_message("working");
        bar.enable_steady_tick(Duration::from_millis(120));
        self.with_bar(|b| {
            if let Some(old) = b.replace(bar) {
                old.finish_and_clear();
            }
        });
    }

    fn message(&self, message: &str) {
        if crate::messages::verbose() {
            self.note(message);
        }
        self.with_bar(|b| {
            if let Some(bar) = b {
                bar.set_message(message.to_owned());
            }
        });
    }

    fn progress(&self, done: u64, total: u64) {
        self.with_bar(|b| {
            if let Some(bar) = b {
                if bar.length() != Some(total) {
                    bar.set_style(
                        ProgressStyle::with_template(
                            "{prefix}: [{bar:30}] {pos}/{len} {msg} [{elapsed}, {eta} left]",
                        )
                        .unwrap_or_else(|_| ProgressStyle::default_bar())
                        .progress_chars("=> "),
                    );
                    bar.set_length(total);
                }
                bar.set_position(done);
            }
        });
    }

    fn end(&self) {
        self.with_bar(|b| {
            if let Some(bar) = b.take() {
                bar.finish_and_clear();
            }
        });
    }

    fn note(&self, line: &str) {
        // Under -q only warnings get through.
        if crate::messages::quiet() && !line.starts_with("warning") {
            return;
        }
        self.with_bar(|b| match b {
            Some(bar) => bar.suspend(|| eprintln!("{line}")),
            None => eprintln!("{line}"),
        });
    }
}
