//! Ground for the quadruped: flat, or seeded rough terrain (a parry heightfield).
//!
//! The world is z-up (as URDF); parry heightfields are y-up, so the heightfield collider is
//! rotated a quarter turn about x.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rapier3d::geometry::{Collider, ColliderBuilder, SharedShape};
use rapier3d::math::{Pose, Real, Rotation, Vector};
use rapier3d::parry::utils::Array2;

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
    /// Check the values; the error names the key.
    pub fn validate(&self) -> Result<(), String> {
        if let TerrainConfig::Rough {
            amplitude_m,
            cell_m,
            size_m,
        } = *self
        {
            if !(amplitude_m.is_finite() && amplitude_m >= 0.0) {
                return Err(format!(
                    "terrain.amplitude_m = {amplitude_m}: expected >= 0"
                ));
            }
            if !(cell_m.is_finite() && cell_m > 0.0) {
                return Err(format!("terrain.cell_m = {cell_m}: expected > 0"));
            }
            if !(size_m.is_finite() && size_m >= 2.0 * cell_m) {
                return Err(format!(
                    "terrain.size_m = {size_m}: expected at least two cells ({})",
                    2.0 * cell_m
                ));
            }
            if size_m / cell_m > 2000.0 {
                return Err(format!(
                    "terrain.size_m / terrain.cell_m = {}: expected at most 2000 cells a side",
                    size_m / cell_m
                ));
            }
        }
        Ok(())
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
                let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x7e44_a1b0_5eed_0001);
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
