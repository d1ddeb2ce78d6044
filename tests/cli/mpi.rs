//! The distributed search under `mpirun` (feature `mpi`; `.ci/run` installs Open MPI and
//! runs these): results byte-identical to one process for any ranks x threads, a killed
//! rank ending the job, resuming with other ranks or none, SIGUSR1 checkpointing, and bad
//! input refused once with exit code 2.

use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use crate::common::{kestrel, kestrel_command, stderr, summary};

/// `mpirun -n RANKS kestrel`, from the workspace root. `--bind-to none`: Open MPI would
/// otherwise pin each rank to one core, and a rank's rollout threads would share it.
/// `--oversubscribe`: more ranks than this machine's cores; `--allow-run-as-root`: CI
/// runs as root.
fn mpirun(ranks: usize) -> Command {
    let mut c = Command::new("mpirun");
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c.args([
        "--oversubscribe",
        "--allow-run-as-root",
        "--bind-to",
        "none",
    ]);
    c.args(["-n", &ranks.to_string(), env!("CARGO_BIN_EXE_kestrel")]);
    c
}

fn succeeded(o: Output, what: &str) -> Output {
    assert!(o.status.success(), "{what}: {}", stderr(&o));
    o
}

/// `kestrel TASK --config CONFIG --set ... --threads T --out OUT --quiet`.
fn search_args(task: &str, sets: &[&str], threads: usize, out: &Path) -> Vec<String> {
    let mut args = vec![
        task.to_owned(),
        "--config".into(),
        format!("configs/{task}.toml"),
    ];
    for s in sets {
        args.extend(["--set".to_owned(), (*s).to_owned()]);
    }
    args.extend([
        "--threads".to_owned(),
        threads.to_string(),
        "--out".to_owned(),
        out.to_str().unwrap().to_owned(),
        "--quiet".to_owned(),
    ]);
    args
}

fn params(dir: &Path) -> Vec<u8> {
    std::fs::read(dir.join("params.toml")).unwrap()
}

/// One process, then every ranks x threads in 1..=3 x 1..=2: params.toml byte-identical.
fn matrix(task: &str, sets: &[&str], name: &str) {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join(name);
    let one = dir.join("one");
    let o = kestrel(
        &search_args(task, sets, 2, &one)
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>(),
    );
    succeeded(o, "one process");
    for ranks in 1..=3 {
        for threads in 1..=2 {
            let out = dir.join(format!("{ranks}x{threads}"));
            let o = mpirun(ranks)
                .args(search_args(task, sets, threads, &out))
                .output()
                .unwrap();
            succeeded(o, &format!("{ranks} ranks x {threads} threads"));
            assert!(
                params(&out) == params(&one),
                "{task}: {ranks} ranks x {threads} threads differ from one process"
            );
            let s = summary(&out);
            assert_eq!(
                (s["ranks"].as_u64(), s["threads_per_rank"].as_u64()),
                (Some(ranks as u64), Some(threads as u64))
            );
        }
    }
}

#[test]
fn hover_is_byte_identical_at_1_2_3_ranks_x_1_2_threads() {
    matrix("hover", &["search.iterations=3"], "mpi-hover");
}

#[test]
fn gait_is_byte_identical_at_1_2_3_ranks_x_1_2_threads() {
    // 2 s episodes: the full 8 s ones are the next test's.
    matrix(
        "gait",
        &["search.iterations=2", "env.episode_s=2.0"],
        "mpi-gait",
    );
}

#[test]
fn the_issues_gait_command_matches_one_process_at_3_ranks() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("mpi-gait-full");
    let sets = ["search.iterations=2"];
    let one = dir.join("one");
    let three = dir.join("three");
    let args = search_args("gait", &sets, 1, &one);
    succeeded(
        kestrel(&args.iter().map(String::as_str).collect::<Vec<_>>()),
        "one",
    );
    let o = mpirun(3)
        .args(search_args("gait", &sets, 1, &three))
        .output()
        .unwrap();
    succeeded(o, "3 ranks");
    assert!(params(&one) == params(&three));
}

/// Rows of history.csv written so far (iterations checkpointed).
fn iterations_done(dir: &Path) -> usize {
    std::fs::read_to_string(dir.join("history.csv"))
        .map_or(0, |t| t.lines().count().saturating_sub(1))
}

/// Waits until `dir`'s run has checkpointed `n` iterations.
fn wait_for_iterations(dir: &Path, n: usize, child: &mut std::process::Child) {
    let start = Instant::now();
    while iterations_done(dir) < n {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before iteration {n}"
        );
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "no iteration {n} in 120 s"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// The process id of `rank` of the job writing `dir`: from /proc, by its environment.
fn pid_of_rank(rank: usize, dir: &Path) -> u32 {
    let want = format!("OMPI_COMM_WORLD_RANK={rank}");
    let dir = dir.to_str().unwrap();
    for entry in std::fs::read_dir("/proc").unwrap().flatten() {
        let Ok(pid) = entry.file_name().to_string_lossy().parse::<u32>() else {
            continue;
        };
        let read = |f: &str| std::fs::read(entry.path().join(f)).unwrap_or_default();
        let cmdline = String::from_utf8_lossy(&read("cmdline")).into_owned();
        let environ = read("environ");
        let has_rank = environ.split(|&b| b == 0).any(|v| v == want.as_bytes());
        if has_rank && cmdline.contains(dir) && !cmdline.starts_with("mpirun") {
            return pid;
        }
    }
    panic!("no process of rank {rank} for {dir}");
}

fn wait_with_deadline(
    child: &mut std::process::Child,
    limit: Duration,
) -> std::process::ExitStatus {
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return status;
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            panic!("mpirun still running {} s after the kill", limit.as_secs());
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

fn resume_args(dir: &Path, threads: usize) -> Vec<String> {
    vec![
        "hover".into(),
        "--resume".into(),
        dir.to_str().unwrap().into(),
        "--threads".into(),
        threads.to_string(),
        "--quiet".into(),
    ]
}

const FAULT_SETS: [&str; 1] = ["search.iterations=8"];

/// The uninterrupted run's params.toml, on one process.
fn uninterrupted(dir: &Path) -> Vec<u8> {
    let one = dir.join("one");
    let args = search_args("hover", &FAULT_SETS, 2, &one);
    succeeded(
        kestrel(&args.iter().map(String::as_str).collect::<Vec<_>>()),
        "uninterrupted",
    );
    params(&one)
}

/// The fault runs' hover search on 2 ranks x 1 thread into `run`, once it has checkpointed
/// 2 iterations (stderr piped, for the message of how it ends).
fn two_ranks_two_iterations_in(run: &Path) -> std::process::Child {
    let mut child = mpirun(2)
        .args(search_args("hover", &FAULT_SETS, 1, run))
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    wait_for_iterations(run, 2, &mut child);
    child
}

/// `kill -SIGNAL pid`, which must succeed.
fn send_signal(signal: &str, pid: u32) {
    let sent = Command::new("kill")
        .args([format!("-{signal}"), pid.to_string()])
        .status()
        .unwrap();
    assert!(sent.success(), "kill -{signal} {pid}");
}

#[test]
fn a_killed_rank_ends_the_job_and_the_run_resumes_on_other_ranks_or_none() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("mpi-kill");
    let want = uninterrupted(&dir);
    let run = dir.join("killed");
    let mut child = two_ranks_two_iterations_in(&run);
    send_signal("KILL", pid_of_rank(1, &run));
    let status = wait_with_deadline(&mut child, Duration::from_secs(60));
    let message = std::io::read_to_string(child.stderr.take().unwrap()).unwrap();
    assert!(!status.success(), "mpirun exited 0 after a rank was killed");
    assert!(
        message.contains("signal 9") || message.contains("Killed"),
        "{message}"
    );
    assert!(
        !run.join("summary.json").exists(),
        "the run finished before the kill"
    );

    // Resumed on one process, and (a copy) on three ranks: both end as the uninterrupted run.
    let copy = dir.join("copy");
    let cp = Command::new("cp")
        .args(["-a", run.to_str().unwrap(), copy.to_str().unwrap()])
        .status()
        .unwrap();
    assert!(cp.success());
    let alone = kestrel(
        &resume_args(&run, 2)
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>(),
    );
    succeeded(alone, "resume without mpirun");
    assert!(
        params(&run) == want,
        "resumed without mpirun: params.toml differs"
    );
    succeeded(
        mpirun(3).args(resume_args(&copy, 1)).output().unwrap(),
        "resume on 3 ranks",
    );
    assert!(
        params(&copy) == want,
        "resumed on 3 ranks: params.toml differs"
    );
    assert_eq!(summary(&copy)["ranks"], 3);
}

#[test]
fn sigusr1_to_mpirun_checkpoints_and_the_run_resumes_byte_identical() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("mpi-usr1");
    let want = uninterrupted(&dir);
    let run = dir.join("stopped");
    let mut child = two_ranks_two_iterations_in(&run);
    send_signal("USR1", child.id());
    let status = wait_with_deadline(&mut child, Duration::from_secs(60));
    let message = std::io::read_to_string(child.stderr.take().unwrap()).unwrap();
    assert_eq!(status.code(), Some(138), "{message}");
    assert!(message.contains("interrupted by SIGUSR1"), "{message}");
    let done = iterations_done(&run);
    assert!((2..8).contains(&done), "{done} iterations checkpointed");
    succeeded(
        mpirun(2).args(resume_args(&run, 1)).output().unwrap(),
        "resume on 2 ranks",
    );
    assert!(params(&run) == want, "resumed: params.toml differs");
}

#[test]
fn bad_input_under_mpirun_is_one_message_and_exit_code_2() {
    let started = Instant::now();
    let o = mpirun(3)
        .args([
            "hover",
            "--config",
            "configs/hover.toml",
            "--set",
            "search.iterations=0",
        ])
        .output()
        .unwrap();
    let message = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{message}");
    assert_eq!(message.matches("search.iterations").count(), 1, "{message}");
    let o = mpirun(2)
        .args(["hover", "--config", "configs/absent.toml"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(started.elapsed() < Duration::from_secs(60));
}

/// `--json` stdout of a command, run by one process and by `ranks` ranks: the same bytes.
fn same_stdout(args: &[&str], ranks: usize) {
    let one = succeeded(
        kestrel_command().args(args).output().unwrap(),
        "one process",
    );
    let many = succeeded(mpirun(ranks).args(args).output().unwrap(), "mpirun");
    assert!(!one.stdout.is_empty());
    assert!(
        one.stdout == many.stdout,
        "{}\n---\n{}",
        String::from_utf8_lossy(&one.stdout),
        String::from_utf8_lossy(&many.stdout)
    );
}

#[test]
fn the_gradient_study_and_eval_are_distributed_and_identical() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("mpi-study");
    let out = dir.to_str().unwrap().to_owned();
    let mut study = vec![
        "gradient",
        "--config",
        "configs/gradient.toml",
        "--json",
        "--quiet",
    ];
    study.extend(["--threads", "1", "--force", "--out", &out]);
    for s in [
        "env.episode_steps=50",
        r#"gradient.estimators=["central", "lr-action", "lr-parameter"]"#,
        "gradient.min_rollouts=24",
        "gradient.max_rollouts=48",
        "gradient.budgets=2",
        "gradient.repetitions=2",
        "gradient.eps_grid=[0.05]",
        "gradient.action_sigmas=[0.05]",
        "gradient.perturbations=12",
        "gradient.reference_episodes=8",
    ] {
        study.extend(["--set", s]);
    }
    same_stdout(&study, 3);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("study.json")).unwrap()).unwrap();
    assert_eq!(json["ranks"], 3);

    let params = dir.join("params.toml");
    let run = dir.join("run");
    let args = search_args(
        "hover",
        &["search.iterations=1", "env.episode_steps=100"],
        2,
        &run,
    );
    succeeded(
        kestrel(&args.iter().map(String::as_str).collect::<Vec<_>>()),
        "hover",
    );
    std::fs::copy(run.join("params.toml"), &params).unwrap();
    let p = params.to_str().unwrap();
    same_stdout(
        &[
            "eval",
            "--config",
            "configs/hover.toml",
            "--params",
            p,
            "--json",
        ],
        2,
    );
}

/// A `--json` study report without its timings (the analytic gradient's measured cost).
fn without_timings(stdout: &[u8]) -> serde_json::Value {
    let mut report: serde_json::Value = serde_json::from_slice(stdout).expect("JSON");
    let cost = report["analytic_cost"]
        .as_object_mut()
        .expect("analytic rows");
    for timed in [
        "measured_rollout_equivalents",
        "rounds",
        "rollout_seconds",
        "gradient_seconds",
    ] {
        cost.remove(timed).expect("a measured figure");
    }
    report
}

#[test]
fn analytic_gradients_under_mpirun_are_identical_at_1_and_2_ranks() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("mpi-analytic");
    // The analytic search: params.toml byte-identical for one process and 1 or 2 ranks.
    let search = |out: &Path| {
        let mut args: Vec<String> = ["hover", "--config", "configs/hover-analytic.toml"]
            .map(String::from)
            .to_vec();
        for s in ["search.iterations=3", "env.episode_steps=100"] {
            args.extend(["--set".to_owned(), s.to_owned()]);
        }
        args.extend(["--threads", "1", "--quiet", "--out"].map(String::from));
        args.push(out.to_str().unwrap().to_owned());
        args
    };
    let one = dir.join("one");
    succeeded(
        kestrel_command().args(search(&one)).output().unwrap(),
        "one",
    );
    for ranks in 1..=2 {
        let out = dir.join(format!("ranks-{ranks}"));
        succeeded(mpirun(ranks).args(search(&out)).output().unwrap(), "mpirun");
        assert!(params(&out) == params(&one), "{ranks} ranks differ");
        assert_eq!(summary(&out)["ranks"].as_u64(), Some(ranks as u64));
    }
    // The study's analytic reference and rows, the same for 1 and 2 ranks (the cost fixed,
    // so that the rows do not follow the machine's load).
    let study = |out: &Path| {
        let mut args: Vec<String> = ["gradient", "--config", "configs/gradient.toml"]
            .map(String::from)
            .to_vec();
        for s in [
            "env.episode_steps=50",
            r#"gradient.estimators=["analytic"]"#,
            r#"gradient.seedings=["fixed"]"#,
            "gradient.min_rollouts=24",
            "gradient.max_rollouts=96",
            "gradient.budgets=2",
            "gradient.repetitions=2",
            "gradient.reference_episodes=9",
            "gradient.analytic_cost=6.5",
        ] {
            args.extend(["--set".to_owned(), s.to_owned()]);
        }
        args.extend(["--threads", "1", "--json", "--quiet", "--out"].map(String::from));
        args.push(out.to_str().unwrap().to_owned());
        args
    };
    let alone = succeeded(
        mpirun(1).args(study(&dir.join("s1"))).output().unwrap(),
        "1 rank",
    );
    let two = succeeded(
        mpirun(2).args(study(&dir.join("s2"))).output().unwrap(),
        "2 ranks",
    );
    let (alone, two) = (without_timings(&alone.stdout), without_timings(&two.stdout));
    assert_eq!(alone["reference"]["estimator"], "analytic");
    assert_eq!(alone["rows"].as_array().unwrap().len(), 2);
    assert_eq!(alone, two);
}

#[test]
fn bench_under_mpirun_adds_the_mpi_object() {
    let o = mpirun(2)
        .args(["bench", "--json", "--rounds", "1", "--threads", "1"])
        .output()
        .unwrap();
    let o = succeeded(o, "bench");
    let out: serde_json::Value = serde_json::from_slice(&o.stdout).expect("stdout is JSON");
    let mpi = &out["mpi"];
    assert_eq!(
        (mpi["ranks"].as_u64(), mpi["threads_per_rank"].as_u64()),
        (Some(2), Some(1))
    );
    for task in ["hover", "gait"] {
        let t = &mpi[task];
        let efficiency = mpi["parallel_efficiency"][task].as_f64().unwrap();
        assert!(efficiency > 0.0 && efficiency == t["parallel_efficiency"].as_f64().unwrap());
        for key in ["bytes_sent_per_iteration", "bytes_received_per_iteration"] {
            assert!(t[key].as_f64().unwrap() > 0.0, "{task} {key}: {t}");
        }
        for key in ["root_only_ms_per_iteration", "mpi_ms_per_iteration"] {
            assert!(t[key].as_f64().unwrap() >= 0.0, "{task} {key}: {t}");
        }
        let predicted = |cores: &str| t["predicted_efficiency"][cores].as_f64().unwrap();
        assert!(
            predicted("16") <= 1.0 && predicted("16") >= predicted("512"),
            "{t}"
        );
    }
    assert!(
        mpi["gait_64x8"]["predicted_efficiency"]["64"]
            .as_f64()
            .unwrap()
            > 0.0
    );
}
