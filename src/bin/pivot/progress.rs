//! A progress bar for the long commands (`plan --all`, `table --matrices`/`--parts`/`--verify`,
//! `verify --report`), drawn on standard error only when it is a terminal: piped or captured
//! output stays exactly the report.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// The bar of one command; cleared when dropped.
pub struct Bar {
    bar: ProgressBar,
}

impl Bar {
    /// A bar on standard error (hidden when that is not a terminal).
    pub fn new() -> Bar {
        let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
        let style = ProgressStyle::with_template("{msg:>24} [{bar:30}] {pos}/{len}  {elapsed}")
            .expect("a valid template")
            .progress_chars("=> ");
        bar.set_style(style);
        Bar { bar }
    }

    /// `done` of `total` items of `what` finished.
    pub fn tick(&self, what: &str, done: usize, total: usize) {
        if self.bar.message() != what {
            self.bar.set_message(what.to_string());
            self.bar.set_position(0);
        }
        self.bar.set_length(total as u64);
        // Worker threads may report out of order: the bar never goes back.
        if done as u64 > self.bar.position() {
            self.bar.set_position(done as u64);
        }
    }
}

impl Bar {
    /// A line of news: above the bar on a terminal, else a plain line on standard error.
    pub fn say(&self, line: &str) {
        if self.bar.is_hidden() {
            eprintln!("{line}");
        } else {
            self.bar.println(line);
        }
    }
}

impl Drop for Bar {
    fn drop(&mut self) {
        self.bar.finish_and_clear();
    }
}
