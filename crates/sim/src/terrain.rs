//! Ground for the quadruped: flat, or seeded rough terrain (a parry heightfield).
//!
//! The world is z-up (as URDF); parry heightfields are y-up, so the heightfield collider is
//! rotated a quarter turn about x.

use kestrel_config::KeyError;
use kestrel_config::check::{non_negative, positive, require};
use rand::RngExt;
use rapier3d::geometry::{Collider, ColliderBuilder, SharedShape};
use rapier3d::math::{Pose, Real, Rotation, Vector};
use rapier3d::parry::utils::Array2;

use crate::seeding::{Stream, scenario_rng};

/// What the robot walks on.
#[derive(Clone, Debug, Default, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum TerrainConfig {
    /// A flat ground at z = 0 (a 100 m square slab).
    #[default]
    Flat,
    /// A square patch of random bumps centred on the start, drawn from the scenario seed.
    Rough {
        /// Peak-to-peak height of the bumps, m.
        #[serde(default = "default_amplitude")]
        amplitude_m: Real,
        /// Grid spacing, m.
        #[serde(default = "default_cell")]
        cell_m: Real,
        /// Side of the square patch, m.
        #[serde(default = "default_size")]
        size_m: Real,
    },
}

fn default_amplitude() -> Real {
    0.01
}
fn default_cell() -> Real {
    0.05
}
fn default_size() -> Real {
    8.0
}

impl TerrainConfig {
    /// Check the values; keys are relative to `[terrain]`.
    pub fn validate(&self) -> Result<(), KeyError> {
        let TerrainConfig::Rough {
            amplitude_m,
            cell_m,
            size_m,
        } = *self
        else {
            return Ok(());
        };
        non_negative("amplitude_m", amplitude_m)?;
        positive("cell_m", cell_m)?;
        require(
            size_m.is_finite() && size_m >= 2.0 * cell_m,
            "size_m",
            || {
                format!(
                    "must be at least two cells, {} m (got {size_m})",
                    2.0 * cell_m
                )
            },
        )?;
        require(size_m / cell_m <= 2000.0, "size_m", || {
            format!(
                "must be at most 2000 cells of cell_m a side (got {})",
                size_m / cell_m
            )
        })
    }

    /// The ground colliders for the scenario `seed`, with the given friction: a flat slab
    /// whose top is z = 0, and for rough terrain a heightfield patch on it, its bumps within
    /// `+-amplitude_m / 2` of z = 0 (the slab then lies at the patch's lowest level).
    pub fn colliders(&self, seed: u64, friction: Real) -> Vec<Collider> {
        let slab = |top: Real| {
            ColliderBuilder::cuboid(50.0, 50.0, 0.5)
                .translation(Vector::new(0.0, 0.0, top - 0.5))
                .friction(friction)
                .build()
        };
        match *self {
            TerrainConfig::Flat => vec![slab(0.0)],
            TerrainConfig::Rough {
                amplitude_m,
                cell_m,
                size_m,
            } => {
                let n = (size_m / cell_m).round() as usize + 1;
                let mut rng = scenario_rng(seed, Stream::Terrain);
                let mut heights = Array2::from_fn(n, n, |_, _| 0.0);
                for i in 0..n {
                    for j in 0..n {
                        heights[(i, j)] = amplitude_m * (rng.random::<Real>() - 0.5);
                    }
                }
                let side = (n - 1) as Real * cell_m;
                let shape = SharedShape::heightfield(heights, Vector::new(side, 1.0, side));
                let patch = ColliderBuilder::new(shape)
                    .position(Pose::from_rotation(Rotation::from_axis_angle(
                        Vector::X,
                        std::f32::consts::FRAC_PI_2,
                    )))
                    .friction(friction)
                    .build();
                vec![patch, slab(-0.5 * amplitude_m)]
            }
        }
    }
}
