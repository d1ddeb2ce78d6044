//! The other ranks' side: wait for rank 0's requests and run their block of each batch.

use std::time::Instant;

use kestrel_optim::{Evaluator, ExploredRollout, LocalEvaluator, Objective};

use crate::comm;
use crate::wire::{Request, Writer, block};

/// Why a worker left its loop.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Served {
    /// Rank 0 ended the command.
    Stopped,
}

/// Any rank but 0: runs this rank's block of every batch rank 0 sends, over `objectives`
/// (the same objectives in the same order as rank 0's evaluator) on `local`'s pool, until
/// rank 0 stops the command.
pub fn serve(objectives: &[&dyn Objective], local: &LocalEvaluator) -> Served {
    let world = comm::world();
    let (rank, ranks) = {
        use mpi::traits::Communicator;
        (world.rank() as usize, world.size() as usize)
    };
    let mut explored: Vec<ExploredRollout> = Vec::new();
    let mut gradients: Vec<f64> = Vec::new();
    loop {
        let request = Request::decode(&comm::receive_broadcast());
        let started = Instant::now();
        let mut reply = Writer::default();
        // Rollout seconds first, filled in once the block is run.
        reply.f64(0.0);
        match request {
            Request::Stop => return Served::Stopped,
            Request::Setup(_) => panic!("kestrel-mpi: a second setup while serving"),
            Request::Rollouts {
                objective,
                points,
                jobs,
            } => {
                let objective = objective_at(objectives, objective);
                let mine = &jobs[block(jobs.len(), rank, ranks)];
                // A local evaluator runs every batch; a failure here is a bug, and a panic on
                // a rank aborts the whole job (the panic hook) instead of leaving it hanging.
                let rollouts = local
                    .rollouts(objective, &points, mine)
                    .unwrap_or_else(|e| panic!("kestrel-mpi: {e}"));
                for r in &rollouts {
                    reply.rollout(r);
                }
            }
            Request::Explore {
                objective,
                params,
                jobs,
                sigma,
            } => {
                let objective = objective_at(objectives, objective)
                    .as_exploring()
                    .expect("kestrel-mpi: rank 0 explores an objective that cannot explore");
                let mine = &jobs[block(jobs.len(), rank, ranks)];
                local
                    .explore(objective, &params, mine, sigma, &mut explored)
                    .unwrap_or_else(|e| panic!("kestrel-mpi: {e}"));
                for r in &explored {
                    reply.explored(r);
                }
            }
            Request::Gradients {
                objective,
                params,
                seeds,
            } => {
                let objective = objective_at(objectives, objective)
                    .as_differentiable()
                    .expect("kestrel-mpi: rank 0 differentiates an objective without a gradient");
                let mine = &seeds[block(seeds.len(), rank, ranks)];
                let rollouts = local
                    .gradients(objective, &params, mine, &mut gradients)
                    .unwrap_or_else(|e| panic!("kestrel-mpi: {e}"));
                let dim = objective.dim();
                for (r, g) in rollouts.iter().zip(gradients.chunks(dim)) {
                    reply.gradient(r, g);
                }
            }
        }
        let seconds = started.elapsed().as_secs_f64();
        reply.0[..8].copy_from_slice(&seconds.to_bits().to_le_bytes());
        comm::send_to_root(&reply.0);
    }
}

fn objective_at<'a>(objectives: &[&'a dyn Objective], index: usize) -> &'a dyn Objective {
    *objectives.get(index).unwrap_or_else(|| {
        panic!(
            "kestrel-mpi: rank 0 names objective {index}, this rank has {}: the ranks built \
             different tasks",
            objectives.len()
        )
    })
}
