//! `kestrel bench` under mpirun (feature `mpi`): the `mpi` object. For hover and gait, one
//! search iteration of the shipped config at a time, on rank 0 alone with all the job's
//! threads (ranks x threads per rank) and then over every rank, round by round, so that
//! both see the same neighbours' load; the parallel efficiency is the median of each round's
//! ratio of the two iteration times.

use std::time::Instant;

use kestrel_config::Validate;
use kestrel_mpi::{Mpi, MpiEvaluator, MpiStats, Session};
use kestrel_optim::{Evaluator, LocalEvaluator, Objective, Search};
use kestrel_sim::quadruped::QuadrupedRobot;
use kestrel_tasks::{GaitConfig, GaitTask, HoverConfig, HoverTask, Task};
use serde_json::{Value, json};

use super::model::{self, Measured};
use super::quad::GAIT_CONFIG;
use super::report::median;
use crate::cli::BenchArgs;

/// The shipped hover config, built in (with the bundled airframe) so that the benchmark
/// runs from any directory.
const HOVER_CONFIG: &str = include_str!("../../../configs/hover.toml");

/// The two tasks every rank builds, the same way.
struct Tasks {
    hover: HoverTask,
    gait: GaitTask,
}

impl Tasks {
    fn new() -> anyhow::Result<Self> {
        let mut hover: HoverConfig = toml::from_str(HOVER_CONFIG)?;
        hover.robot.urdf = None;
        let gait = toml::from_str::<GaitConfig>(GAIT_CONFIG)?.validated()?;
        let robot = QuadrupedRobot::aibo(&gait.part())?;
        Ok(Self {
            hover: HoverTask::new(hover.validated()?)?,
            gait: GaitTask::with_robot(gait, robot)?,
        })
    }

    /// Every objective, in the order rank 0's evaluator and the workers agree on.
    fn objectives(&self) -> Vec<&dyn Objective> {
        let mut all = self.hover.objectives();
        all.extend(self.gait.objectives());
        all
    }
}

/// Threads per rank: `--threads`, or the cores shared out among the ranks (one node).
fn threads_per_rank(args: &BenchArgs, ranks: usize) -> usize {
    args.threads.map_or_else(
        || {
            let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
            (cores / ranks).max(1)
        },
        usize::from,
    )
}

/// Any rank but 0: builds the tasks and serves the distributed half of the benchmark.
pub fn serve(args: &BenchArgs, mpi: &Mpi) -> anyhow::Result<()> {
    if kestrel_mpi::receive_setup(mpi).is_none() {
        return Ok(());
    }
    let threads = threads_per_rank(args, mpi.ranks());
    let built = Tasks::new().and_then(|t| Ok((t, LocalEvaluator::new(threads)?)));
    crate::commands::distributed::serve_built(mpi, built, Tasks::objectives);
    Ok(())
}

/// Rank 0: the `mpi` object.
pub fn measure(args: &BenchArgs, session: &Session<'_>) -> anyhow::Result<Value> {
    let ranks = session.ranks();
    let threads = threads_per_rank(args, ranks);
    let tasks = Tasks::new()?;
    session.setup(b"").map_err(|failures| {
        anyhow::anyhow!(
            "the bench could not start on {}: {}",
            failures[0].rank,
            failures[0].message
        )
    })?;
    let alone = LocalEvaluator::new(ranks * threads)?;
    let spread = session.evaluator(LocalEvaluator::new(threads)?, &tasks.objectives());
    let rounds = usize::from(args.rounds);
    warm(&tasks, &alone, &spread)?;
    let hover = compare(&tasks.hover, &alone, &spread, rounds)?;
    let (gait, scaled) = {
        let rows = iterations(&tasks.gait, &alone, &spread, rounds)?;
        let episodes = tasks.gait.search_config().episodes;
        (summarise(&rows, ranks), scaled_gait(&rows, ranks, episodes))
    };
    Ok(json!({
        "ranks": ranks,
        "threads_per_rank": threads,
        "baseline": format!("1 rank x {} threads", ranks * threads),
        "parallel_efficiency": {
            "hover": hover["parallel_efficiency"],
            "gait": gait["parallel_efficiency"],
        },
        "hover": hover,
        "gait": gait,
        "gait_64x8": scaled,
        "notes": NOTES,
    }))
}

const NOTES: &str = "Per search iteration of the shipped config (configs/hover.toml with the \
bundled airframe, configs/gait.toml on the bundled Aibo), medians over the rounds. \
parallel_efficiency: the iteration time of 1 rank with ranks x threads_per_rank threads over \
that of the ranks with threads_per_rank threads each, each round's ratio. bytes_sent: the \
requests rank 0 broadcast, times the other ranks; bytes_received: the results rank 0 gathered. \
root_only_ms: rank 0 working alone between batches (estimator, step, bookkeeping) while the \
other ranks wait. mpi_ms: the batches' wall time less each batch's slowest block of rollouts \
(broadcast, gather, decoding and the wait for the slowest rank beyond its rollouts). \
rank_block_ms: each rank's rollout time. Both searches are checked to stay bit-identical. \
rollout_steps: the distribution of the iterations' rollout lengths (control steps). \
predicted_efficiency: the scaling model (src/commands/bench/model.rs) at 16, 64 and 512 \
single-threaded ranks, from the median round's root-only time, message cost per batch, \
seconds per step and rollout lengths; gait_64x8: the same for a gait search of 64 policies \
x 8 scenarios: the measured gait batches' rollout lengths tiled, the policies' batch to 512 \
rollouts, the others to 8 scenarios per point.";

/// Builds every thread's pooled worlds on both evaluators before anything is timed: the
/// first batch on a fresh pool would charge its world building to whichever ran first.
fn warm(
    tasks: &Tasks,
    alone: &LocalEvaluator,
    spread: &MpiEvaluator,
) -> Result<(), kestrel_optim::EvaluatorError> {
    let seeds: Vec<u64> = (0..2 * alone.threads() as u64).collect();
    for evaluator in [alone as &dyn Evaluator, spread] {
        evaluator.evaluate(tasks.hover.objective(), tasks.hover.initial(), &seeds)?;
        evaluator.evaluate(tasks.gait.objective(), tasks.gait.initial(), &seeds)?;
    }
    Ok(())
}

/// [`iterations`], summarised.
fn compare<T: Task>(
    task: &T,
    alone: &LocalEvaluator,
    spread: &MpiEvaluator,
    rounds: usize,
) -> anyhow::Result<Value> {
    Ok(summarise(
        &iterations(task, alone, spread, rounds)?,
        spread.ranks(),
    ))
}

/// One round: the iteration's seconds on rank 0 alone, over every rank, and what the
/// distributed one measured.
type Row = (f64, f64, MpiStats);

/// Iterations of `task`'s search on rank 0 alone and over every rank, alternating, one of
/// each per round.
fn iterations<T: Task>(
    task: &T,
    alone: &LocalEvaluator,
    spread: &MpiEvaluator,
    rounds: usize,
) -> anyhow::Result<Vec<Row>> {
    let new_search = || {
        Search::new(
            task.search_config().clone(),
            task.space().clone(),
            task.initial().to_vec(),
        )
    };
    let (mut local, mut distributed) = (new_search()?, new_search()?);
    let mut rows = Vec::with_capacity(rounds);
    for _ in 0..rounds {
        if local.is_finished() {
            break;
        }
        let t = Instant::now();
        local.step(alone, task.objective())?;
        let alone_s = t.elapsed().as_secs_f64();
        spread.reset_stats();
        let t = Instant::now();
        distributed.step(spread, task.objective())?;
        let spread_s = t.elapsed().as_secs_f64();
        anyhow::ensure!(
            local.state() == distributed.state(),
            "{}: the iteration over MPI ranks differs from the one on one process",
            T::NAME
        );
        rows.push((alone_s, spread_s, spread.stats()));
    }
    Ok(rows)
}

/// The round whose distributed iteration took the median time: what the model is fed.
fn median_round(rows: &[Row]) -> &Row {
    let mut order: Vec<&Row> = rows.iter().collect();
    order.sort_by(|a, b| a.1.total_cmp(&b.1));
    order[order.len() / 2]
}

/// The scaling model's input: the median round's rollout lengths, and the medians over the
/// rounds of the root-only time, the message cost per batch and the seconds per step.
fn measured<'a>(rows: &[Row], ranks: usize, batches: &'a [Vec<u64>]) -> Measured<'a> {
    let med =
        |f: &dyn Fn(&MpiStats) -> f64| median(&rows.iter().map(|r| f(&r.2)).collect::<Vec<_>>());
    Measured {
        root_only_s: med(&|s| s.root_only_s),
        mpi_s_per_batch: med(&|s| s.mpi_s() / s.batches.max(1) as f64),
        ranks,
        seconds_per_step: med(&MpiStats::seconds_per_step),
        batches,
    }
}

/// The model for a gait search of 64 policies x 8 scenarios: the median round's batches
/// with their scenarios scaled from the config's `episodes` to 8, the largest (the
/// perturbed policies') tiled to 64 x 8 rollouts.
fn scaled_gait(rows: &[Row], ranks: usize, episodes: usize) -> Value {
    let steps = &median_round(rows).2.batch_steps;
    let largest = steps.iter().map(Vec::len).max().unwrap_or(0);
    let batches: Vec<Vec<u64>> = steps
        .iter()
        .map(|b| {
            let jobs = if b.len() == largest {
                64 * 8
            } else {
                b.len() * 8 / episodes.max(1)
            };
            model::tiled(b, jobs)
        })
        .collect();
    json!({ "predicted_efficiency": measured(rows, ranks, &batches).predictions() })
}

fn summarise(rows: &[Row], ranks: usize) -> Value {
    let middle = median_round(rows);
    let model = measured(rows, ranks, &middle.2.batch_steps);
    let med = |f: &dyn Fn(&Row) -> f64| median(&rows.iter().map(f).collect::<Vec<_>>());
    // Milliseconds to the microsecond: root-only time is a few microseconds per iteration.
    let ms = |s: f64| (s * 1e6).round() / 1e3;
    let per_rank: Vec<f64> = (0..ranks)
        .map(|r| ms(med(&|row| row.2.rank_block_s[r])))
        .collect();
    json!({
        "iterations": rows.len(),
        "ms_per_iteration_one_rank": ms(med(&|r| r.0)),
        "ms_per_iteration": ms(med(&|r| r.1)),
        "parallel_efficiency": (med(&|r| r.0 / r.1) * 1000.0).round() / 1000.0,
        "batches_per_iteration": med(&|r| r.2.batches as f64),
        "bytes_sent_per_iteration": med(&|r| r.2.bytes_sent as f64),
        "bytes_received_per_iteration": med(&|r| r.2.bytes_received as f64),
        "root_only_ms_per_iteration": ms(med(&|r| r.2.root_only_s)),
        "mpi_ms_per_iteration": ms(med(&|r| r.2.mpi_s())),
        "rank_block_ms_per_iteration": per_rank,
        "rollout_steps": model::distribution(&middle.2.batch_steps),
        "predicted_efficiency": model.predictions(),
        "per_round": rows.iter().map(|(a, s, st)| json!({
            "one_rank_ms": ms(*a),
            "ms": ms(*s),
            "root_only_ms": ms(st.root_only_s),
            "mpi_ms": ms(st.mpi_s()),
        })).collect::<Vec<_>>(),
    })
}
