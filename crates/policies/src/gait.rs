//! Kohl & Stone's 12-parameter trot: half-elliptical foot loci in the body frame, diagonal
//! pairs half a period apart, through leg IK to 12 joint targets.
//!
//! Lengths are in metres in the body's walking frame (x forward, y outwards from the body
//! side of each leg, z up), relative to each leg's hip (its first joint's origin).

mod controller;
mod fit;
mod space;

use rapier3d::math::{Real, Vector};

pub use controller::GaitController;
pub use fit::{natural_outward_offsets, worst_ik_error};

/// The names of the 12 parameters, in [`GaitParams::to_array`] order.
pub const GAIT_PARAM_NAMES: [&str; 12] = [
    "front_locus_height",
    "front_locus_x",
    "front_locus_y",
    "rear_locus_height",
    "rear_locus_x",
    "rear_locus_y",
    "locus_length",
    "locus_skew",
    "front_body_height",
    "rear_body_height",
    "period",
    "duty_factor",
];

/// Leg length (hip to foot, straight) of the Aibo ERS-210 the default gait is written for, m.
pub const AIBO_LEG_LENGTH_M: Real = 0.1301;

/// Kohl & Stone's gait parameters (the lecture's list) by name, in order, over any number
/// type: [`GaitLocus`] (single precision, as rapier) is the gait a controller runs, and
/// `GaitParams<f64>` names the values of a search point ([`GaitParams::from_slice`]), so that
/// no code reads a parameter by its index.
#[derive(Clone, Copy, Debug, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct GaitParams<T> {
    /// 1. Front feet: height of the swing half-ellipse above the stance line, m.
    pub front_locus_height: T,
    /// 2. Front feet: forward offset of the locus centre from the hip, m.
    pub front_locus_x: T,
    /// 3. Front feet: outward offset of the locus from the hip, m.
    pub front_locus_y: T,
    /// 4. Rear feet: swing height, m.
    pub rear_locus_height: T,
    /// 5. Rear feet: forward offset, m.
    pub rear_locus_x: T,
    /// 6. Rear feet: outward offset, m.
    pub rear_locus_y: T,
    /// 7. Length of the locus along x (the stride in the body frame), m.
    pub locus_length: T,
    /// 8. Skew multiplier in the x-y plane: outward shift per metre of forward travel along
    ///    the locus, opposite on the two sides (for turning; 0 walks straight).
    pub locus_skew: T,
    /// 9. Height of the front hips above the stance line (the ground), m.
    pub front_body_height: T,
    /// 10. Height of the rear hips above the ground, m.
    pub rear_body_height: T,
    /// 11. Time each foot takes through its locus, s.
    pub period: T,
    /// 12. Fraction of the period each foot spends on the ground, in (0, 1).
    pub duty_factor: T,
}

/// The gait a [`GaitController`] runs: its parameters in single precision.
pub type GaitLocus = GaitParams<Real>;

impl Default for GaitLocus {
    /// A deliberately poor but stable trot for the ERS-210-sized Aibo (about 0.1 m/s): short
    /// strides, low steps and a long stance, at a quick step. Quick rather than slow because
    /// a fast trot is reached from a quick one: from a 0.4 or 0.5 s period the search ends in
    /// a slow, long-strided trot on some seeds (docs/src/gait.md).
    fn default() -> Self {
        Self {
            front_locus_height: 0.015,
            front_locus_x: 0.0,
            front_locus_y: 0.01,
            rear_locus_height: 0.015,
            rear_locus_x: 0.0,
            rear_locus_y: 0.01,
            locus_length: 0.021,
            locus_skew: 0.0,
            front_body_height: 0.105,
            rear_body_height: 0.105,
            period: 0.3,
            duty_factor: 0.6,
        }
    }
}

/// Why a gait cannot be used.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("gait parameter {name} = {value}: {expected}")]
pub struct GaitError {
    /// The parameter.
    pub name: &'static str,
    /// Its value.
    pub value: Real,
    /// What was expected.
    pub expected: String,
}

impl<T: Copy> GaitParams<T> {
    /// The parameters in [`GAIT_PARAM_NAMES`] order.
    pub fn to_array(&self) -> [T; 12] {
        [
            self.front_locus_height,
            self.front_locus_x,
            self.front_locus_y,
            self.rear_locus_height,
            self.rear_locus_x,
            self.rear_locus_y,
            self.locus_length,
            self.locus_skew,
            self.front_body_height,
            self.rear_body_height,
            self.period,
            self.duty_factor,
        ]
    }

    /// From the parameters in [`GAIT_PARAM_NAMES`] order.
    pub fn from_array(a: [T; 12]) -> Self {
        Self {
            front_locus_height: a[0],
            front_locus_x: a[1],
            front_locus_y: a[2],
            rear_locus_height: a[3],
            rear_locus_x: a[4],
            rear_locus_y: a[5],
            locus_length: a[6],
            locus_skew: a[7],
            front_body_height: a[8],
            rear_body_height: a[9],
            period: a[10],
            duty_factor: a[11],
        }
    }

    /// A search point's parameters by name, if it holds exactly 12 (in [`GAIT_PARAM_NAMES`]
    /// order).
    pub fn from_slice(params: &[T]) -> Option<Self> {
        <[T; 12]>::try_from(params).ok().map(Self::from_array)
    }

    /// Each parameter with its name (from [`GAIT_PARAM_NAMES`]).
    pub fn named(&self) -> GaitParams<(&'static str, T)> {
        let values = self.to_array();
        GaitParams::from_array(std::array::from_fn(|i| (GAIT_PARAM_NAMES[i], values[i])))
    }
}

impl GaitParams<f64> {
    /// The hip height the gait asks for, m: the mean of its front and rear body heights.
    pub fn hip_height_m(&self) -> f64 {
        0.5 * (self.front_body_height + self.rear_body_height)
    }
}

impl GaitLocus {
    /// Check the values make a gait (finite, heights and period positive, duty in (0, 1)).
    pub fn validate(&self) -> Result<(), GaitError> {
        let refuse = |(name, value): (&'static str, Real), expected: &str| {
            Err(GaitError {
                name,
                value,
                expected: expected.into(),
            })
        };
        let named = self.named();
        for p in named.to_array() {
            if !p.1.is_finite() {
                return refuse(p, "expected a finite number");
            }
        }
        for p in [named.front_locus_height, named.rear_locus_height] {
            if p.1 < 0.0 {
                return refuse(p, "expected a swing height >= 0");
            }
        }
        for p in [
            named.front_body_height,
            named.rear_body_height,
            named.period,
        ] {
            if p.1 <= 0.0 {
                return refuse(p, "expected a positive value");
            }
        }
        let duty = named.duty_factor;
        if !(duty.1 > 0.0 && duty.1 < 1.0) {
            return refuse(duty, "expected a duty factor strictly between 0 and 1");
        }
        Ok(())
    }

    /// The foot target of one leg at phase `phase` in [0, 1) (0 = touch-down at the front of
    /// the locus), as (forward, outward, up) offsets from its hip.
    pub fn foot_offset(&self, front: bool, phase: Real) -> Vector {
        self.offset_along(front, self.along_locus(front, phase))
    }

    /// The foot target, as [`Self::foot_offset`], of a foot at `(x, z)` along its locus
    /// ([`Self::along_locus`]).
    pub fn offset_along(&self, front: bool, (x, z): (Real, Real)) -> Vector {
        let (x0, y0, body) = if front {
            (
                self.front_locus_x,
                self.front_locus_y,
                self.front_body_height,
            )
        } else {
            (self.rear_locus_x, self.rear_locus_y, self.rear_body_height)
        };
        Vector::new(x0 + x, y0 + self.locus_skew * x, z - body)
    }

    /// Where a foot at `phase` is along its locus: (forward of the locus centre, above the
    /// stance line), m. Stance runs from +`locus_length`/2 to -`locus_length`/2.
    pub fn along_locus(&self, front: bool, phase: Real) -> (Real, Real) {
        let h = if front {
            self.front_locus_height
        } else {
            self.rear_locus_height
        };
        let phase = phase.rem_euclid(1.0);
        let beta = self.duty_factor;
        let half = 0.5 * self.locus_length;
        if phase < beta {
            // Stance: straight back along the ground at constant speed.
            (half * (1.0 - 2.0 * phase / beta), 0.0)
        } else {
            // Swing: forward through the half-ellipse.
            let s = (phase - beta) / (1.0 - beta);
            let a = std::f32::consts::PI * s;
            (-half * a.cos(), h * a.sin())
        }
    }

    /// Is a foot at `phase` in stance?
    pub fn in_stance(&self, phase: Real) -> bool {
        phase.rem_euclid(1.0) < self.duty_factor
    }
}
