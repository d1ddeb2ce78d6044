//! The end of a run: the held-out evaluation, the watched episode, and the files that make
//! the run directory complete (summary.json last).

use kestrel_optim::{Basis, Chosen, Evaluator};
use kestrel_tasks::{NamedParams, Task, Watched};
use serde::Serialize;

use crate::observer::{Finished, Observer, failed};
use crate::start::Prepared;
use crate::{RunError, cannot_write, dir};

/// What the evaluation after the search found.
pub(crate) struct Results<T: Task> {
    /// The iterate the run ends with (`search.keep`): what params.toml holds.
    chosen: Chosen,
    evaluation: T::Evaluation,
    /// The first held-out episode of the final parameters (none if they are not a valid
    /// controller, which the search's bounds rule out for kestrel's tasks).
    watched: Option<T::Watched>,
    /// The final parameters' mean return on the scenarios the next iteration would have
    /// used: comparable with history.csv's objective column.
    final_objective: f64,
}

/// Chooses the iterate the run ends with (the best evaluated, or the last), scores it and
/// the initial parameters on the same held-out scenarios, and records its first held-out
/// episode.
pub(crate) fn evaluate<T: Task>(
    run: &Prepared<T>,
    evaluator: &dyn Evaluator,
    observer: &mut dyn Observer<T>,
) -> Result<Results<T>, RunError> {
    let task = &run.task;
    let chosen = run.search.chosen(evaluator, task.objective())?;
    let theta = &chosen.iterate.theta;
    let seeds = task.held_out_seeds(task.held_out_episodes());
    let evaluation = task.evaluate(evaluator, task.initial(), theta, &seeds)?;
    let watched = match seeds.first().map(|&seed| task.watch(theta, seed)) {
        Some(Ok(watched)) => Some(watched),
        Some(Err(e)) => {
            observer.warning(&format!(
                "no {} or plot of the held-out episode: {e}",
                dir::TRAJECTORY
            ));
            None
        }
        None => None,
    };
    let final_objective = match chosen.basis {
        // Chosen on exactly these scenarios: its score there is this.
        Some(Basis::Search) => chosen.iterate.objective,
        _ => {
            let config = task.search_config();
            let next = run.search.seeds().scenario_plan(
                config.seeding,
                config.iterations,
                1,
                config.episodes,
            );
            evaluator
                .evaluate(task.objective(), theta, next.seeds_for(0))?
                .mean_return
        }
    };
    Ok(Results {
        chosen,
        evaluation,
        watched,
        final_objective,
    })
}

/// summary.json.
#[derive(Serialize)]
struct Summary<'a, E> {
    task: &'static str,
    method: &'static str,
    seeding: &'static str,
    seed: u64,
    threads: usize,
    /// Processes the batches ran on (MPI ranks; 1 without mpirun).
    ranks: usize,
    threads_per_rank: usize,
    iterations: usize,
    rollouts: u64,
    failed_rollouts: u64,
    terminated_rollouts: u64,
    diverged_rollouts: u64,
    resumed_at: &'a [u64],
    search_seconds: f64,
    wall_seconds: f64,
    initial: Point<'a>,
    #[serde(rename = "final")]
    last: Final<'a>,
    eval: &'a E,
    #[serde(skip_serializing_if = "Option::is_none")]
    robot: Option<&'a str>,
}

/// A parameter vector and its objective.
#[derive(Serialize)]
struct Point<'a> {
    objective: f64,
    params: NamedParams<'a>,
}

/// summary.json's `final`: the parameters the run ends with, and where they came from.
#[derive(Serialize)]
struct Final<'a> {
    #[serde(flatten)]
    point: Point<'a>,
    /// Steps the search had taken to reach them (0: the initial point).
    iteration: u64,
    /// `search.keep`: "best" or "last".
    keep: &'static str,
    /// How "best" was decided (absent for "last").
    #[serde(skip_serializing_if = "Option::is_none")]
    selection: Option<SelectionBlock>,
}

/// How the best iterate was chosen.
#[derive(Serialize)]
struct SelectionBlock {
    /// "search": on the search's own (fixed) scenarios; "selection": on a selection set of
    /// scenarios the search never estimated on.
    scenarios: Basis,
    /// Scenarios compared on.
    episodes: usize,
    /// The chosen parameters' mean return there.
    objective: f64,
}

impl<'a> Final<'a> {
    fn new(chosen: &Chosen, point: Point<'a>) -> Self {
        Self {
            point,
            iteration: chosen.iterate.iteration,
            keep: chosen.keep.name(),
            selection: chosen.basis.map(|scenarios| SelectionBlock {
                scenarios,
                episodes: chosen.episodes,
                objective: chosen.iterate.objective,
            }),
        }
    }
}

/// Writes the results into the run directory, the observer's files with them, summary.json
/// last: it marks the run complete.
pub(crate) fn write<T: Task>(
    run: &Prepared<T>,
    evaluator: &dyn Evaluator,
    results: &Results<T>,
    observer: &mut dyn Observer<T>,
    wall_seconds: f64,
) -> Result<(), RunError> {
    let task = &run.task;
    let write = |name: &str, bytes: &[u8]| {
        let path = run.dir.join(name);
        dir::write_atomic(&path, bytes).map_err(|e| cannot_write(&path, e))
    };
    let named = |values| NamedParams {
        names: task.param_names(),
        values,
    };
    let theta = &results.chosen.iterate.theta;
    let params = dir::params_toml(T::NAME, named(theta))
        .map_err(|e| RunError::failed(format!("{}: {e}", run.dir.join(dir::PARAMS).display())))?;
    write(dir::PARAMS, params.as_bytes())?;
    if let Some(watched) = &results.watched {
        let csv = dir::rows_csv(watched.rows())
            .map_err(|e| cannot_write(&run.dir.join(dir::TRAJECTORY), e))?;
        write(dir::TRAJECTORY, &csv)?;
    }
    let finished = results.finished(run);
    for (name, bytes) in observer.files(&finished)? {
        write(&name, &bytes)?;
    }
    let history = &run.recorder.checkpoint().history;
    let config = task.search_config();
    let counts = run.search.state().counts;
    let summary = Summary {
        task: T::NAME,
        method: config.method.name(),
        seeding: config.seeding.name(),
        seed: config.seed,
        threads: evaluator.threads(),
        ranks: evaluator.ranks(),
        threads_per_rank: evaluator.threads(),
        iterations: history.len(),
        rollouts: counts.rollouts,
        failed_rollouts: failed(&counts),
        terminated_rollouts: counts.terminated,
        diverged_rollouts: counts.diverged,
        resumed_at: &run.recorder.checkpoint().resumed_at,
        search_seconds: history.last().map_or(0.0, |r| r.seconds),
        wall_seconds,
        initial: Point {
            objective: history.first().map_or(f64::NAN, |r| r.objective),
            params: named(task.initial()),
        },
        last: Final::new(
            &results.chosen,
            Point {
                objective: results.final_objective,
                params: named(theta),
            },
        ),
        eval: &results.evaluation,
        robot: task.robot_name(),
    };
    let json = serde_json::to_string_pretty(&summary).map_err(RunError::failed)? + "\n";
    write(dir::SUMMARY, json.as_bytes())?;
    observer.finished(&finished);
    Ok(())
}

impl<T: Task> Results<T> {
    /// What an observer is shown of the finished run.
    fn finished<'a>(&'a self, run: &'a Prepared<T>) -> Finished<'a, T> {
        Finished {
            dir: &run.dir,
            history: &run.recorder.checkpoint().history,
            evaluation: &self.evaluation,
            watched: self.watched.as_ref(),
            counts: run.search.state().counts,
        }
    }
}
