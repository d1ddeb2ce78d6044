//! The search command every task shares (`kestrel hover`, `kestrel gait`): start or resume
//! a run, search with a checkpoint after every iteration, stop cleanly on a signal, and write
//! the run directory.
//!
//! A task plugs in through [`SearchTask`]: its config type, how to build its objective, and
//! its held-out report. Everything about run directories, checkpoints, resuming, signals and
//! failed rollouts lives here, once.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use kestrel_optim::{
    Control, Evaluator, Finish, Method, Objective, ParamSpace, RolloutCounts, Search, SearchConfig,
    SeedStreams,
};
use serde_json::json;

use crate::checkpoint::{Checkpoint, InputFile, config_table, first_difference};
use crate::cli::SearchArgs;
use crate::commands::thread_pool;
use crate::config::{self, RunConfig};
use crate::error::{InputError, Interrupted, Signal};
use crate::interrupt::Interrupt;
use crate::progress::Progress;
use crate::run_dir::{self, DirState};

/// What the shared search command needs from a task.
pub trait SearchTask {
    /// The task's name: its command, its configs' `task` key, its params.toml's `task`.
    const NAME: &'static str;
    /// The task's whole config.
    type Config: RunConfig;
    /// What the search optimises.
    type Objective: Objective;

    /// The config's `[search]` section.
    fn search_config(config: &Self::Config) -> &SearchConfig;
    /// Held-out evaluation episodes (the config's `eval.episodes`).
    fn held_out_episodes(config: &Self::Config) -> usize;
    /// Files the config names, by dotted key: checked to exist before anything starts, and
    /// fingerprinted in the checkpoint so that a resumed run notices an edited file.
    fn input_files(config: &Self::Config) -> Vec<(String, PathBuf)>;
    /// Builds the objective (loads the URDF).
    fn build(config: &Self::Config) -> Result<Self::Objective, InputError>;
    /// The parameter space (scales, bounds).
    fn space(config: &Self::Config) -> Result<ParamSpace, InputError>;
    /// The initial parameters.
    fn initial(config: &Self::Config) -> Vec<f64>;
    /// The parameters' names, in order, for params.toml and summary.json.
    fn param_names(config: &Self::Config) -> Vec<&'static str>;
    /// Scores the initial and final parameters on the held-out `seeds` (on `pool`, reduced
    /// in seed order), and makes the task's own files (a trajectory).
    fn report(
        config: &Self::Config,
        objective: &Self::Objective,
        initial: &[f64],
        theta: &[f64],
        seeds: &[u64],
        pool: &Arc<rayon::ThreadPool>,
    ) -> anyhow::Result<TaskReport>;
}

/// The task's part of a finished run.
pub struct TaskReport {
    /// summary.json's `eval` block.
    pub eval: serde_json::Value,
    /// Mean held-out return of the initial and the final parameters (for curve.svg).
    pub held_out: [f64; 2],
    /// Files to write into the run directory: (name, content).
    pub files: Vec<(&'static str, Vec<u8>)>,
    /// One line for the terminal.
    pub message: String,
    /// Task-specific top-level keys of summary.json (gait: `robot`).
    pub summary: serde_json::Map<String, serde_json::Value>,
}

/// A run ready to search: fresh or resumed.
struct Prepared<T: SearchTask> {
    config: T::Config,
    objective: T::Objective,
    dir: PathBuf,
    search: Search,
    checkpoint: Checkpoint,
}

/// Runs `kestrel <task>` for task `T`.
pub fn run<T: SearchTask>(args: &SearchArgs) -> anyhow::Result<()> {
    if args.print_config {
        let path = args
            .config
            .as_deref()
            .ok_or_else(|| InputError::new("--print-config needs --config FILE"))?;
        let config: T::Config = config::load(path, &args.overrides)?;
        print!("{}", toml::to_string(&config)?);
        return Ok(());
    }
    let started = Instant::now();
    // Install first: from here on a signal stops the run cleanly instead of killing it.
    let interrupt = Interrupt::install()
        .map_err(|e| anyhow::anyhow!("cannot install the SIGINT/SIGTERM handlers: {e}"))?;
    let prepared = match &args.resume {
        Some(dir) => resume::<T>(dir, args)?,
        None => start::<T>(args)?,
    };
    let Prepared {
        config,
        objective,
        dir,
        mut search,
        mut checkpoint,
    } = prepared;
    let search_config = T::search_config(&config);
    let pool = thread_pool(args.threads)?;
    let evaluator = Evaluator::from_pool(Arc::clone(&pool));
    let seconds_before = checkpoint.seconds();
    if !args.quiet {
        let resumed = match checkpoint.resumed_at.last() {
            Some(i) => format!(", resumed at iteration {i}"),
            None => String::new(),
        };
        eprintln!(
            "kestrel {}: {} search, {} seeding, {} iterations{resumed}, {} threads -> {}",
            T::NAME,
            search_config.method.name(),
            search_config.seeding.name(),
            search_config.iterations,
            evaluator.threads(),
            dir.display()
        );
    }

    let names = T::param_names(&config);
    let session = Instant::now();
    let first = search.state().iteration;
    let total = search_config.iterations;
    let mut failure: Option<anyhow::Error> = None;
    let mut progress = Progress::new(total, first, args.quiet);
    let mut last_sync = Instant::now();
    let note = |signal: Signal| {
        format!(
            "{} received: finishing the iteration in flight, then saving the checkpoint \
             (press Ctrl-C again to stop at once, losing that iteration)",
            signal.name()
        )
    };
    let finish = interrupt.while_watching(args.quiet, note, || {
        if interrupt.requested().is_some() {
            Ok(Finish::Stopped)
        } else {
            search.run(&evaluator, &objective, |record, state| {
            // A non-finite parameter would poison every later iteration and params.toml:
            // stop before it reaches the checkpoint, which keeps the last finite state.
            if let Some(j) = state.theta.iter().position(|v| !v.is_finite()) {
                failure = Some(anyhow::anyhow!(
                    "iteration {} of the search produced a non-finite parameter (`{}` = {}): the \
                     step is too large for this task (see search.step_rule and \
                     search.step_size). {} keeps the checkpoint of the {} iterations before; \
                     params.toml and summary.json are not written",
                    record.iteration + 1,
                    names.get(j).copied().unwrap_or("?"),
                    state.theta[j],
                    dir.display(),
                    record.iteration
                ));
                return Control::Stop;
            }
            checkpoint.state = state.clone();
            checkpoint.history.push(record.clone());
            // The checkpoint first: it is the resumable state, history.csv a view of it.
            // Every iteration survives a killed process; a sync (against power loss) at most
            // every SYNC_SECONDS keeps short iterations from waiting on the disk.
            let sync = last_sync.elapsed().as_secs_f64() >= SYNC_SECONDS;
            if sync {
                last_sync = Instant::now();
            }
            let written = checkpoint.write_with(&dir, sync).and_then(|()| {
                let path = dir.join(run_dir::HISTORY);
                let csv = run_dir::history_csv(&checkpoint.history);
                run_dir::write_atomic_unsynced(&path, csv.as_bytes())
                    .map_err(|e| anyhow::anyhow!("{}: cannot write: {e}", path.display()))
            });
            if let Err(e) = written {
                failure = Some(e);
                return Control::Stop;
            }
            progress.update(record, session.elapsed().as_secs_f64());
            if interrupt.requested().is_some() {
                Control::Stop
            } else {
                Control::Continue
            }
        })
        }
    })?;
    progress.finish();
    if let Some(e) = failure {
        return Err(e);
    }
    let interrupted = |iterations_done| {
        interrupt.requested().map(|signal| Interrupted {
            signal,
            dir: dir.clone(),
            resume_command: format!("kestrel {} --resume {}", T::NAME, dir.display()),
            iterations_done,
            iterations: total,
        })
    };
    if let (Finish::Stopped, Some(stop)) = (finish, interrupted(search.state().iteration)) {
        // Rewritten synced: the checkpoint a user resumes from must survive a power loss too.
        checkpoint.write(&dir)?;
        return Err(stop.into());
    }

    // The held-out evaluation: the same unseen scenarios for the initial and final parameters.
    let initial = T::initial(&config);
    let theta = search.state().theta.clone();
    let seeds = SeedStreams::new(search_config.seed);
    let held_out = seeds.held_out_seeds(T::held_out_episodes(&config));
    let report = T::report(&config, &objective, &initial, &theta, &held_out, &pool)?;
    // `final.objective` is theta's mean return on the scenarios the next iteration would
    // have used: comparable with history.csv's objective column.
    let next = seeds.scenario_plan(search_config.seeding, total, 1, search_config.episodes);
    let final_objective = evaluator
        .evaluate(&objective, &theta, next.seeds_for(0))
        .mean_return;
    // A signal during the evaluation: stop before writing results (a resume redoes it).
    if let Some(stop) = interrupted(total) {
        return Err(stop.into());
    }

    let write = |name: &str, bytes: &[u8]| {
        let path = dir.join(name);
        run_dir::write_atomic(&path, bytes)
            .map_err(|e| anyhow::anyhow!("{}: cannot write: {e}", path.display()))
    };
    let named = |p: &[f64]| {
        names
            .iter()
            .copied()
            .zip(p.iter().copied())
            .collect::<Vec<_>>()
    };
    let params = run_dir::params_toml(T::NAME, &named(&theta))
        .map_err(|e| anyhow::anyhow!("{}: {e}", dir.join(run_dir::PARAMS).display()))?;
    write(run_dir::PARAMS, params.as_bytes())?;
    for (name, bytes) in &report.files {
        write(name, bytes)?;
    }
    let history = &checkpoint.history;
    let last_rollouts = history.last().map_or(0, |r| r.rollouts);
    let svg = run_dir::curve_svg(
        &format!("kestrel {}: learning curve", T::NAME),
        history,
        [(0, report.held_out[0]), (last_rollouts, report.held_out[1])],
    )
    .map_err(|e| anyhow::anyhow!("cannot draw the learning curve: {e}"))?;
    write(run_dir::CURVE, svg.as_bytes())?;

    let counts = search.state().counts;
    let params_map = |p: &[f64]| {
        named(p)
            .into_iter()
            .map(|(k, v)| (k.to_owned(), json!(v)))
            .collect::<serde_json::Map<_, _>>()
    };
    let mut summary = json!({
        "task": T::NAME,
        "method": search_config.method.name(),
        "seeding": search_config.seeding.name(),
        "seed": search_config.seed,
        "threads": evaluator.threads(),
        "iterations": history.len(),
        "rollouts": counts.rollouts,
        "failed_rollouts": failed(&counts),
        "terminated_rollouts": counts.terminated,
        "diverged_rollouts": counts.diverged,
        "resumed_at": checkpoint.resumed_at,
        "search_seconds": history.last().map_or(0.0, |r| r.seconds),
        "wall_seconds": seconds_before + started.elapsed().as_secs_f64(),
        "initial": {
            "objective": history.first().map_or(f64::NAN, |r| r.objective),
            "params": params_map(&initial),
        },
        "final": { "objective": final_objective, "params": params_map(&theta) },
        "eval": report.eval,
    });
    if let Some(object) = summary.as_object_mut() {
        object.extend(report.summary.clone());
    }
    // Last: summary.json marks the run complete.
    write(
        run_dir::SUMMARY,
        (serde_json::to_string_pretty(&summary)? + "\n").as_bytes(),
    )?;
    if !args.quiet {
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
        eprintln!("{}", report.message);
        eprintln!(
            "wrote {} in {:.1} s",
            dir.display(),
            started.elapsed().as_secs_f64()
        );
    }
    Ok(())
}

/// The longest a checkpoint goes unsynced to disk: what a power loss can cost, at most.
const SYNC_SECONDS: f64 = 10.0;

/// Rollouts scored with the failure penalty: ended early by the task or diverged.
fn failed(counts: &RolloutCounts) -> u64 {
    counts.terminated + counts.diverged
}

/// A new run from `--config` and `--set`.
fn start<T: SearchTask>(args: &SearchArgs) -> anyhow::Result<Prepared<T>> {
    let path = args.config.as_deref().ok_or_else(|| {
        InputError::new(format!(
            "kestrel {} needs --config FILE (or --resume DIR)",
            T::NAME
        ))
    })?;
    let (config, source) = config::load_with_source::<T::Config>(path, &args.overrides)?;
    // The checks every search shares, located like the config's own.
    if T::search_config(&config).iterations == 0 {
        return Err(source
            .error("search.iterations", "must be at least 1 (got 0)")
            .into());
    }
    let mut inputs = Vec::new();
    for (key, file) in T::input_files(&config) {
        if !file.is_file() {
            return Err(source
                .error(
                    &key,
                    &format!(
                        "names {}, which is not a file (a relative path in a config file is \
                     relative to that file; given with --set, to the current directory)",
                        file.display()
                    ),
                )
                .into());
        }
        let input = InputFile::read(&key, &file).map_err(|e| {
            source.error(
                &key,
                &format!("names {}, which cannot be read: {e}", file.display()),
            )
        })?;
        inputs.push(input);
    }
    let objective = T::build(&config)?;
    if T::search_config(&config).method == Method::LrAction && objective.as_exploring().is_none() {
        return Err(source
            .error(
                "search.method",
                &format!(
                    "is \"lr-action\", which needs a task that explores with a Gaussian policy; \
                     {} does not yet: choose forward, central, regression, lr-parameter or \
                     kohl-stone",
                    T::NAME
                ),
            )
            .into());
    }
    let space = T::space(&config)?;
    let search = Search::new(
        T::search_config(&config).clone(),
        space,
        T::initial(&config),
    )
    .map_err(|e| InputError::new(format!("{}: {e}", source.path().display())))?;

    // The directory last: bad input never leaves one behind.
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| run_dir::default_dir(T::NAME));
    run_dir::prepare(&dir, args.force)?;
    let checkpoint = Checkpoint::new(T::NAME, &config, inputs, search.state().clone())?;
    let config_text = toml::to_string(&config)?;
    let path = dir.join(run_dir::CONFIG);
    run_dir::write_atomic(&path, config_text.as_bytes())
        .map_err(|e| anyhow::anyhow!("{}: cannot write: {e}", path.display()))?;
    // The directory is resumable from the start.
    checkpoint.write(&dir)?;
    Ok(Prepared {
        config,
        objective,
        dir,
        search,
        checkpoint,
    })
}

/// An unfinished run from its checkpoint (`--resume DIR`).
fn resume<T: SearchTask>(dir: &Path, args: &SearchArgs) -> anyhow::Result<Prepared<T>> {
    let shown = dir.display();
    match run_dir::state(dir) {
        DirState::Completed => {
            return Err(InputError::new(format!(
                "{shown}: the run is complete ({} exists): nothing to resume",
                run_dir::SUMMARY
            ))
            .into());
        }
        DirState::Empty => {
            return Err(InputError::new(format!(
                "{shown}: no {}: not the directory of an unfinished kestrel run",
                run_dir::CHECKPOINT
            ))
            .into());
        }
        DirState::Unfinished => {}
    }
    let mut checkpoint = Checkpoint::read(dir, T::NAME)?;
    let file = dir.join(run_dir::CHECKPOINT);
    let damaged = |what: String| {
        InputError::new(format!(
            "{}: {what} (the checkpoint is damaged)",
            file.display()
        ))
    };
    let config: T::Config = serde_path_to_error::deserialize(toml::Value::Table(
        checkpoint.config.clone(),
    ))
    .map_err(|e| {
        let key = e.path().to_string();
        damaged(format!("key `config.{key}`: {}", e.into_inner()))
    })?;
    config
        .validate()
        .map_err(|(key, expected)| damaged(format!("key `config.{key}` {expected}")))?;

    // The checkpoint's config is the run's config. A config given again must be the same.
    if let Some(path) = &args.config {
        let given: T::Config = config::load(path, &args.overrides)?;
        let given = config_table(&given)?;
        if let Some((key, was, now)) = first_difference(&checkpoint.config, &given) {
            let show = |v: Option<toml::Value>| v.map_or("absent".to_owned(), |v| v.to_string());
            return Err(InputError::new(format!(
                "{}: key `{key}` is {} but the run in {shown} was started with {}; a resumed \
                 run keeps the config it started with (resume without --config, or start a \
                 new run with --out)",
                path.display(),
                show(now),
                show(was)
            ))
            .into());
        }
    } else if let Some(o) = args.overrides.first() {
        return Err(InputError::new(format!(
            "--set {}: a resumed run keeps the config it started with ({}); start a new run \
             to change it",
            o.key,
            dir.join(run_dir::CONFIG).display()
        ))
        .into());
    }
    checkpoint.check_inputs(dir)?;

    let objective = T::build(&config)?;
    let space = T::space(&config)?;
    let search = Search::resume(
        T::search_config(&config).clone(),
        space,
        checkpoint.state.clone(),
    )
    .map_err(|e| damaged(e.to_string()))?
    .with_seconds_offset(checkpoint.seconds());
    checkpoint.resumed_at.push(checkpoint.state.iteration);
    checkpoint.write(dir)?;
    Ok(Prepared {
        config,
        objective,
        dir: dir.to_owned(),
        search,
        checkpoint,
    })
}

#[cfg(test)]
mod tests {
    //! The driver with a task of its own, as `kestrel gait` will use it: nothing in it is
    //! hover's.
    use super::*;
    use crate::config::Task;
    use kestrel_optim::{Rollout, RolloutStatus};
    use serde::{Deserialize, Serialize};

    #[derive(Serialize, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct ToyConfig {
        task: Task,
        search: SearchConfig,
        initial: Vec<f64>,
    }

    impl RunConfig for ToyConfig {
        // A stand-in: the driver only needs the config's task to match its command.
        const TASK: Task = Task::Gait;
        fn task(&self) -> Task {
            self.task
        }
        fn resolve_paths(&mut self, _: &Path, _: &dyn Fn(&str) -> bool) {}
        fn validate(&self) -> Result<(), (String, String)> {
            self.search
                .validate_for(2)
                .map_err(|e| ("search".into(), e.to_string()))
        }
    }

    /// Maximise -(x - 1)^2 - (y - 1)^2; beyond |x| > 3 the "simulation" blows up: NaN,
    /// reported as diverged with a finite penalty, as a task must.
    struct Toy;

    impl Objective for Toy {
        fn dim(&self) -> usize {
            2
        }
        fn rollout(&self, p: &[f64], _seed: u64) -> Rollout {
            let value = if p[0].abs() > 3.0 {
                f64::NAN
            } else {
                -(p[0] - 1.0).powi(2) - (p[1] - 1.0).powi(2)
            };
            if value.is_finite() {
                Rollout::completed(value, 1)
            } else {
                Rollout {
                    episode_return: -100.0,
                    status: RolloutStatus::Diverged,
                    steps: 1,
                }
            }
        }
    }

    impl SearchTask for Toy {
        const NAME: &'static str = "gait";
        type Config = ToyConfig;
        type Objective = Toy;
        fn search_config(config: &ToyConfig) -> &SearchConfig {
            &config.search
        }
        fn held_out_episodes(_: &ToyConfig) -> usize {
            2
        }
        fn input_files(_: &ToyConfig) -> Vec<(String, PathBuf)> {
            Vec::new()
        }
        fn build(_: &ToyConfig) -> Result<Toy, InputError> {
            Ok(Toy)
        }
        fn space(_: &ToyConfig) -> Result<ParamSpace, InputError> {
            Ok(ParamSpace::unit(2))
        }
        fn initial(config: &ToyConfig) -> Vec<f64> {
            config.initial.clone()
        }
        fn param_names(_: &ToyConfig) -> Vec<&'static str> {
            vec!["x", "y"]
        }
        fn report(
            _: &ToyConfig,
            toy: &Toy,
            initial: &[f64],
            theta: &[f64],
            seeds: &[u64],
            pool: &Arc<rayon::ThreadPool>,
        ) -> anyhow::Result<TaskReport> {
            let eval = Evaluator::from_pool(Arc::clone(pool));
            let [before, after] =
                [initial, theta].map(|p| eval.evaluate(toy, p, seeds).mean_return);
            Ok(TaskReport {
                eval: json!({ "objective": after, "initial_objective": before }),
                held_out: [before, after],
                files: vec![("toy.txt", b"toy".to_vec())],
                message: String::new(),
                summary: serde_json::Map::new(),
            })
        }
    }

    #[test]
    fn a_task_of_its_own_runs_and_counts_diverged_rollouts() {
        let dir = std::env::temp_dir().join(format!("kestrel-toy-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let config = dir.join("toy.toml");
        // Central differences at x = 2.99 with eps 0.05 put one point beyond 3.
        std::fs::write(
            &config,
            "task = \"gait\"\ninitial = [2.99, 0.0]\n[search]\niterations = 5\nstep_rule = \
             \"fixed\"\nstep_size = 0.1\n",
        )
        .unwrap();
        let out = dir.join("run");
        let args = SearchArgs {
            config: Some(config),
            out: Some(out.clone()),
            resume: None,
            overrides: Vec::new(),
            threads: Some(2),
            force: false,
            quiet: true,
            print_config: false,
        };
        run::<Toy>(&args).unwrap();
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(summary["task"], "gait");
        assert_eq!(summary["iterations"], 5);
        assert!(
            summary["diverged_rollouts"].as_u64().unwrap() > 0,
            "{summary}"
        );
        assert_eq!(summary["failed_rollouts"], summary["diverged_rollouts"]);
        let params = std::fs::read_to_string(out.join("params.toml")).unwrap();
        assert!(params.contains("task = \"gait\"") && params.contains("\nx = "));
        assert!(out.join("toy.txt").exists());
        // A completed run resumes to nothing.
        let resume = SearchArgs {
            config: None,
            out: None,
            resume: Some(out.clone()),
            ..args
        };
        let err = run::<Toy>(&resume).unwrap_err();
        assert!(err.downcast_ref::<InputError>().is_some(), "{err}");
        std::fs::remove_dir_all(dir).unwrap();
    }
}
