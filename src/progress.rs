//! Progress of a long search: a live bar on a terminal, plain log lines elsewhere.

use std::io::IsTerminal;

use indicatif::{ProgressBar, ProgressStyle};
use kestrel_optim::IterationRecord;

/// Reports each finished iteration: iteration, objective and the best so far, rollouts,
/// rollout rate and time left.
pub struct Progress {
    bar: Option<ProgressBar>,
    total: u64,
    first: u64,
    best: f64,
    quiet: bool,
}

impl Progress {
    /// Progress of a search of `total` iterations that (re)starts at iteration `first`;
    /// `quiet` prints nothing.
    pub fn new(total: u64, first: u64, quiet: bool) -> Self {
        let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
            let bar = ProgressBar::new(total);
            bar.set_style(
                ProgressStyle::with_template(
                    "{bar:30.cyan/blue} iteration {pos}/{len}  {msg}  [{elapsed_precise}, ~{eta} left]",
                )
                .expect("the template is valid"),
            );
            bar.set_position(first);
            bar
        });
        Self {
            bar,
            total,
            first,
            best: f64::NEG_INFINITY,
            quiet,
        }
    }

    /// One iteration finished, `elapsed` seconds into this session.
    pub fn update(&mut self, record: &IterationRecord, elapsed: f64) {
        self.best = self.best.max(record.objective);
        if let Some(bar) = &self.bar {
            let failed = record.terminated + record.diverged;
            let failed = if failed > 0 {
                format!("  failed {failed}")
            } else {
                String::new()
            };
            let rate = record.rollouts as f64 / record.seconds.max(1e-9);
            bar.set_position(record.iteration + 1);
            bar.set_message(format!(
                "objective {:.4} (best {:.4})  rollouts {} ({rate:.0}/s){failed}",
                record.objective, self.best, record.rollouts
            ));
        } else if !self.quiet {
            let line =
                kestrel_run::progress_line(record, self.best, self.total, self.first, elapsed);
            eprintln!("{line}");
        }
    }

    /// The search is over: remove the bar.
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}
