//! MuJoCo's pace on the same robot and trot, when Python has the `mujoco` package: the
//! bundled Aibo trotting the default gait, as `quad_steps_per_s` measures kestrel.
//!
//! kestrel records the joint targets its gait controller sends over one trotting episode;
//! `mujoco_trot.py` builds the same URDF in MuJoCo (free base, flat floor, kestrel's damping,
//! armature, time step, contact shapes and friction; the servos as position actuators with
//! kestrel's gains and effort) and times MuJoCo stepping through those targets, one `mj_step`
//! call per control step. The Python is `KESTREL_PYTHON`, else `python3`.

use std::io::Write;
use std::process::{Command, Stdio};

use kestrel_sim::Observer;
use kestrel_sim::Step;
use kestrel_sim::quadruped::{AIBO_URDF, QuadrupedEnv, QuadrupedObservation};
use kestrel_tasks::gait::GaitObjective;
use serde_json::{Value, json};

/// The script MuJoCo runs in.
const SCRIPT: &str = include_str!("mujoco_trot.py");

/// Timed episodes per round, of which the round keeps the median.
const REPEATS: usize = 5;

/// Where MuJoCo runs, and the robot and trot it steps.
pub struct MujocoBench {
    python: String,
    version: String,
    setup: Value,
}

/// The joint targets of every control step.
struct Targets(Vec<[f32; 12]>);

impl Observer<QuadrupedEnv> for Targets {
    fn on_step(&mut self, _: &QuadrupedEnv, action: &[f32; 12], _: &Step<QuadrupedObservation>) {
        self.0.push(*action);
    }
}

impl MujocoBench {
    /// The benchmark of `gait` on `objective`'s robot, or `None` if Python or its `mujoco`
    /// package is missing (the bench then reports kestrel alone).
    pub fn new(objective: &GaitObjective, env: &mut QuadrupedEnv, gait: &[f64]) -> Option<Self> {
        let python = std::env::var("KESTREL_PYTHON").unwrap_or_else(|_| "python3".into());
        let probe = Command::new(&python)
            .args(["-c", "import mujoco; print(mujoco.__version__)"])
            .stderr(Stdio::null())
            .output()
            .ok()?;
        if !probe.status.success() {
            return None;
        }
        let version = String::from_utf8_lossy(&probe.stdout).trim().to_string();
        let mut targets = Targets(Vec::new());
        objective.walk(env, gait, 0, &mut targets);
        let setup = setup(objective, &targets.0);
        Some(Self {
            python,
            version,
            setup,
        })
    }

    /// MuJoCo's version, and the Python that runs it.
    pub fn describe(&self) -> Value {
        json!({ "version": self.version, "python": self.python, "repeats_per_round": REPEATS })
    }

    /// One round: MuJoCo's physics steps per second, the median of [`REPEATS`] episodes.
    pub fn steps_per_s(&self) -> anyhow::Result<f64> {
        let mut child = Command::new(&self.python)
            .args(["-c", SCRIPT])
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()?;
        let input = serde_json::to_vec(&self.setup)?;
        child
            .stdin
            .take()
            .ok_or_else(|| anyhow::anyhow!("no stdin for {}", self.python))?
            .write_all(&input)?;
        let output = child.wait_with_output()?;
        anyhow::ensure!(
            output.status.success(),
            "MuJoCo's benchmark failed ({}): {}",
            self.python,
            String::from_utf8_lossy(&output.stderr)
        );
        let reply: Value = serde_json::from_slice(&output.stdout)?;
        let rates: Vec<f64> = reply["steps_per_s"]
            .as_array()
            .map(|a| a.iter().filter_map(Value::as_f64).collect())
            .unwrap_or_default();
        anyhow::ensure!(rates.len() == REPEATS, "MuJoCo's benchmark gave {reply}");
        Ok(super::report::median(&rates))
    }
}

/// What the script needs: the robot as kestrel loaded it, its servos and contact settings,
/// and the recorded targets.
fn setup(objective: &GaitObjective, targets: &[[f32; 12]]) -> Value {
    let robot = objective.robot();
    let config = objective.env_config();
    let model = &robot.model;
    // Actuated slots only: a leg without abduction has no joint for the script to drive.
    let slots = robot.legs.actuated_slots();
    let joints = robot.legs.legs.iter().flat_map(|leg| leg.joints);
    let servos: Vec<Value> = joints
        .zip(&robot.servos)
        .filter_map(|(j, s)| Some((j?, s)))
        .map(|(j, s)| {
            json!({
                "joint": model.joints[j].name,
                "kp": s.kp,
                "kd": s.kd,
                "effort": s.effort,
                "damping": s.damping,
            })
        })
        .collect();
    let feet: Vec<&str> = robot
        .legs
        .legs
        .iter()
        .map(|leg| model.links[leg.foot_link].name.as_str())
        .collect();
    json!({
        "urdf": AIBO_URDF,
        "base_link": model.links[model.root].name,
        "feet": feet,
        "servos": servos,
        "armature": config.armature,
        "dt": config.dt,
        "control_substeps": config.control_substeps,
        "friction": 0.5 * (config.friction[0] + config.friction[1]),
        "targets": targets
            .iter()
            .map(|row| (0..12).filter(|&i| slots[i]).map(|i| row[i]).collect())
            .collect::<Vec<Vec<f32>>>(),
        "repeats": REPEATS,
    })
}
