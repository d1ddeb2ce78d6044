//! How many iterations and seconds a gait config's search takes to a 0.43 m/s gait:
//! `TIME_TO_GAIT_SET="key=value key=value" cargo test --test library time_to_gait --
//! --ignored --nocapture` (configs/gait.toml with those overrides, 2 threads). The seconds
//! are only as good as the machine is quiet; the iteration is exact.

use std::path::Path;

use kestrel::commands::bench::quad::seconds_to_target_of;
use kestrel::config::Override;
use kestrel::config::file::load;
use kestrel::optim::LocalEvaluator;
use kestrel::tasks::{GaitConfig, GaitTask, Task};

#[test]
#[ignore]
fn time_to_a_0_43_m_s_gait() {
    let overrides: Vec<Override> = std::env::var("TIME_TO_GAIT_SET")
        .unwrap_or_default()
        .split_whitespace()
        .map(|s| s.parse().unwrap())
        .collect();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/gait.toml");
    let (config, _) = load::<GaitConfig>(&path, &overrides).unwrap();
    let task = GaitTask::new(config).unwrap();
    let evaluator = LocalEvaluator::new(2).unwrap();
    let rollouts_per_iteration = task.search_config().perturbations.unwrap_or(15) + 1;
    match seconds_to_target_of(&task, &evaluator).unwrap() {
        Some((seconds, iteration)) => println!(
            "0.43 m/s at iteration {iteration} ({} rollouts), {seconds:.1} s",
            (iteration + 1) as usize * rollouts_per_iteration * task.search_config().episodes
        ),
        None => println!("0.43 m/s not reached"),
    }
}
