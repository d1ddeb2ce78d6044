//! `kestrel inspect ROBOT.urdf`: what the loader made of a URDF, and for a quadruped what
//! `kestrel gait` derives from it with the default settings (servos and PD gains, the
//! default gait, the search's scales and bounds).

use kestrel_policies::{GAIT_PARAM_NAMES, GaitLocus};
use kestrel_sim::quadruped::{QuadrupedConfig, QuadrupedRobot};
use kestrel_sim::urdf::{self, LoadOptions, RobotReport};
use kestrel_tasks::gait::{GaitObjectiveSection, GaitPolicySection};
use serde::Serialize;

use crate::cli::InspectArgs;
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
    /// The fastest the default gait moves this joint's target (`policy.target_speed_fraction`).
    target_limit_rad_s: f32,
}

/// What the gait task derives from a quadruped's URDF under the default config.
#[derive(Debug, Serialize)]
struct Derived {
    leg_length_m: f32,
    /// What the objective's m/s values are multiplied by (`objective.scale_to_robot`).
    objective_speed_scale: f64,
    servos: Vec<ServoReport>,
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
}

fn named(values: impl IntoIterator<Item = f64>) -> serde_json::Map<String, serde_json::Value> {
    GAIT_PARAM_NAMES
        .iter()
        .zip(values)
        .map(|(name, v)| ((*name).to_owned(), serde_json::json!(v)))
        .collect()
}

/// The derivations of `kestrel gait`'s defaults for `model`, if it walks (four legs found and
/// servos it can use).
fn derive(model: urdf::RobotModel) -> Option<Derived> {
    let robot = QuadrupedRobot::from_model(model, &QuadrupedConfig::default()).ok()?;
    let legs = &robot.legs;
    // No limit (a fraction of 0) is an infinite one: `null` in the JSON.
    let limits = GaitPolicySection::default()
        .target_speed_limits(&robot.servos)
        .unwrap_or([f32::INFINITY; 12]);
    let servos = legs
        .legs
        .iter()
        .flat_map(|leg| leg.joints)
        .zip(robot.servos.iter().zip(limits))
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
    let widen = |a: [f32; 12]| a.map(f64::from);
    let (lower, upper) = GaitLocus::bounds_for(legs);
    Some(Derived {
        leg_length_m: legs.leg_length(),
        objective_speed_scale: GaitObjectiveSection::default().speed_scale(legs.leg_length()),
        servos,
        default_gait: named(widen(GaitLocus::default_for(legs).to_array())),
        scales: named(GaitLocus::search_scale(f64::from(legs.leg_length()))),
        lower_bounds: named(widen(lower)),
        upper_bounds: named(widen(upper)),
    })
}

/// Runs `kestrel inspect`.
pub fn run(args: &InspectArgs) -> anyhow::Result<()> {
    let options = LoadOptions {
        repair: args.repair,
        recompute_inertia: args.recompute_inertia,
    };
    let model = urdf::load(&args.urdf, &options).map_err(|e| InputError::new(e.to_string()))?;
    let robot = RobotReport::from_model(&model);
    let derived = if robot.legs.len() == 4 {
        derive(model)
    } else {
        None
    };
    let report = Report { robot, derived };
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
    for w in &r.warnings {
        println!("warning: {w}");
    }
}

fn print_derived(d: &Derived) {
    println!(
        "derived for kestrel gait (default config), leg length {:.3} m, objective speeds x {:.3}:",
        d.leg_length_m, d.objective_speed_scale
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
    println!("  gait parameter           default      scale        lower        upper");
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
