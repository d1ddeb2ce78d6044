//! `kestrel inspect ROBOT.urdf|ROBOT.xml`: what the loader made of a URDF or an MJCF, and for
//! a quadruped what
//! `kestrel gait` derives from it (servos and PD gains, the initial gait, the search's scales
//! and bounds), under the default config or `--config` with its `--set`s; and which rapier3d
//! the binary simulates with.

use kestrel_config::file::{ConfigSource, load, peek_kind};
use kestrel_config::{ConfigKind, Valid, Validate};
use kestrel_policies::GAIT_PARAM_NAMES;
use kestrel_sim::rapier_build::RapierBuild;
use kestrel_sim::robot_file::{RobotFile, RobotFormat};
use kestrel_sim::urdf::{LoadOptions, RobotReport};
use kestrel_tasks::gait::{GaitConfig, GaitRobotSection, GaitTask};
use kestrel_tasks::{Task, TaskError};
use serde::Serialize;

use crate::cli::InspectArgs;
use crate::commands::{check_input_files, task_error};
use crate::error::InputError;

/// One leg joint's servo as the simulation runs it.
#[derive(Debug, Serialize)]
struct ServoReport {
    joint: String,
    effort_nm: f32,
    velocity_rad_s: f32,
    damping_nms: f32,
    kp: f32,
    kd: f32,
    /// The fastest the gait moves this joint's target (`policy.target_speed_fraction`).
    target_limit_rad_s: f32,
}

/// What the gait task derives from a quadruped's URDF under a config.
#[derive(Debug, Serialize)]
struct Derived {
    /// The config: "default config", or the --config file as given.
    config: String,
    leg_length_m: f32,
    /// What the objective's m/s values are multiplied by (`objective.scale_to_robot`).
    objective_speed_scale: f64,
    servos: Vec<ServoReport>,
    /// The search's initial gait: the robot's default gait, `[initial]` applied, clamped
    /// into the search bounds.
    default_gait: serde_json::Map<String, serde_json::Value>,
    scales: serde_json::Map<String, serde_json::Value>,
    lower_bounds: serde_json::Map<String, serde_json::Value>,
    upper_bounds: serde_json::Map<String, serde_json::Value>,
}

/// The report: the loader's, and what was derived where the robot is a quadruped.
#[derive(Debug, Serialize)]
struct Report {
    #[serde(flatten)]
    robot: RobotReport,
    #[serde(skip_serializing_if = "Option::is_none")]
    derived: Option<Derived>,
    /// Why there is no `derived` for a quadruped: what `kestrel gait` says of it.
    #[serde(skip_serializing_if = "Option::is_none")]
    derived_error: Option<String>,
    /// The rapier3d this binary simulates with: kestrel's patched one or crates.io's.
    rapier3d: RapierBuild,
}

fn named(values: impl IntoIterator<Item = f64>) -> serde_json::Map<String, serde_json::Value> {
    GAIT_PARAM_NAMES
        .iter()
        .zip(values)
        .map(|(name, v)| ((*name).to_owned(), serde_json::json!(v)))
        .collect()
}

/// What `task` (the gait task for the inspected robot) derived; `config` names its config.
fn derive(task: &GaitTask, config: String) -> Derived {
    let robot = task.robot();
    let gait = task.config();
    // No limit (a fraction of 0) is an infinite one: `null` in the JSON.
    let limits = gait
        .policy
        .target_speed_limits(&robot.servos)
        .unwrap_or([f32::INFINITY; 12]);
    let servos = robot
        .legs
        .legs
        .iter()
        .flat_map(|leg| leg.joints)
        .zip(robot.servos.iter().zip(limits))
        // An absent slot (a leg without abduction) has no servo.
        .filter_map(|(j, servo)| Some((j?, servo)))
        .map(|(j, (s, limit))| ServoReport {
            joint: robot.model.joints[j].name.clone(),
            effort_nm: s.effort,
            velocity_rad_s: s.velocity,
            damping_nms: s.damping,
            kp: s.kp,
            kd: s.kd,
            target_limit_rad_s: limit,
        })
        .collect();
    let leg_length = robot.legs.leg_length();
    let space = task.space();
    Derived {
        config,
        leg_length_m: leg_length,
        objective_speed_scale: gait.objective.speed_scale(leg_length),
        servos,
        default_gait: named(task.initial().iter().copied()),
        scales: named(space.scale().iter().copied()),
        lower_bounds: named(space.lower().iter().copied()),
        upper_bounds: named(space.upper().iter().copied()),
    }
}

/// The gait config to derive under (its `[robot]` the file to inspect), and its source
/// where it was given. A `[robot]` replaced by the command line's file is a derived config,
/// checked again.
fn gait_config(args: &InspectArgs) -> anyhow::Result<(Valid<GaitConfig>, Option<ConfigSource>)> {
    let Some(path) = &args.config else {
        let urdf = args
            .urdf
            .clone()
            .expect("clap requires ROBOT.urdf without --config");
        let mut config = GaitConfig::for_robot(&urdf);
        config.robot = robot_section(urdf);
        return Ok((config.validated()?, None));
    };
    let kind = peek_kind(path)?;
    if kind != ConfigKind::Gait {
        return Err(InputError::new(format!(
            "{}: key `task` is \"{}\": kestrel inspect derives what a gait config makes of a robot",
            path.display(),
            kind.name()
        ))
        .into());
    }
    let (config, source) = load::<GaitConfig>(path, &args.overrides)?;
    let config = match &args.urdf {
        Some(path) => {
            let mut config = config.into_inner();
            config.robot = robot_section(path.clone());
            config.validated().map_err(|e| source.locate(e))?
        }
        None => {
            check_input_files(&*config, &source)?;
            config
        }
    };
    Ok((config, Some(source)))
}

/// The `[robot]` naming the file at `path` in its format.
fn robot_section(path: std::path::PathBuf) -> GaitRobotSection {
    let file = RobotFile::detect(path);
    match file.format {
        RobotFormat::Urdf => GaitRobotSection::urdf(file.path),
        RobotFormat::Mjcf => GaitRobotSection::mjcf(file.path),
    }
}

/// The gait task under a given config. A robot it cannot walk is reported as the file it is:
/// when it was given on the command line, the config's `[robot]` key is not to blame.
fn task_under(
    config: Valid<GaitConfig>,
    source: &ConfigSource,
    urdf_given: bool,
) -> Result<GaitTask, InputError> {
    GaitTask::new(config).map_err(|e| match e {
        TaskError::Robot { source: why, .. } if urdf_given => InputError::new(why.to_string()),
        other => task_error(other, source),
    })
}

/// Runs `kestrel inspect`.
pub fn run(args: &InspectArgs) -> anyhow::Result<()> {
    let (config, source) = gait_config(args)?;
    let config_name = source.as_ref().map_or_else(
        || "default config".into(),
        |s| s.path().display().to_string(),
    );
    // The report loads as the flags say, and as the config does where one is given.
    let given = source.is_some();
    let options = LoadOptions {
        repair: args.repair || (given && config.env.repair),
        recompute_inertia: args.recompute_inertia || (given && config.env.recompute_inertia),
        package_paths: config.robot.package_paths.clone(),
    };
    let model = config
        .robot
        .file()
        .load(&options)
        .map_err(|e| InputError::new(e.to_string()))?;
    let robot = RobotReport::from_model(&model);
    // What `kestrel gait` would make of it: under a given config its refusal is an error;
    // under the default one it is reported beside the loader's findings.
    let mut report = Report {
        robot,
        derived: None,
        derived_error: None,
        rapier3d: RapierBuild::linked(),
    };
    match (&source, report.robot.legs.len()) {
        (Some(source), _) => {
            let task = task_under(config, source, args.urdf.is_some())?;
            report.derived = Some(derive(&task, config_name));
        }
        (None, 4) => match GaitTask::new(config) {
            Ok(task) => report.derived = Some(derive(&task, config_name)),
            Err(e) => {
                report.derived_error =
                    Some(format!("kestrel gait ({config_name}) refuses it: {e}"));
            }
        },
        (None, _) => {}
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_report(&report);
    }
    Ok(())
}

fn print_report(report: &Report) {
    let r = &report.robot;
    println!("robot   {}", r.name);
    println!("links   {}", r.links);
    println!("joints  {}", r.joints);
    println!("mass    {:.3} kg", r.mass_kg);
    println!(
        "meshes  {} convex hulls loaded, {} meshes not loaded",
        r.mesh_hulls, r.meshes_not_loaded
    );
    println!("legs    {}", r.legs.len());
    for leg in &r.legs {
        println!(
            "  {:<12} joints {}  foot {}",
            leg.name,
            leg.joints.join(", "),
            leg.foot
        );
    }
    if let Some(d) = &report.derived {
        print_derived(d);
    }
    if let Some(e) = &report.derived_error {
        println!("derived: none: {e}");
    }
    for w in &r.warnings {
        println!("warning: {w}");
    }
    println!("physics {}", report.rapier3d);
}

fn print_derived(d: &Derived) {
    println!(
        "derived for kestrel gait ({}), leg length {:.3} m, objective speeds x {:.3}:",
        d.config, d.leg_length_m, d.objective_speed_scale
    );
    println!(
        "  servo                    effort N m  speed rad/s  damping    kp N m/rad  kd N m s/rad  target limit rad/s"
    );
    for s in &d.servos {
        println!(
            "  {:<24} {:>10.3} {:>12.2} {:>9.4} {:>12.2} {:>13.4} {:>19.2}",
            s.joint, s.effort_nm, s.velocity_rad_s, s.damping_nms, s.kp, s.kd, s.target_limit_rad_s
        );
    }
    println!("  gait parameter           initial      scale        lower        upper");
    for name in GAIT_PARAM_NAMES {
        let show =
            |m: &serde_json::Map<String, serde_json::Value>| m[name].as_f64().unwrap_or(f64::NAN);
        println!(
            "  {:<24} {:>8.4} {:>10.4} {:>12.4} {:>12.4}",
            name,
            show(&d.default_gait),
            show(&d.scales),
            show(&d.lower_bounds),
            show(&d.upper_bounds)
        );
    }
}
