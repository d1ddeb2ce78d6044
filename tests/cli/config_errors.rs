//! Bad input, one test per class of mistake: the real binary must exit 2 with one message
//! naming the file (or `--set`), the key with line and column where the file has it, and what
//! was expected; never panic, never leave a run directory behind.

use crate::common::{kestrel, stderr};

/// Runs `kestrel hover` on a config with `body` (and `extra` arguments) in a temporary
/// directory of its own; asserts exit code 2, a one-message error with each of `expected`, no
/// panic and no run directory. Returns the message.
fn refused(name: &str, body: &str, extra: &[&str], expected: &[&str]) -> String {
    refused_by("hover", name, body, extra, expected)
}

/// [`refused`] for the search command `command` (`hover` or `gait`).
fn refused_by(command: &str, name: &str, body: &str, extra: &[&str], expected: &[&str]) -> String {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join(name);
    std::fs::create_dir_all(&dir).unwrap();
    let config = dir.join("c.toml");
    std::fs::write(&config, body).unwrap();
    let out = dir.join("run");
    let mut args = vec![
        command,
        "--config",
        config.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ];
    args.extend(extra);
    let o = kestrel(&args);
    let msg = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{name}: {msg}");
    assert!(msg.starts_with("error: "), "{name}: {msg}");
    assert_eq!(
        msg.matches("error:").count(),
        1,
        "{name}: one message: {msg}"
    );
    assert!(!msg.contains("panicked"), "{name}: {msg}");
    for e in expected {
        assert!(msg.contains(e), "{name}: expected {e:?} in: {msg}");
    }
    assert!(!out.exists(), "{name}: bad input left a run directory");
    msg
}

const HOVER: &str = "task = \"hover\"\n";

#[test]
fn misspelt_key_in_the_file_is_located_and_the_valid_keys_listed() {
    refused(
        "misspelt",
        "task = \"hover\"\n[search]\nitertions = 3\n",
        &[],
        &[
            "c.toml:3:1",
            "search.itertions",
            "expected one of",
            "`iterations`",
        ],
    );
    refused(
        "unknown-section",
        "task = \"hover\"\n[serach]\neps = 1\n",
        &[],
        &["c.toml:2:2", "serach", "expected one of"],
    );
}

#[test]
fn misspelt_key_in_an_override_names_the_override() {
    refused(
        "set-misspelt",
        HOVER,
        &["--set", "search.epss=0.1"],
        &["--set search.epss", "unknown field", "`eps`"],
    );
}

#[test]
fn wrong_type_in_the_file_is_located() {
    refused(
        "type-file",
        "task = \"hover\"\n[search]\niterations = \"many\"\n",
        &[],
        &["c.toml:3:14", "search.iterations", "expected u64"],
    );
    refused(
        "type-float-for-int",
        "task = \"hover\"\n[env]\nepisode_steps = 1.5\n",
        &[],
        &["c.toml:3:17", "env.episode_steps", "expected u32"],
    );
}

#[test]
fn wrong_type_in_an_override_names_the_override() {
    refused(
        "type-set",
        HOVER,
        &["--set", "search.iterations=\"many\""],
        &["--set search.iterations", "expected u64"],
    );
    // A value made into a table by a dotted override.
    refused(
        "type-set-table",
        HOVER,
        &["--set", "search.eps.x=1"],
        &["--set search.eps", "expected f64"],
    );
}

#[test]
fn out_of_range_values_in_the_file_are_located() {
    for (name, body, at, key) in [
        ("eps", "[search]\neps = 0\n", "c.toml:3:7", "search.eps"),
        (
            "step",
            "[search]\nstep_size = -0.1\n",
            "c.toml:3:13",
            "search.step_size",
        ),
        (
            "iterations",
            "[search]\niterations = 0\n",
            "c.toml:3:14",
            "search.iterations",
        ),
        (
            "episodes",
            "[search]\nepisodes = 0\n",
            "c.toml:3:12",
            "search.episodes",
        ),
        (
            "beta",
            "[search]\nadam_beta1 = 1.0\n",
            "c.toml:3:14",
            "search.adam_beta1",
        ),
        (
            "gusts",
            "[env.gusts]\nscale = -1\n",
            "c.toml:3:9",
            "env.gusts.scale",
        ),
        (
            "array",
            "[env]\ntarget_m = [0, nan, 0]\n",
            "c.toml:3:16",
            "env.target_m[1]",
        ),
        (
            "trim",
            "[policy]\ntrim_collective = 2\n",
            "c.toml:3:19",
            "policy.trim_collective",
        ),
        (
            "eval",
            "[eval]\nepisodes = 0\n",
            "c.toml:3:12",
            "eval.episodes",
        ),
    ] {
        let body = format!("{HOVER}{body}");
        let msg = refused(name, &body, &[], &[at, key]);
        assert!(
            msg.contains("must be"),
            "{name}: says what was expected: {msg}"
        );
    }
}

#[test]
fn out_of_range_values_in_an_override_name_the_override() {
    for (set, key, expected) in [
        ("search.eps=-1", "search.eps", "must be > 0"),
        ("search.step_size=0", "search.step_size", "must be > 0"),
        (
            "search.iterations=0",
            "search.iterations",
            "must be at least 1",
        ),
        ("search.sigma=nan", "search.sigma", "must be > 0"),
        (
            "env.gusts.ar_coefficient=2",
            "env.gusts.ar_coefficient",
            "must be",
        ),
    ] {
        refused(set, HOVER, &["--set", set], &["--set", key, expected]);
    }
}

#[test]
fn nan_or_infinite_initial_parameters_are_refused() {
    refused(
        "nan-file",
        "task = \"hover\"\n[initial]\nelevator_q = nan\n",
        &[],
        &["c.toml:3:14", "initial.elevator_q", "finite"],
    );
    refused(
        "inf-set",
        HOVER,
        &["--set", "initial.elevator_q=-inf"],
        &["--set", "initial.elevator_q", "finite"],
    );
    refused(
        "unknown-param",
        "task = \"hover\"\n[initial]\nelevatorq = 1\n",
        &[],
        &["c.toml:3:13", "initial.elevatorq", "elevator_q"],
    );
}

#[test]
fn missing_urdf_is_located_and_named() {
    refused(
        "urdf-file",
        "task = \"hover\"\n[robot]\nurdf = \"no/such.urdf\"\n",
        &[],
        &["c.toml:3:8", "robot.urdf", "no/such.urdf", "not a file"],
    );
    refused(
        "urdf-set",
        HOVER,
        &["--set", "robot.urdf=no/such.urdf"],
        &["--set", "robot.urdf", "no/such.urdf", "current directory"],
    );
}

#[test]
fn malformed_urdf_names_the_file_and_key() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("urdf-bad-file");
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = dir.join("broken.urdf");
    std::fs::write(&urdf, "<robot name=\"x\"><link name=").unwrap();
    let set = format!("robot.urdf={}", urdf.display());
    refused(
        "urdf-bad",
        HOVER,
        &["--set", &set],
        &["broken.urdf", "robot.urdf"],
    );
}

#[test]
fn invalid_toml_is_located() {
    refused(
        "syntax",
        "task = \"hover\"\n[search\neps = 1\n",
        &[],
        &["c.toml:2:8", "invalid TOML"],
    );
}

#[test]
fn missing_or_wrong_task_is_refused() {
    refused("no-task", "[search]\neps = 1\n", &[], &["c.toml", "`task`"]);
    refused(
        "wrong-task",
        "task = \"gait\"\n",
        &[],
        &["c.toml:1:8", "kestrel gait"],
    );
    refused(
        "bad-task",
        "task = \"hovr\"\n",
        &[],
        &["c.toml:1:8", "task", "`hover`"],
    );
}

#[test]
fn unusable_method_is_refused_before_the_run_starts() {
    // lr-action needs an objective that explores with a Gaussian policy (noise on the
    // actions). The gait's does not, so a gait search with it must be refused before anything
    // runs or is written, whether the method comes from the file or from --set.
    // The config lies in a temporary directory: it names the bundled Aibo by its full path.
    let aibo = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/aibo.urdf");
    let aibo = toml::Value::String(aibo.to_str().unwrap().to_owned());
    let gait = format!("task = \"gait\"\n[robot]\nurdf = {aibo}\n");
    let expected = [
        "search.method",
        "lr-action",
        "gait does not yet",
        "kohl-stone",
    ];
    let message = refused_by(
        "gait",
        "lr-action-file",
        &format!("{gait}[search]\nmethod = \"lr-action\"\n"),
        &[],
        &expected,
    );
    assert!(message.contains("c.toml:5:"), "{message}");
    let message = refused_by(
        "gait",
        "lr-action-set",
        &gait,
        &["--set", "search.method=\"lr-action\""],
        &expected,
    );
    assert!(message.contains("--set"), "{message}");
}

#[test]
fn missing_config_file_is_named() {
    let o = kestrel(&["hover", "--config", "no/such/config.toml", "--quiet"]);
    let msg = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{msg}");
    assert!(msg.contains("no/such/config.toml"), "{msg}");
    assert!(msg.contains("cannot read config"), "{msg}");
}

#[test]
fn malformed_command_lines_exit_2() {
    for args in [
        &["hover"][..],
        &[
            "hover",
            "--config",
            "configs/hover.toml",
            "--set",
            "novalue",
        ],
        &["hover", "--config", "configs/hover.toml", "--threads", "0"],
        &["hover", "--resume", "x", "--out", "y"],
    ] {
        let o = kestrel(args);
        let msg = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {msg}");
        assert!(!msg.contains("panicked"), "{msg}");
    }
}

#[test]
fn eval_refuses_unusable_parameter_files() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("eval-params");
    std::fs::create_dir_all(&dir).unwrap();
    let params = dir.join("params.toml");
    let mut nan_params = String::from("task = \"hover\"\n[params]\n");
    for name in kestrel::policies::HOVER_PARAM_NAMES {
        let value = if name == "elevator_q" { "nan" } else { "0.0" };
        nan_params.push_str(&format!("{name} = {value}\n"));
    }
    for (name, body, expected) in [
        ("nan", nan_params.as_str(), "finite"),
        (
            "typo",
            "task = \"hover\"\n[params]\nelevatorq = 1\n",
            "params.elevatorq",
        ),
        ("task", "task = \"gait\"\n[params]\n", "task"),
        ("syntax", "task = \n", "invalid TOML"),
    ] {
        std::fs::write(&params, body).unwrap();
        let o = kestrel(&[
            "eval",
            "--config",
            "configs/hover.toml",
            "--params",
            params.to_str().unwrap(),
            "--episodes",
            "1",
        ]);
        let msg = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{name}: {msg}");
        assert!(
            msg.contains("params.toml") && msg.contains(expected),
            "{name}: {msg}"
        );
    }
}

#[test]
fn analytic_is_refused_where_the_return_has_no_exact_gradient() {
    // The hover's gradient differentiates rapier's direct integration, not the pipeline's.
    refused(
        "analytic-pipeline",
        HOVER,
        &[
            "--set",
            "search.method=\"analytic\"",
            "--set",
            "env.integrator=\"pipeline\"",
        ],
        &[
            "search.method",
            "\"analytic\"",
            "env.integrator = \"direct\"",
        ],
    );
    // The gait's contacts switch on and off: its return is not differentiable in rapier.
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    let o = kestrel(&[
        "gait",
        "--config",
        "configs/gait.toml",
        "--set",
        "search.method=\"analytic\"",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    let msg = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{msg}");
    for e in ["search.method", "\"analytic\"", "contacts"] {
        assert!(msg.contains(e), "expected {e:?} in: {msg}");
    }
    assert!(!out.exists(), "bad input left a run directory");
}

#[test]
fn a_velocity_command_is_refused_without_its_kind_or_with_two_speeds() {
    // The commanded-velocity keys name the key and what is wrong, from the file or --set.
    let aibo = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/aibo.urdf");
    let aibo = toml::Value::String(aibo.to_str().unwrap().to_owned());
    let gait = format!("task = \"gait\"\n[robot]\nurdf = {aibo}\n");
    let message = refused_by(
        "gait",
        "speed-without-kind",
        &format!("{gait}[objective]\nspeed_m_s = 0.3\n"),
        &[],
        &["objective.speed_m_s", "kind = \"velocity\""],
    );
    assert!(message.contains("c.toml:5:"), "{message}");
    refused_by(
        "gait",
        "two-speeds",
        &format!("{gait}[objective]\nkind = \"velocity\"\nspeed_m_s = 0.3\n"),
        &["--set", "objective.froude=0.25"],
        &["objective.froude", "--set", "not both"],
    );
    refused_by(
        "gait",
        "unknown-kind",
        &format!("{gait}[objective]\nkind = \"walk\"\n"),
        &[],
        &["objective.kind", "max-speed", "velocity"],
    );
}
