//! What `kestrel bench` reports: the JSON (medians, settings, the machine, every round) and
//! the table printed from it.

use serde_json::{Value, json};

use super::{
    BATCH_ROLLOUTS, DIRECT_EPISODES, Fixtures, GAIT_BATCH_ROLLOUTS, PIPELINE_EPISODES,
    QUAD_EPISODES, Round,
};

/// Each figure over the rounds.
struct Series {
    heli: Vec<f64>,
    heli_pipe: Vec<f64>,
    r1: Vec<f64>,
    rn: Vec<f64>,
    efficiency: Vec<f64>,
    quad_trot: Vec<f64>,
    /// MuJoCo's trot, and kestrel's over MuJoCo's in each round; empty without MuJoCo.
    mujoco_trot: Vec<f64>,
    quad_over_mujoco: Vec<f64>,
    quad_stand: Vec<f64>,
    g1: Vec<f64>,
    gn: Vec<f64>,
    gait_efficiency: Vec<f64>,
    cpu_efficiency: Option<Vec<f64>>,
    gait_cpu_efficiency: Option<Vec<f64>>,
    /// Seconds to the target gait, in rounds that reached it.
    to_target: Vec<f64>,
    analytic_cost: Vec<f64>,
    to_target_iterations: Vec<Option<u64>>,
}

impl Series {
    fn of(rounds: &[Round], threads: usize) -> Self {
        let pick = |f: fn(&Round) -> f64| -> Vec<f64> { rounds.iter().map(f).collect() };
        let n = threads as f64;
        // CPU time per rollout on 1 thread over that on n threads: 1 when parallelism adds
        // no work (locks, spinning, cache traffic), whatever else runs on the machine.
        let cpu_ratio = |f: fn(&Round) -> (Option<f64>, Option<f64>)| -> Option<Vec<f64>> {
            rounds
                .iter()
                .map(|r| match f(r) {
                    (Some(one), Some(all)) => Some(one / all),
                    _ => None,
                })
                .collect()
        };
        Self {
            heli: pick(|r| r.heli_direct),
            analytic_cost: pick(|r| r.analytic_cost),
            heli_pipe: pick(|r| r.heli_pipeline),
            r1: pick(|r| r.rollouts_1t),
            rn: pick(|r| r.rollouts_nt),
            efficiency: rounds
                .iter()
                .map(|r| r.rollouts_nt / (n * r.rollouts_1t))
                .collect(),
            quad_trot: pick(|r| r.quad_trot),
            mujoco_trot: rounds.iter().filter_map(|r| r.mujoco_trot).collect(),
            quad_over_mujoco: rounds
                .iter()
                .filter_map(|r| r.mujoco_trot.map(|m| r.quad_trot / m))
                .collect(),
            quad_stand: pick(|r| r.quad_stand),
            g1: pick(|r| r.gait_1t),
            gn: pick(|r| r.gait_nt),
            gait_efficiency: rounds.iter().map(|r| r.gait_nt / (n * r.gait_1t)).collect(),
            cpu_efficiency: cpu_ratio(|r| (r.cpu_1t, r.cpu_nt)),
            gait_cpu_efficiency: cpu_ratio(|r| (r.gait_cpu_1t, r.gait_cpu_nt)),
            to_target: rounds
                .iter()
                .filter_map(|r| r.to_target.map(|t| t.0))
                .collect(),
            to_target_iterations: rounds.iter().map(|r| r.to_target.map(|t| t.1)).collect(),
        }
    }

    fn medians(&self) -> Value {
        json!({
            "heli_steps_per_s": median(&self.heli),
            "heli_pipeline_steps_per_s": median(&self.heli_pipe),
            "hover_rollouts_per_s_1t": median(&self.r1),
            "hover_rollouts_per_s_nt": median(&self.rn),
            "hover_analytic_gradient_cost": median(&self.analytic_cost),
            "parallel_efficiency": median(&self.efficiency),
            "quad_steps_per_s": median(&self.quad_trot),
            "mujoco_quad_steps_per_s": (!self.mujoco_trot.is_empty())
                .then(|| median(&self.mujoco_trot)),
            "quad_steps_per_s_over_mujoco": (!self.quad_over_mujoco.is_empty())
                .then(|| median(&self.quad_over_mujoco)),
            "quad_standing_steps_per_s": median(&self.quad_stand),
            "gait_rollouts_per_s_1t": median(&self.g1),
            "gait_rollouts_per_s_nt": median(&self.gn),
            "gait_parallel_efficiency": median(&self.gait_efficiency),
            "parallel_cpu_efficiency": self.cpu_efficiency.as_deref().map(median),
            "gait_parallel_cpu_efficiency": self.gait_cpu_efficiency.as_deref().map(median),
            // Only when every round reached the target: a median of the lucky rounds would
            // flatter.
            "gait_seconds_to_0_43": (self.to_target.len() == self.to_target_iterations.len())
                .then(|| median(&self.to_target)),
        })
    }

    fn per_round(&self) -> Value {
        json!({
            "heli_steps_per_s": self.heli,
            "heli_pipeline_steps_per_s": self.heli_pipe,
            "hover_rollouts_per_s_1t": self.r1,
            "hover_rollouts_per_s_nt": self.rn,
            "hover_analytic_gradient_cost": self.analytic_cost,
            "parallel_efficiency": self.efficiency,
            "quad_steps_per_s": self.quad_trot,
            "mujoco_quad_steps_per_s": self.mujoco_trot,
            "quad_steps_per_s_over_mujoco": self.quad_over_mujoco,
            "quad_standing_steps_per_s": self.quad_stand,
            "gait_rollouts_per_s_1t": self.g1,
            "gait_rollouts_per_s_nt": self.gn,
            "gait_parallel_efficiency": self.gait_efficiency,
            "parallel_cpu_efficiency": self.cpu_efficiency,
            "gait_parallel_cpu_efficiency": self.gait_cpu_efficiency,
            "gait_seconds_to_0_43": self.to_target,
            "gait_iterations_to_0_43": self.to_target_iterations,
        })
    }
}

const NOTES: [&str; 7] = [
    "mujoco_quad_steps_per_s: MuJoCo (Python's mujoco package: KESTREL_PYTHON, else python3; \
     null when it is not installed) stepping the same URDF through the joint targets kestrel's \
     default gait sent in one trotting episode (free base, flat floor, kestrel's time step, \
     damping, armature, contact shapes and friction; position actuators with kestrel's gains \
     and effort), one mj_step call per control step, the median of 5 episodes per round; \
     quad_steps_per_s_over_mujoco: the median of each round's own ratio",
    "gait_seconds_to_0_43: wall seconds of search of configs/gait.toml (built in) on the \
     bundled Aibo, on all threads, until the current gait's mean forward speed on the \
     iteration's scenarios first reaches 0.43 m/s without a fall, that iteration included \
     (checkpoint writes excluded); null unless every round reached it",
    "parallel_cpu_efficiency: CPU seconds per rollout on 1 thread over those on n threads \
     (Linux schedstat); unlike the wall-clock efficiency it does not depend on other jobs \
     taking cores; it is an upper bound on the wall-clock figure of an idle machine (which \
     also pays for idle threads at the end of a batch)",
    "quad_steps_per_s: physics steps per second of the bundled Aibo trotting with the default \
     gait on flat ground, contacts and the servo model on, one thread",
    "gait rollouts: one 8 s trotting episode each, on worlds reused per worker",
    "parallel_efficiency: hover; gait_parallel_efficiency: gait",
    "heli_steps_per_s: physics steps (0.01 s) per second of HoverEnv::step, one thread, flying \
     the weak baseline in the default gusts (hover model forces, crash rule and controller \
     included)",
];

fn settings(f: &Fixtures, rounds: u16) -> Value {
    let (heli, quad) = (&f.hover_config, &f.quad_config);
    json!({
        "threads": f.threads,
        "rounds": rounds,
        "dt_s": heli.substep_s(),
        "control_period_s": heli.control_period_s,
        "episode_steps": heli.episode_steps,
        "solver_iterations": f.pipeline.solver_iterations(),
        "heli_path": "direct: rapier's public integration functions while airborne, the full \
                      PhysicsPipeline::step when the ground is within reach",
        "ground_depth_m": heli.ground_depth_m,
        "heli_episodes_per_round": DIRECT_EPISODES,
        "pipeline_episodes_per_round": PIPELINE_EPISODES,
        "batch_rollouts": BATCH_ROLLOUTS,
        "policy": "weak baseline",
        "quad_dt_s": round6(quad.dt),
        "quad_solver_iterations": quad.solver_iterations,
        "quad_pgs_iterations": quad.pgs_iterations,
        "quad_control_substeps": quad.control_substeps,
        "quad_episode_s": round6(quad.episode_s),
        "quad_episodes_per_round": QUAD_EPISODES,
        "mujoco": f.mujoco.as_ref().map(super::mujoco::MujocoBench::describe),
        "gait_batch_rollouts": GAIT_BATCH_ROLLOUTS,
        "time_to_gait_config": "configs/gait.toml",
        "time_to_gait_target_m_s": super::quad::TARGET_SPEED_M_S,
    })
}

/// The whole report: medians first, then notes, settings, the machine and every round.
pub(super) fn json(
    rounds: &[Round],
    fixtures: &Fixtures,
    round_count: u16,
    loads: [Option<f64>; 2],
) -> anyhow::Result<Value> {
    let series = Series::of(rounds, fixtures.threads);
    let mut out = series.medians();
    let object = out
        .as_object_mut()
        .ok_or_else(|| anyhow::anyhow!("the medians are an object"))?;
    object.insert("notes".into(), json!(NOTES));
    object.insert("settings".into(), settings(fixtures, round_count));
    // warm_and_check refuses to report anything otherwise.
    object.insert("results_identical_across_threads".into(), json!(true));
    object.insert(
        "machine".into(),
        json!({
            "cpus": std::thread::available_parallelism().map_or(1, |n| n.get()),
            "load_average_before": loads[0],
            "load_average_after": loads[1],
        }),
    );
    object.insert("per_round".into(), series.per_round());
    Ok(out)
}

/// An f32 setting as the decimal it was written as (0.005, not 0.004999999888241291).
fn round6(x: f32) -> f64 {
    (f64::from(x) * 1e6).round() / 1e6
}

/// The median of `values` (the mean of the middle two for an even count).
pub(super) fn median(values: &[f64]) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

/// The 1-minute load average, where the system reports one (Linux), to show how busy a
/// shared machine was.
pub(super) fn load_average() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/loadavg").ok()?;
    text.split_whitespace().next()?.parse().ok()
}

/// The table `kestrel bench` prints without `--json`.
pub(super) fn print_table(out: &Value, threads: usize) {
    let f = |key: &str| out[key].as_f64().unwrap_or(f64::NAN);
    let s = &out["settings"];
    let lines = [
        format!(
            "kestrel bench: medians of {} interleaved rounds, {threads} threads for _nt",
            s["rounds"]
        ),
        format!(
            "  helicopter, direct path    {:>12.0} steps/s   (dt {} s)",
            f("heli_steps_per_s"),
            s["dt_s"]
        ),
        format!(
            "  helicopter, full pipeline  {:>12.0} steps/s   ({} solver iterations)",
            f("heli_pipeline_steps_per_s"),
            s["solver_iterations"]
        ),
        format!(
            "  hover rollouts, 1 thread   {:>12.1} /s        ({} steps each)",
            f("hover_rollouts_per_s_1t"),
            s["episode_steps"]
        ),
        format!(
            "  hover analytic gradient    {:>12.2} rollouts (12 dual lanes; central differences: 24)",
            f("hover_analytic_gradient_cost")
        ),
        format!(
            "  hover rollouts, {threads} threads  {:>12.1} /s        (parallel efficiency {:.3})",
            f("hover_rollouts_per_s_nt"),
            f("parallel_efficiency")
        ),
        format!(
            "  quadruped, trotting        {:>12.0} steps/s   (dt {} s, {} solver x {} PGS iterations)",
            f("quad_steps_per_s"),
            s["quad_dt_s"],
            s["quad_solver_iterations"],
            s["quad_pgs_iterations"]
        ),
        match out["mujoco_quad_steps_per_s"].as_f64() {
            Some(mujoco) => format!(
                "  MuJoCo, the same trot      {mujoco:>12.0} steps/s   (kestrel/MuJoCo {:.3}; MuJoCo {})",
                f("quad_steps_per_s_over_mujoco"),
                s["mujoco"]["version"]
            ),
            None => "  MuJoCo, the same trot      (Python's mujoco package not found)".into(),
        },
        format!(
            "  quadruped, standing        {:>12.0} steps/s",
            f("quad_standing_steps_per_s")
        ),
        format!(
            "  gait rollouts, 1 thread    {:>12.2} /s        ({} s each)",
            f("gait_rollouts_per_s_1t"),
            s["quad_episode_s"]
        ),
        format!(
            "  gait rollouts, {threads} threads   {:>12.2} /s        (parallel efficiency {:.3})",
            f("gait_rollouts_per_s_nt"),
            f("gait_parallel_efficiency")
        ),
        format!(
            "  search to a 0.43 m/s gait  {:>12.1} s         (configs/gait.toml, {threads} threads)",
            f("gait_seconds_to_0_43")
        ),
        format!(
            "  CPU time per rollout, 1 thread over {threads} threads: hover {:.3}, gait {:.3}",
            f("parallel_cpu_efficiency"),
            f("gait_parallel_cpu_efficiency")
        ),
    ];
    for line in lines {
        println!("{line}");
    }
    let m = &out["machine"];
    println!(
        "  load average before/after: {} / {} on {} cpus",
        m["load_average_before"], m["load_average_after"], m["cpus"]
    );
}
