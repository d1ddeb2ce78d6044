//! What happens when a run goes wrong, driven through the real binary: Ctrl-C and SIGTERM
//! (checkpoint, exit 130/143, resume to a byte-identical result), kill -9 at any moment
//! (a readable, resumable directory), diverging parameters (failed rollouts, the search goes
//! on), non-finite steps (no params.toml), completed runs (never overwritten unless forced),
//! and resumes with a different config or an edited URDF (refused).

use crate::common::{kestrel, kestrel_command, stderr, summary};

use std::path::Path;
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use kestrel::checkpoint::Checkpoint;

/// A run long enough to interrupt (about 40 short iterations), short enough for CI.
const RUN: [&str; 10] = [
    "--set",
    "search.iterations=40",
    "--set",
    "search.episodes=2",
    "--set",
    "env.episode_steps=150",
    "--set",
    "eval.episodes=2",
    "--quiet",
    "--threads=2",
];

/// Common seeding with backtracking, a scaled first step and a selection set: what a
/// resumed run needs beyond theta and Adam's moments (the best iterate so far, the step
/// scale) is in play.
const GUARDED: [&str; 8] = [
    "--set",
    "search.seeding=\"common\"",
    "--set",
    "search.backtracks=3",
    "--set",
    "search.first_step_gain=0.5",
    "--set",
    "search.selection_episodes=2",
];

fn hover_args(out: &Path) -> Vec<String> {
    hover_args_with(out, &[])
}

fn hover_args_with(out: &Path, extra: &[&str]) -> Vec<String> {
    let mut args: Vec<String> = ["hover", "--config", "configs/hover.toml", "--out"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    args.push(out.to_str().unwrap().to_owned());
    args.extend(RUN.iter().chain(extra).map(|s| s.to_string()));
    args
}

fn spawn(args: &[String]) -> Child {
    kestrel_command()
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the kestrel binary starts")
}

fn resume_args(dir: &Path) -> Vec<String> {
    vec![
        "hover".into(),
        "--resume".into(),
        dir.to_str().unwrap().into(),
        "--quiet".into(),
    ]
}

/// Rows of history.csv (0 while it does not exist).
fn history_rows(dir: &Path) -> usize {
    std::fs::read_to_string(dir.join("history.csv"))
        .map_or(0, |t| t.lines().count().saturating_sub(1))
}

/// Waits until history.csv has at least `rows` rows; panics if the run ends first.
fn wait_for_rows(child: &mut Child, dir: &Path, rows: usize) {
    let start = Instant::now();
    while history_rows(dir) < rows {
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the run ended ({status}) before {rows} iterations were written");
        }
        assert!(start.elapsed() < Duration::from_secs(120), "no progress");
        std::thread::sleep(Duration::from_millis(2));
    }
}

fn send(child: &Child, signal: &str) {
    let status = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(status.success());
}

fn finish(child: Child) -> Output {
    child.wait_with_output().unwrap()
}

/// history.csv without its `seconds` column (wall time differs between runs).
fn history_without_time(dir: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(dir.join("history.csv")).unwrap();
    text.lines()
        .map(|l| {
            let mut cols: Vec<&str> = l.split(',').collect();
            cols.remove(5);
            cols.join(",")
        })
        .collect()
}

/// An uninterrupted reference run into `dir`.
fn reference(dir: &Path) {
    reference_with(dir, &[]);
}

fn reference_with(dir: &Path, extra: &[&str]) {
    let args = hover_args_with(dir, extra);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = kestrel(&args);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// Asserts `resumed` ended exactly as the uninterrupted `reference`.
fn assert_same_run(resumed: &Path, reference: &Path) {
    assert_eq!(
        std::fs::read(resumed.join("params.toml")).unwrap(),
        std::fs::read(reference.join("params.toml")).unwrap(),
        "params.toml differs from the uninterrupted run's"
    );
    assert_eq!(
        history_without_time(resumed),
        history_without_time(reference)
    );
    let (a, b) = (summary(resumed), summary(reference));
    for key in ["iterations", "rollouts", "failed_rollouts"] {
        assert_eq!(a[key], b[key], "{key}");
    }
    for block in ["initial", "final", "eval"] {
        assert_eq!(a[block], b[block], "{block}");
    }
}

/// Stops a run with `signal` after a few iterations and checks what it leaves; returns
/// the iterations it saved.
fn interrupt_with(signal: &str, code: i32, dir: &Path) -> u64 {
    interrupt_run(signal, code, dir, &[])
}

fn interrupt_run(signal: &str, code: i32, dir: &Path, extra: &[&str]) -> u64 {
    let mut child = spawn(&hover_args_with(dir, extra));
    wait_for_rows(&mut child, dir, 3);
    send(&child, signal);
    let o = finish(child);
    let msg = stderr(&o);
    assert_eq!(o.status.code(), Some(code), "{msg}");
    let hint = format!("kestrel hover --resume {}", dir.display());
    assert!(msg.contains(&hint), "says how to resume: {msg}");
    assert!(msg.contains(&format!("SIG{signal}")), "{msg}");
    assert!(!dir.join("summary.json").exists());
    assert!(!dir.join("params.toml").exists());
    let checkpoint = Checkpoint::read(dir, "hover").expect("a readable checkpoint");
    let done = checkpoint.state.iteration;
    assert!((3..40).contains(&done), "saved {done} iterations");
    assert_eq!(history_rows(dir) as u64, done);
    assert!(
        msg.contains(&format!("after {done} of 40 iterations")),
        "{msg}"
    );
    done
}

#[test]
fn sigint_checkpoints_and_resume_ends_byte_identical() {
    let tmp = tempfile::tempdir().unwrap();
    let (run, whole) = (tmp.path().join("int"), tmp.path().join("int-ref"));
    reference(&whole);
    let done = interrupt_with("INT", 130, &run);

    // A new run into the unfinished directory is refused: it would destroy the checkpoint.
    let args = hover_args(&run);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = kestrel(&args);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--resume"), "{}", stderr(&o));

    let o = finish(spawn(&resume_args(&run)));
    assert!(o.status.success(), "{}", stderr(&o));
    assert_same_run(&run, &whole);
    assert_eq!(summary(&run)["resumed_at"], serde_json::json!([done]));
}

#[test]
fn sigterm_checkpoints_and_resume_ends_byte_identical_on_another_thread_count() {
    let tmp = tempfile::tempdir().unwrap();
    let (run, whole) = (tmp.path().join("term"), tmp.path().join("term-ref"));
    reference(&whole);
    interrupt_with("TERM", 143, &run);
    // Resuming with the same config given again (and one thread instead of two) is fine.
    let mut args = hover_args(&run);
    let at = args.iter().position(|a| a == "--out").unwrap();
    args[at] = "--resume".into();
    args.retain(|a| a != "--threads=2");
    args.push("--threads=1".into());
    let o = finish(spawn(&args));
    assert!(o.status.success(), "{}", stderr(&o));
    assert_same_run(&run, &whole);
    assert_eq!(summary(&run)["threads"], 1);
}

#[test]
fn resume_with_backtracking_and_a_selection_set_ends_byte_identical() {
    let tmp = tempfile::tempdir().unwrap();
    let (run, whole) = (tmp.path().join("guarded"), tmp.path().join("guarded-ref"));
    reference_with(&whole, &GUARDED);
    let done = interrupt_run("INT", 130, &run, &GUARDED);
    let checkpoint = Checkpoint::read(&run, "hover").unwrap();
    let best = checkpoint
        .state
        .best
        .expect("the best iterate is checkpointed");
    assert!(best.iteration < done);
    let o = finish(spawn(&resume_args(&run)));
    assert!(o.status.success(), "{}", stderr(&o));
    assert_same_run(&run, &whole);
    let s = summary(&run);
    assert_eq!(s["final"]["selection"]["scenarios"], "selection");
    assert_eq!(s["final"]["selection"]["episodes"], 2);
}

/// Every file in a killed run's directory is whole: the checkpoint reads back and agrees
/// with history.csv, which is complete CSV; nothing claims the run is complete.
fn assert_readable(dir: &Path) {
    let checkpoint = Checkpoint::read(dir, "hover").expect("a readable checkpoint");
    let done = checkpoint.state.iteration as usize;
    // The checkpoint is written before history.csv: the kill may fall between the two.
    let rows = history_rows(dir);
    assert!(
        rows == done || rows + 1 == done,
        "{rows} rows, {done} iterations"
    );
    if rows > 0 {
        let text = std::fs::read_to_string(dir.join("history.csv")).unwrap();
        assert!(text.ends_with('\n'));
        let columns = text.lines().next().unwrap().split(',').count();
        assert!(text.lines().all(|l| l.split(',').count() == columns));
    }
    let config = std::fs::read_to_string(dir.join("config.toml")).unwrap();
    config.parse::<toml::Table>().expect("config.toml parses");
    assert!(!dir.join("summary.json").exists());
}

#[test]
fn kill_9_at_any_moment_leaves_a_resumable_directory() {
    let tmp = tempfile::tempdir().unwrap();
    let (run, whole) = (tmp.path().join("kill"), tmp.path().join("kill-ref"));
    reference(&whole);
    let mut child = spawn(&hover_args(&run));
    wait_for_rows(&mut child, &run, 2);
    child.kill().unwrap();
    finish(child);
    assert_readable(&run);
    // Kill the resumed runs too, at moments that fall anywhere in an iteration.
    for delay_ms in [0, 7, 23, 61, 5, 97] {
        let child = spawn(&resume_args(&run));
        std::thread::sleep(Duration::from_millis(delay_ms));
        let mut child = child;
        child.kill().unwrap();
        finish(child);
        if run.join("summary.json").exists() {
            break;
        }
        assert_readable(&run);
    }
    if !run.join("summary.json").exists() {
        let o = finish(spawn(&resume_args(&run)));
        assert!(o.status.success(), "{}", stderr(&o));
    }
    assert_same_run(&run, &whole);
}

/// A short complete run (6 iterations) into `dir` with `extra` arguments.
fn short_run(dir: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "hover",
        "--config",
        "configs/hover.toml",
        "--out",
        dir.to_str().unwrap(),
        "--set",
        "search.iterations=6",
        "--set",
        "search.episodes=2",
        "--set",
        "env.episode_steps=100",
        "--set",
        "eval.episodes=2",
        "--quiet",
    ];
    args.extend(extra);
    kestrel(&args)
}

#[test]
fn diverging_parameters_are_failed_rollouts_and_the_search_goes_on() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("diverge");
    // A pitch-rate gain of 1e6 flips the helicopter over within a second in every rollout.
    let o = short_run(&dir, &["--set", "initial.elevator_q=1e6"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = summary(&dir);
    let rollouts = s["rollouts"].as_u64().unwrap();
    let failed = s["failed_rollouts"].as_u64().unwrap();
    assert_eq!(s["iterations"], 6, "the search went on");
    assert!(failed > 0 && failed <= rollouts, "{failed} of {rollouts}");
    assert_eq!(
        failed,
        s["terminated_rollouts"].as_u64().unwrap() + s["diverged_rollouts"].as_u64().unwrap()
    );
    // Failures are scored with the crash penalty: finite returns everywhere.
    for block in ["initial", "final"] {
        assert!(
            s[block]["objective"].as_f64().unwrap().is_finite(),
            "{block}"
        );
    }
    assert!(s["eval"]["crashes"].as_u64().unwrap() > 0);
    let history = std::fs::read_to_string(dir.join("history.csv")).unwrap();
    let per_iteration: u64 = history
        .lines()
        .skip(1)
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            c[6].parse::<u64>().unwrap() + c[7].parse::<u64>().unwrap()
        })
        .sum();
    assert_eq!(per_iteration, failed);
    // The parameters stay finite and usable.
    let params = dir.join("params.toml");
    let o = kestrel(&[
        "eval",
        "--config",
        "configs/hover.toml",
        "--params",
        params.to_str().unwrap(),
        "--episodes",
        "1",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn a_step_to_infinity_stops_the_run_without_writing_params() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("inf-step");
    let o = short_run(
        &dir,
        &[
            "--set",
            "search.step_rule=\"fixed\"",
            "--set",
            "search.step_size=1e308",
        ],
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("non-finite parameter"),
        "{}",
        stderr(&o)
    );
    assert!(!dir.join("params.toml").exists());
    assert!(!dir.join("summary.json").exists());
    // The checkpoint keeps the last finite state.
    let checkpoint = Checkpoint::read(&dir, "hover").unwrap();
    assert!(checkpoint.state.theta.iter().all(|v| v.is_finite()));
}

#[test]
fn completed_runs_are_kept_unless_forced() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("force");
    let o = short_run(&dir, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let before = std::fs::read(dir.join("params.toml")).unwrap();
    std::fs::write(dir.join("notes.txt"), "mine").unwrap();

    let o = short_run(&dir, &["--set", "search.seed=7"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--force"), "{}", stderr(&o));
    assert_eq!(std::fs::read(dir.join("params.toml")).unwrap(), before);

    let o = kestrel(&["hover", "--resume", dir.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("complete"), "{}", stderr(&o));

    let o = short_run(&dir, &["--set", "search.seed=7", "--force"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_ne!(std::fs::read(dir.join("params.toml")).unwrap(), before);
    assert_eq!(summary(&dir)["seed"], 7);
    assert!(
        dir.join("notes.txt").exists(),
        "--force removes only the run's files"
    );
}

#[test]
fn resume_refuses_another_config_an_edited_urdf_or_a_damaged_checkpoint() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("refuse");
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = dir.join("heli.urdf");
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/helicopter.urdf"),
        &urdf,
    )
    .unwrap();
    let run = dir.join("run");
    let set_urdf = format!("robot.urdf={}", urdf.display());
    let o = short_run(&run, &["--set", &set_urdf]);
    assert!(o.status.success(), "{}", stderr(&o));
    // Without summary.json the run is unfinished (as if killed during its last writes).
    std::fs::remove_file(run.join("summary.json")).unwrap();
    let run_s = run.to_str().unwrap();

    let o = kestrel(&["hover", "--resume", run_s, "--set", "search.eps=0.1"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--set search.eps"), "{}", stderr(&o));

    let o = kestrel(&[
        "hover",
        "--resume",
        run_s,
        "--config",
        "configs/hover.toml",
        "--set",
        &set_urdf,
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let msg = stderr(&o);
    // The file's defaults differ from the run's overrides; the first differing key is named.
    assert!(
        msg.contains("env.episode_steps") && msg.contains("started with 100"),
        "{msg}"
    );

    let mut text = std::fs::read_to_string(&urdf).unwrap();
    text.push_str("<!-- edited -->\n");
    std::fs::write(&urdf, text).unwrap();
    let o = kestrel(&["hover", "--resume", run_s]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("changed since the run"),
        "{}",
        stderr(&o)
    );

    let checkpoint = run.join("checkpoint.toml");
    let text = std::fs::read_to_string(&checkpoint).unwrap();
    std::fs::write(&checkpoint, &text[..text.len() / 2]).unwrap();
    let o = kestrel(&["hover", "--resume", run_s]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("checkpoint.toml"), "{}", stderr(&o));
    assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));

    let o = kestrel(&["hover", "--resume", dir.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("no checkpoint.toml"), "{}", stderr(&o));
}
