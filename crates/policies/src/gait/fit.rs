//! The default gait fitted to a robot: scaled to its legs, set out as far as its feet stand,
//! and moved into its workspace.

use kestrel_sim::urdf::Legs;
use rapier3d::math::Real;

use super::{AIBO_LEG_LENGTH_M, GaitController, GaitLocus};

impl GaitLocus {
    /// The default gait scaled to a robot whose legs are `leg_length_m` long: lengths in
    /// proportion, the period by the square root (equal Froude number).
    pub fn default_for_leg_length(leg_length_m: Real) -> Self {
        Self::default().scaled(leg_length_m / AIBO_LEG_LENGTH_M)
    }

    /// The default gait for a robot's legs: scaled to their mean straight-leg length, the
    /// feet set out from the hips as far as the legs are at q = 0 (a leg whose thigh is
    /// offset from its hip joint stands under the thigh, not under the hip), then, if some
    /// foot target falls outside that robot's workspace (joint limits and segment lengths
    /// differ between robots of the same leg length), fitted into it: the body raised in
    /// 2 mm steps (up to 95% of the leg length) and, failing that, the steps made smaller,
    /// until every target over a period is reachable within 0.5 mm. Without such a fit, the
    /// reachable-best one found.
    pub fn default_for(legs: &Legs) -> Self {
        let length = legs.leg_length();
        let mut base = Self::default_for_leg_length(length);
        let [front, rear] = natural_outward_offsets(legs);
        if legs.all_have_abduction() {
            base.front_locus_y += front;
            base.rear_locus_y += rear;
        } else {
            // Legs without abduction keep their feet in their sagittal planes: the loci
            // there ([`GaitLocus::lateral_fixed`]).
            [base.front_locus_y, base.rear_locus_y] = [front, rear];
        }
        let mut best = (worst_ik_error(legs, &base, 40), base);
        for step_scale in [1.0, 0.8, 0.6] {
            let mut locus = base;
            locus.front_locus_height *= step_scale;
            locus.rear_locus_height *= step_scale;
            locus.locus_length *= step_scale;
            let mut h = base.front_body_height;
            while h <= 0.95 * length {
                locus.front_body_height = h;
                locus.rear_body_height = h;
                let err = worst_ik_error(legs, &locus, 40);
                if err < 5e-4 {
                    return locus;
                }
                if err < best.0 {
                    best = (err, locus);
                }
                h += 0.002;
            }
        }
        best.1
    }

    /// The default gait standing as the robot file's posture `stance` (its joint angles,
    /// leg-major: an MJCF `home` keyframe): the default steps scaled to the legs, the feet
    /// where that posture puts them (each end's mean forward and outward offset from its
    /// hips, and its hips' height above them). Where the steps do not fit the workspace
    /// there, fitted as [`Self::default_for`] fits them.
    pub fn default_from_stance(legs: &Legs, stance: &[Real; 12]) -> Self {
        let mut base = Self::default_for_leg_length(legs.leg_length());
        // Per end (front, rear): forward, outward, height, each the mean of its two legs.
        let mut sums = [[0.0; 3]; 2];
        for (l, leg) in legs.legs.iter().enumerate() {
            let q = [stance[3 * l], stance[3 * l + 1], stance[3 * l + 2]];
            let foot = legs
                .frame
                .from_base(leg.chain.foot_position(leg.chain.clamp(q)) - leg.chain.hip());
            let outward = if leg.position.is_left() {
                foot.y
            } else {
                -foot.y
            };
            let end = &mut sums[usize::from(!leg.position.is_front())];
            for (sum, v) in end.iter_mut().zip([foot.x, outward, -foot.z]) {
                *sum += 0.5 * v;
            }
        }
        [
            base.front_locus_x,
            base.front_locus_y,
            base.front_body_height,
        ] = sums[0];
        [base.rear_locus_x, base.rear_locus_y, base.rear_body_height] = sums[1];
        if worst_ik_error(legs, &base, 40) < 5e-4 {
            return base;
        }
        Self::default_for(legs)
    }

    /// Every length times `s`, the period times `sqrt(s)`.
    pub fn scaled(&self, s: Real) -> Self {
        Self {
            front_locus_height: self.front_locus_height * s,
            front_locus_x: self.front_locus_x * s,
            front_locus_y: self.front_locus_y * s,
            rear_locus_height: self.rear_locus_height * s,
            rear_locus_x: self.rear_locus_x * s,
            rear_locus_y: self.rear_locus_y * s,
            locus_length: self.locus_length * s,
            locus_skew: self.locus_skew,
            front_body_height: self.front_body_height * s,
            rear_body_height: self.rear_body_height * s,
            period: self.period * s.sqrt(),
            duty_factor: self.duty_factor,
        }
    }
}

/// How far out from its hip each leg's foot is at q = 0, mean over the front and over the
/// rear legs, m (outward: away from the body's midline).
pub fn natural_outward_offsets(legs: &Legs) -> [Real; 2] {
    let mut sums = [0.0; 2];
    for leg in &legs.legs {
        let foot = legs
            .frame
            .from_base(leg.chain.foot_position([0.0; 3]) - leg.chain.hip());
        let outward = if leg.position.is_left() {
            foot.y
        } else {
            -foot.y
        };
        sums[usize::from(!leg.position.is_front())] += 0.5 * outward;
    }
    sums
}

/// The largest IK error over `samples` instants of one period of `locus` on `legs`, m.
pub fn worst_ik_error(legs: &Legs, locus: &GaitLocus, samples: usize) -> Real {
    let Ok(mut c) = GaitController::new(legs, *locus) else {
        return Real::INFINITY;
    };
    for i in 0..=samples {
        let _ = c.targets(locus.period * i as Real / samples as Real);
    }
    c.worst_ik_error_m()
}
