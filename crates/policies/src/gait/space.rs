//! The search space of a robot's gait: bounds and each parameter's scale, in proportion to
//! its legs.

use kestrel_sim::urdf::Legs;
use rapier3d::math::Real;

use super::{AIBO_LEG_LENGTH_M, GaitLocus, GaitParams, natural_outward_offsets};

impl GaitLocus {
    /// Search bounds for a robot with legs `leg_length_m` long: `(lower, upper)`, in
    /// [`GAIT_PARAM_NAMES`](super::GAIT_PARAM_NAMES) order. Swing heights keep a floor of
    /// about 1 cm (scaled) so a search cannot find a gait whose feet never lift and slide
    /// (aibo-gait.md).
    pub fn bounds(leg_length_m: Real) -> ([Real; 12], [Real; 12]) {
        let (lower, upper) = Self::named_bounds(leg_length_m);
        (lower.to_array(), upper.to_array())
    }

    /// [`bounds`](Self::bounds) by name.
    fn named_bounds(leg_length_m: Real) -> (GaitLocus, GaitLocus) {
        let s = leg_length_m / AIBO_LEG_LENGTH_M;
        let lower = GaitLocus {
            front_locus_height: 0.01 * s,
            front_locus_x: -0.05 * s,
            front_locus_y: -0.02 * s,
            rear_locus_height: 0.01 * s,
            rear_locus_x: -0.05 * s,
            rear_locus_y: -0.02 * s,
            locus_length: 0.0,
            locus_skew: -0.5,
            front_body_height: 0.06 * s,
            rear_body_height: 0.06 * s,
            period: 0.15 * s.sqrt(),
            duty_factor: 0.3,
        };
        let upper = GaitLocus {
            front_locus_height: 0.05 * s,
            front_locus_x: 0.05 * s,
            front_locus_y: 0.05 * s,
            rear_locus_height: 0.05 * s,
            rear_locus_x: 0.05 * s,
            rear_locus_y: 0.05 * s,
            locus_length: 0.12 * s,
            locus_skew: 0.5,
            front_body_height: 0.125 * s,
            rear_body_height: 0.125 * s,
            period: 1.5 * s.sqrt(),
            duty_factor: 0.9,
        };
        (lower, upper)
    }

    /// [`bounds`](Self::bounds) for a robot's legs: the lateral bounds moved out with the
    /// legs' [natural outward offsets](natural_outward_offsets), as the default gait is.
    pub fn bounds_for(legs: &Legs) -> ([Real; 12], [Real; 12]) {
        let (mut lower, mut upper) = Self::named_bounds(legs.leg_length());
        let [front, rear] = natural_outward_offsets(legs);
        for bound in [&mut lower, &mut upper] {
            bound.front_locus_y += front;
            bound.rear_locus_y += rear;
        }
        (lower.to_array(), upper.to_array())
    }

    /// The parameters a robot's legs leave no choice of, with the value each is held at
    /// (`None` where every leg has an abduction joint): a leg of hip pitch and knee walks in
    /// its sagittal plane whatever the lateral parameters ask, so its feet stay at their
    /// natural outward offsets (`front_locus_y`, `rear_locus_y`) and the loci are not skewed
    /// (`locus_skew` 0). Searched, they would move nothing but the IK error.
    pub fn lateral_fixed(legs: &Legs) -> Option<[(&'static str, Real); 3]> {
        if legs.all_have_abduction() {
            return None;
        }
        let [front, rear] = natural_outward_offsets(legs);
        Some([
            ("front_locus_y", front),
            ("rear_locus_y", rear),
            ("locus_skew", 0.0),
        ])
    }

    /// Each parameter's search scale for a robot with legs `leg_length_m` long: the unit of
    /// perturbations and steps (metres for lengths, seconds for the period), the Aibo's
    /// scaled by leg length (the period by its square root).
    pub fn search_scale(leg_length_m: f64) -> [f64; 12] {
        let s = leg_length_m / f64::from(AIBO_LEG_LENGTH_M);
        GaitParams {
            front_locus_height: 0.004 * s,
            front_locus_x: 0.008 * s,
            front_locus_y: 0.004 * s,
            rear_locus_height: 0.004 * s,
            rear_locus_x: 0.008 * s,
            rear_locus_y: 0.004 * s,
            locus_length: 0.008 * s,
            locus_skew: 0.05,
            front_body_height: 0.004 * s,
            rear_body_height: 0.004 * s,
            period: 0.02 * s.sqrt(),
            duty_factor: 0.03,
        }
        .to_array()
    }
}
