//! `kestrel export` writes a gait run's gait as what a robot plays, and what it writes
//! walks the robot: played back open loop in the simulator, the exported trajectory gets
//! the run's speed back.

use crate::common::{kestrel, short_gait_run, stderr, summary};
use kestrel_config::Validate;

use std::path::Path;

use kestrel_config::file::load;
use kestrel_sim::run_episode;
use kestrel_tasks::gait::{GaitPlayback, PlaybackPolicy, joint_names, joint_slots};
use kestrel_tasks::{GaitConfig, GaitTask, Task};

/// A short gait run (one iteration of two policies, one 3 s held-out episode) in `dir`.
fn gait_run(dir: &Path) {
    let o = short_gait_run(dir, 3.0, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// The run's final parameters, in the gait's order.
fn read_params(dir: &Path) -> Vec<f64> {
    let text = std::fs::read_to_string(dir.join("params.toml")).unwrap();
    let table: toml::Table = toml::from_str(&text).unwrap();
    kestrel_policies::GAIT_PARAM_NAMES
        .iter()
        .map(|name| table["params"][*name].as_float().unwrap())
        .collect()
}

/// A trajectory.csv row: its segment, time (s) and 12 joint targets (rad).
type Row = (String, f64, [f32; 12]);

/// trajectory.csv's header and rows by segment: (joint names, [(segment, time, angles)]).
fn read_trajectory(path: &Path) -> (Vec<String>, Vec<Row>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    assert_eq!(header[..2], ["segment", "time_s"]);
    let rows = lines
        .map(|line| {
            let cells: Vec<&str> = line.split(',').collect();
            assert_eq!(cells.len(), 14, "{line}");
            let q = std::array::from_fn(|j| cells[2 + j].parse().unwrap());
            (cells[0].to_owned(), cells[1].parse().unwrap(), q)
        })
        .collect();
    (header[2..].to_vec(), rows)
}

/// The exported gait as `out`'s trajectory.csv and playback.toml give it, checking the
/// layout: one stand row, the transition, the cycle, at the control rate, joints by name.
fn read_export(out: &Path, task: &GaitTask) -> GaitPlayback {
    let (joints, rows) = read_trajectory(&out.join("trajectory.csv"));
    assert_eq!(
        joints,
        joint_names(task.robot()),
        "joints by their URDF names"
    );
    let playback: toml::Table =
        toml::from_str(&std::fs::read_to_string(out.join("playback.toml")).unwrap()).unwrap();
    let float = |key: &str| playback[key].as_float().unwrap() as f32;
    let count = |key: &str| playback[key].as_integer().unwrap() as usize;
    let segment = |name: &str| -> Vec<[f32; 12]> {
        rows.iter().filter(|r| r.0 == name).map(|r| r.2).collect()
    };
    let (stand, transition, cycle) = (segment("stand"), segment("transition"), segment("cycle"));
    assert_eq!(stand.len(), 1);
    let segments = 1 + transition.len() + cycle.len();
    assert_eq!(rows.len(), segments, "no other segments");
    assert_eq!(cycle.len(), count("cycle_steps"));
    // Time stamps at the control rate (100 Hz), the cycle right after the transition.
    let times: Vec<f64> = rows[1..].iter().map(|r| r.1).collect();
    assert!(
        times.windows(2).all(|w| (w[1] - w[0] - 0.01).abs() < 1e-9),
        "{times:?}"
    );
    GaitPlayback {
        joint_names: joints,
        joint_slots: joint_slots(task.robot()),
        control_dt_s: float("control_dt_s"),
        period_s: float("period_s"),
        stand: stand[0],
        transition,
        cycle,
        cycle_periods: count("cycle_periods"),
        servos: task.robot().servos,
        velocity_feedforward: true,
        torque_speed_line: true,
    }
}

/// `gait` played open loop on `task`'s robot from seed `seed`: its speed, m/s.
fn replayed_speed(task: &GaitTask, gait: &GaitPlayback, seed: u64) -> f64 {
    let mut env = task.gait().env();
    env.set_initial_joints(gait.stand);
    let replayed = run_episode(&mut env, seed, &mut PlaybackPolicy(gait), &mut ()).outcome;
    assert!(!replayed.fell, "{replayed:?}");
    f64::from(replayed.speed_m_s)
}

#[test]
fn the_exported_gait_replayed_open_loop_walks_at_the_run_s_speed() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    gait_run(&dir);
    let o = kestrel(&["export", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = dir.join("export");
    let printed = String::from_utf8_lossy(&o.stdout);
    for name in ["trajectory.csv", "joints.csv", "playback.toml"] {
        let path = out.join(name);
        assert!(printed.contains(&*path.to_string_lossy()), "{printed}");
    }
    let (config, _) = load::<GaitConfig>(&dir.join("config.toml"), &[]).unwrap();
    let task = GaitTask::new(config.clone()).unwrap();
    let gait = read_export(&out, &task);
    // The run's held-out episode (its one eval seed), replayed from the export.
    let seed = task.held_out_seeds(1)[0];
    let run_speed = summary(&dir)["eval"]["speed_m_s"].as_f64().unwrap();
    let ratio = replayed_speed(&task, &gait, seed) / run_speed;
    assert!(run_speed > 0.05, "{run_speed}");
    println!("replayed / run speed = {ratio}");
    assert!((ratio - 1.0).abs() < 0.02, "replayed / run speed = {ratio}");
    // Long enough for the cycle to come round twice, against the gait watched as long.
    let mut config = config.into_inner();
    config.env.episode_s = gait.cycle_start_s() + 2.5 * gait.cycle_s();
    let long = GaitTask::new(config.validated().unwrap()).unwrap();
    let watched = long.watch(&read_params(&dir), seed).unwrap().metrics;
    let ratio = replayed_speed(&long, &gait, seed) / f64::from(watched.speed_m_s);
    println!("looped / watched speed = {ratio}");
    assert!(
        (ratio - 1.0).abs() < 0.02,
        "looped / watched speed = {ratio}"
    );
    // The transition and cycle are what the controller sent, to the bit.
    let mut controller = task.gait().controller(&read_params(&dir)).unwrap();
    controller.reset();
    let mut time = 0.0;
    for row in gait.transition.iter().chain(&gait.cycle) {
        assert_eq!(controller.targets(time), *row);
        time += gait.control_dt_s;
    }
    check_joints_csv(&out.join("joints.csv"), &task);
}

/// joints.csv: one row per joint, the gains and limits the simulation used.
fn check_joints_csv(path: &Path, task: &GaitTask) {
    let joints_csv = std::fs::read_to_string(path).unwrap();
    let lines: Vec<&str> = joints_csv.lines().collect();
    assert_eq!(lines.len(), 13);
    let first = &task.robot().servos[0];
    let cells: Vec<f32> = lines[1]
        .split(',')
        .skip(1)
        .map(|c| c.parse().unwrap())
        .collect();
    assert_eq!(
        cells,
        [
            first.limits[0],
            first.limits[1],
            first.kp,
            first.kd,
            first.effort,
            first.velocity,
            first.damping
        ]
    );
}

#[test]
fn the_ros2_export_writes_joint_trajectory_messages_and_gains() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    gait_run(&dir);
    let out = tmp.path().join("ros");
    let o = kestrel(&[
        "export",
        dir.to_str().unwrap(),
        "--format",
        "ros2-yaml",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let read = |name: &str| std::fs::read_to_string(out.join(name)).unwrap();
    let playback: toml::Table = toml::from_str(&read("playback.toml")).unwrap();
    let steps = |key: &str| playback[key].as_integer().unwrap() as usize;
    let (start, cycle, joints) = (read("start.yaml"), read("cycle.yaml"), read("joints.yaml"));
    assert_eq!(
        start.matches("time_from_start:").count(),
        steps("transition_steps")
    );
    // The cycle closes on its first point one control period after its last.
    assert_eq!(
        cycle.matches("time_from_start:").count(),
        steps("cycle_steps") + 1
    );
    let names = playback["joints"].as_array().unwrap();
    assert_eq!(names.len(), 12);
    for name in names {
        let name = name.as_str().unwrap();
        assert!(start.contains(&format!("  - {name}\n")), "{name}");
        assert!(joints.contains(&format!("  {name}: {{p: ")), "{name}");
    }
    assert!(start.contains("header:\n  stamp:\n    sec: 0\n    nanosec: 0\n"));
    let positions = start.lines().find(|l| l.contains("positions:")).unwrap();
    assert_eq!(positions.matches(',').count(), 11, "{positions}");
    assert!(
        !out.join("trajectory.csv").exists(),
        "only the format asked for"
    );
}

#[test]
fn export_refuses_what_is_not_a_gait_run() {
    let tmp = tempfile::tempdir().unwrap();
    let o = kestrel(&["export", tmp.path().to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("not a kestrel run directory"),
        "{}",
        stderr(&o)
    );
    std::fs::copy("configs/hover.toml", tmp.path().join("config.toml")).unwrap();
    let o = kestrel(&["export", tmp.path().to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("this is a hover run"), "{}", stderr(&o));
}
