//! The terminal's face on a run: the banner, the progress bar or log lines, the plots the
//! run directory gets from the CLI, and the account of a finished run.

use std::time::Instant;

use kestrel_optim::{IterationRecord, SearchState};
use kestrel_run::{Finished, Observer, RunError, Started, dir, failed};
use kestrel_tasks::Evaluation;

use super::CliTask;
use crate::progress::Progress;

/// The CLI's [`Observer`] of a run of `T`.
pub(super) struct Face<T> {
    quiet: bool,
    /// When the command started: the report's time.
    started: Instant,
    /// The progress of this session's iterations, from the run's start.
    progress: Option<(Progress, Instant)>,
    task: std::marker::PhantomData<fn() -> T>,
}

impl<T> Face<T> {
    /// A face printing nothing but errors when `quiet`.
    pub fn new(quiet: bool, started: Instant) -> Self {
        Self {
            quiet,
            started,
            progress: None,
            task: std::marker::PhantomData,
        }
    }
}

impl<T: CliTask> Observer<T> for Face<T> {
    fn started(&mut self, run: &Started<'_>) {
        if !self.quiet {
            eprintln!("{}", run.banner(T::NAME));
        }
        let progress = Progress::new(run.search.iterations, run.first_iteration, self.quiet);
        self.progress = Some((progress, Instant::now()));
    }

    fn iteration(&mut self, record: &IterationRecord, _state: &SearchState) {
        if let Some((progress, session)) = &mut self.progress {
            progress.update(record, session.elapsed().as_secs_f64());
        }
    }

    fn search_ended(&mut self) {
        if let Some((progress, _)) = &self.progress {
            progress.finish();
        }
    }

    fn warning(&mut self, message: &str) {
        eprintln!("warning: {message}");
    }

    /// The watched episode's plot and the learning curve.
    fn files(&mut self, run: &Finished<'_, T>) -> Result<Vec<(String, Vec<u8>)>, RunError> {
        let mut files = Vec::new();
        if let Some(watched) = run.watched {
            let plot = T::plot(watched).map_err(RunError::failed)?;
            files.push((T::PLOT.to_owned(), plot.into_bytes()));
        }
        let last_rollouts = run.history.last().map_or(0, |r| r.rollouts);
        let [before, after] = run.evaluation.objectives();
        let curve = crate::plots::curve_svg(
            &format!("kestrel {}: learning curve", T::NAME),
            run.history,
            [(0, before), (last_rollouts, after)],
        )
        .map_err(RunError::failed)?;
        files.push((dir::CURVE.to_owned(), curve.into_bytes()));
        Ok(files)
    }

    fn finished(&mut self, run: &Finished<'_, T>) {
        if self.quiet {
            return;
        }
        let counts = run.counts;
        if failed(&counts) > 0 {
            eprintln!(
                "{} of {} search rollouts failed ({} crashed or fell, {} diverged) and were \
                 scored with the task's failure penalty",
                failed(&counts),
                counts.rollouts,
                counts.terminated,
                counts.diverged
            );
        }
        eprintln!("{}", run.evaluation);
        eprintln!(
            "wrote {} in {:.1} s",
            run.dir.display(),
            self.started.elapsed().as_secs_f64()
        );
    }
}
