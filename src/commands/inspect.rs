//! `kestrel inspect ROBOT.urdf`: what the loader made of a URDF.

use kestrel_sim::urdf::{LoadOptions, inspect};

use crate::cli::InspectArgs;
use crate::error::InputError;

/// Runs `kestrel inspect`.
pub fn run(args: &InspectArgs) -> anyhow::Result<()> {
    let options = LoadOptions {
        repair: args.repair,
        recompute_inertia: args.recompute_inertia,
    };
    let report = inspect(&args.urdf, &options).map_err(|e| InputError::new(e.to_string()))?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    println!("robot   {}", report.name);
    println!("links   {}", report.links);
    println!("joints  {}", report.joints);
    println!("mass    {:.3} kg", report.mass_kg);
    println!("legs    {}", report.legs.len());
    for leg in &report.legs {
        println!(
            "  {:<12} joints {}  foot {}",
            leg.name,
            leg.joints.join(", "),
            leg.foot
        );
    }
    for w in &report.warnings {
        println!("warning: {w}");
    }
    Ok(())
}
