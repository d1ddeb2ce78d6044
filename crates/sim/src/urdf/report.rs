//! `kestrel inspect`: what the loader made of a URDF.

use std::path::Path;

use super::{ForwardAxis, Geometry, LoadOptions, RobotModel, UrdfError, find_legs};

/// One leg, by URDF names.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct LegReport {
    /// `front_left`, `front_right`, `rear_left` or `rear_right`.
    pub name: String,
    /// Its actuated joints, body outwards: three, or two (hip pitch and knee) for a leg
    /// without abduction.
    pub joints: Vec<String>,
    /// The foot link.
    pub foot: String,
}

/// A summary of a URDF; its JSON form is `kestrel inspect --json`'s output.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct RobotReport {
    /// The `<robot name>`.
    pub name: String,
    /// Number of links.
    pub links: usize,
    /// Number of joints.
    pub joints: usize,
    /// Total mass, kg.
    pub mass_kg: f64,
    /// Collision shapes read from mesh files (one convex hull per mesh in a file).
    pub mesh_hulls: usize,
    /// `<collision>` meshes not loaded (missing, in a format not read, or flat): each warned.
    pub meshes_not_loaded: usize,
    /// The legs found (empty if the robot is not a quadruped).
    pub legs: Vec<LegReport>,
    /// Everything the loader warned about, including why no legs were found.
    pub warnings: Vec<String>,
}

impl RobotReport {
    /// Summarise a loaded model.
    pub fn from_model(model: &RobotModel) -> Self {
        let mut warnings = model.warnings.clone();
        let legs = match find_legs(model, ForwardAxis::Auto, &mut warnings) {
            Ok(legs) => legs
                .legs
                .iter()
                .map(|leg| LegReport {
                    name: leg.position.name().to_string(),
                    joints: leg
                        .actuated_joints()
                        .map(|j| model.joints[j].name.clone())
                        .collect(),
                    foot: model.links[leg.foot_link].name.clone(),
                })
                .collect(),
            Err(why) => {
                warnings.push(why.to_string());
                Vec::new()
            }
        };
        RobotReport {
            name: model.name.clone(),
            links: model.links.len(),
            joints: model.joints.len(),
            mass_kg: f64::from(model.mass()),
            mesh_hulls: model
                .links
                .iter()
                .flat_map(|l| &l.shapes)
                .filter(|s| matches!(s.geometry, Geometry::ConvexHull { .. }))
                .count(),
            meshes_not_loaded: model.links.iter().map(|l| l.mesh_collisions).sum(),
            legs,
            warnings,
        }
    }
}

impl std::fmt::Display for RobotReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "robot {}", self.name)?;
        writeln!(
            f,
            "  {} links, {} joints, {:.3} kg",
            self.links, self.joints, self.mass_kg
        )?;
        writeln!(
            f,
            "  collision meshes: {} hulls loaded, {} not loaded",
            self.mesh_hulls, self.meshes_not_loaded
        )?;
        writeln!(f, "  legs: {}", self.legs.len())?;
        for leg in &self.legs {
            writeln!(
                f,
                "    {:<12} {} -> foot {}",
                leg.name,
                leg.joints.join(", "),
                leg.foot
            )?;
        }
        if !self.warnings.is_empty() {
            writeln!(f, "  warnings:")?;
            for w in &self.warnings {
                writeln!(f, "    - {w}")?;
            }
        }
        Ok(())
    }
}

/// Load `path` with `options` and summarise it.
pub fn inspect(path: impl AsRef<Path>, options: &LoadOptions) -> Result<RobotReport, UrdfError> {
    let model = super::load(path, options)?;
    Ok(RobotReport::from_model(&model))
}

/// [`inspect`] for URDF text.
pub fn inspect_str(
    file: impl AsRef<Path>,
    text: &str,
    options: &LoadOptions,
) -> Result<RobotReport, UrdfError> {
    let model = super::load_str(file, text, options)?;
    Ok(RobotReport::from_model(&model))
}
