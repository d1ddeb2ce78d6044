//! The search loop shared by every task command: run, report progress, keep history.csv
//! current after each iteration.

use std::path::Path;
use std::time::Instant;

use kestrel_optim::{
    Control, Evaluator, IterationRecord, Objective, ParamSpace, Search, SearchConfig,
};

use crate::error::InputError;
use crate::run_dir;

/// What a finished search hands back to its task.
pub struct SearchOutcome {
    /// The final parameters.
    pub theta: Vec<f64>,
    /// One record per iteration.
    pub history: Vec<IterationRecord>,
    /// The search (for its seeds and counters).
    pub search: Search,
    /// Seconds the search took.
    pub seconds: f64,
}

/// Runs `config`'s search of `objective` from `initial`, writing `dir/history.csv` after
/// every iteration.
pub fn run_search<O: Objective>(
    objective: &O,
    config: &SearchConfig,
    space: ParamSpace,
    initial: Vec<f64>,
    evaluator: &Evaluator,
    dir: &Path,
    quiet: bool,
) -> anyhow::Result<SearchOutcome> {
    let started = Instant::now();
    let mut search =
        Search::new(config.clone(), space, initial).map_err(|e| InputError::new(e.to_string()))?;
    let total = config.iterations;
    let mut history: Vec<IterationRecord> = Vec::new();
    let mut write_error = None;
    search.run(evaluator, objective, |record, _state| {
        history.push(record.clone());
        if let Err(e) = run_dir::write_atomic(
            &dir.join(run_dir::HISTORY),
            run_dir::history_csv(&history).as_bytes(),
        ) {
            write_error = Some(e);
            return Control::Stop;
        }
        if !quiet {
            let done = record.iteration + 1;
            let elapsed = started.elapsed().as_secs_f64();
            let left = elapsed / done as f64 * (total - done) as f64;
            eprintln!(
                "iteration {done:>4}/{total}  objective {:>12.4}  |grad| {:>9.3e}  rollouts {:>7}  \
                 {elapsed:>6.1} s  ~{left:.0} s left",
                record.objective, record.gradient_norm, record.rollouts
            );
        }
        Control::Continue
    })?;
    if let Some(e) = write_error {
        anyhow::bail!(
            "{}: cannot write: {e}",
            dir.join(run_dir::HISTORY).display()
        );
    }
    Ok(SearchOutcome {
        theta: search.state().theta.clone(),
        history,
        search,
        seconds: started.elapsed().as_secs_f64(),
    })
}
