//! Kohl & Stone's 12-parameter trot: half-elliptical foot loci in the body frame, diagonal
//! pairs half a period apart, through leg IK to 12 joint targets.
//!
//! Lengths are in metres in the body's walking frame (x forward, y outwards from the body
//! side of each leg, z up), relative to each leg's hip (its first joint's origin).

use kestrel_sim::Policy;
use kestrel_sim::quadruped::QuadrupedObservation;
use kestrel_sim::urdf::{BodyFrame, Legs};
use rapier3d::math::{Real, Vector};

use crate::ik::LegIk;

/// The names of the 12 parameters, in [`GaitLocus::to_array`] order.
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

/// Kohl & Stone's gait parameters (the lecture's list), in order.
#[derive(Clone, Copy, Debug, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct GaitLocus {
    /// 1. Front feet: height of the swing half-ellipse above the stance line, m.
    pub front_locus_height: Real,
    /// 2. Front feet: forward offset of the locus centre from the hip, m.
    pub front_locus_x: Real,
    /// 3. Front feet: outward offset of the locus from the hip, m.
    pub front_locus_y: Real,
    /// 4. Rear feet: swing height, m.
    pub rear_locus_height: Real,
    /// 5. Rear feet: forward offset, m.
    pub rear_locus_x: Real,
    /// 6. Rear feet: outward offset, m.
    pub rear_locus_y: Real,
    /// 7. Length of the locus along x (the stride in the body frame), m.
    pub locus_length: Real,
    /// 8. Skew multiplier in the x-y plane: outward shift per metre of forward travel along
    ///    the locus, opposite on the two sides (for turning; 0 walks straight).
    pub locus_skew: Real,
    /// 9. Height of the front hips above the stance line (the ground), m.
    pub front_body_height: Real,
    /// 10. Height of the rear hips above the ground, m.
    pub rear_body_height: Real,
    /// 11. Time each foot takes through its locus, s.
    pub period: Real,
    /// 12. Fraction of the period each foot spends on the ground, in (0, 1).
    pub duty_factor: Real,
}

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
        base.front_locus_y += front;
        base.rear_locus_y += rear;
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

    /// Every length times `s`, the period times `sqrt(s)`.
    pub fn scaled(&self, s: Real) -> Self {
        let mut a = self.to_array();
        for (i, v) in a.iter_mut().enumerate() {
            match i {
                10 => *v *= s.sqrt(),
                7 | 11 => {}
                _ => *v *= s,
            }
        }
        Self::from_array(a)
    }

    /// The parameters in [`GAIT_PARAM_NAMES`] order.
    pub fn to_array(&self) -> [Real; 12] {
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
    pub fn from_array(a: [Real; 12]) -> Self {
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

    /// Check the values make a gait (finite, heights and period positive, duty in (0, 1)).
    pub fn validate(&self) -> Result<(), GaitError> {
        let a = self.to_array();
        for (i, v) in a.iter().enumerate() {
            if !v.is_finite() {
                return Err(GaitError {
                    name: GAIT_PARAM_NAMES[i],
                    value: *v,
                    expected: "expected a finite number".into(),
                });
            }
        }
        for i in [0, 3] {
            if a[i] < 0.0 {
                return Err(GaitError {
                    name: GAIT_PARAM_NAMES[i],
                    value: a[i],
                    expected: "expected a swing height >= 0".into(),
                });
            }
        }
        for i in [8, 9, 10] {
            if a[i] <= 0.0 {
                return Err(GaitError {
                    name: GAIT_PARAM_NAMES[i],
                    value: a[i],
                    expected: "expected a positive value".into(),
                });
            }
        }
        if !(a[11] > 0.0 && a[11] < 1.0) {
            return Err(GaitError {
                name: GAIT_PARAM_NAMES[11],
                value: a[11],
                expected: "expected a duty factor strictly between 0 and 1".into(),
            });
        }
        Ok(())
    }

    /// Search bounds for a robot with legs `leg_length_m` long: `(lower, upper)`, in
    /// [`GAIT_PARAM_NAMES`] order. Swing heights keep a floor of about 1 cm (scaled) so a search
    /// cannot find a gait whose feet never lift and slide (aibo-gait.md).
    pub fn bounds(leg_length_m: Real) -> ([Real; 12], [Real; 12]) {
        let s = leg_length_m / AIBO_LEG_LENGTH_M;
        let lower = [
            0.01 * s,
            -0.05 * s,
            -0.02 * s,
            0.01 * s,
            -0.05 * s,
            -0.02 * s,
            0.0,
            -0.5,
            0.06 * s,
            0.06 * s,
            0.15 * s.sqrt(),
            0.3,
        ];
        let upper = [
            0.05 * s,
            0.05 * s,
            0.05 * s,
            0.05 * s,
            0.05 * s,
            0.05 * s,
            0.12 * s,
            0.5,
            0.125 * s,
            0.125 * s,
            1.5 * s.sqrt(),
            0.9,
        ];
        (lower, upper)
    }

    /// [`bounds`](Self::bounds) for a robot's legs: the lateral bounds moved out with the
    /// legs' [natural outward offsets](natural_outward_offsets), as the default gait is.
    pub fn bounds_for(legs: &Legs) -> ([Real; 12], [Real; 12]) {
        let (mut lower, mut upper) = Self::bounds(legs.leg_length());
        let [front, rear] = natural_outward_offsets(legs);
        for (i, offset) in [(2, front), (5, rear)] {
            lower[i] += offset;
            upper[i] += offset;
        }
        (lower, upper)
    }

    /// Each parameter's search scale for a robot with legs `leg_length_m` long: the unit of
    /// perturbations and steps (metres for lengths, seconds for the period), the Aibo's
    /// scaled by leg length (the period by its square root).
    pub fn search_scale(leg_length_m: f64) -> [f64; 12] {
        let s = leg_length_m / f64::from(AIBO_LEG_LENGTH_M);
        [
            0.004 * s,
            0.008 * s,
            0.004 * s,
            0.004 * s,
            0.008 * s,
            0.004 * s,
            0.008 * s,
            0.05,
            0.004 * s,
            0.004 * s,
            0.02 * s.sqrt(),
            0.03,
        ]
    }

    /// The foot target of one leg at phase `phase` in [0, 1) (0 = touch-down at the front of
    /// the locus), as (forward, outward, up) offsets from its hip.
    pub fn foot_offset(&self, front: bool, phase: Real) -> Vector {
        let (h, x0, y0, body) = if front {
            (
                self.front_locus_height,
                self.front_locus_x,
                self.front_locus_y,
                self.front_body_height,
            )
        } else {
            (
                self.rear_locus_height,
                self.rear_locus_x,
                self.rear_locus_y,
                self.rear_body_height,
            )
        };
        let phase = phase.rem_euclid(1.0);
        let beta = self.duty_factor;
        let half = 0.5 * self.locus_length;
        let (x, z) = if phase < beta {
            // Stance: straight back along the ground at constant speed.
            (half * (1.0 - 2.0 * phase / beta), 0.0)
        } else {
            // Swing: forward through the half-ellipse.
            let s = (phase - beta) / (1.0 - beta);
            let a = std::f32::consts::PI * s;
            (-half * a.cos(), h * a.sin())
        };
        Vector::new(x0 + x, y0 + self.locus_skew * x, z - body)
    }

    /// Is a foot at `phase` in stance?
    pub fn in_stance(&self, phase: Real) -> bool {
        phase.rem_euclid(1.0) < self.duty_factor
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

/// A [`GaitLocus`] driving a particular robot: loci -> IK -> 12 joint targets.
#[derive(Clone, Debug)]
pub struct GaitController {
    locus: GaitLocus,
    frame: BodyFrame,
    iks: [LegIk; 4],
    hips: [Vector; 4],
    front: [bool; 4],
    /// +1 for left legs, -1 for right: "outward" in the frame's left axis.
    side: [Real; 4],
    phase_offset: [Real; 4],
    last: [[Real; 3]; 4],
    /// Where IK starts at each episode: hips at 0, knees at mid-range, which picks the knee
    /// branch the URDF's limits favour.
    home: [[Real; 3]; 4],
    worst_error_m: Real,
    /// Each joint's fastest target speed, rad/s ([`Self::with_target_speed_limits`]).
    speed_limits: Option<[Real; 12]>,
    /// The last targets sent and their time: where the next may move from.
    sent: Option<(Real, [Real; 12])>,
}

impl GaitController {
    /// A controller for the legs found in a URDF.
    pub fn new(legs: &Legs, locus: GaitLocus) -> Result<Self, GaitError> {
        locus.validate()?;
        let iks = legs.legs.clone().map(|l| LegIk::new(l.chain));
        let hips = legs.legs.clone().map(|l| l.chain.hip());
        let front = legs.legs.clone().map(|l| l.position.is_front());
        let side = legs
            .legs
            .clone()
            .map(|l| if l.position.is_left() { 1.0 } else { -1.0 });
        let phase_offset = legs
            .legs
            .clone()
            .map(|l| 0.5 * l.position.trot_pair() as Real);
        let home = legs.legs.clone().map(|l| {
            let lim = l.chain.limits;
            l.chain.clamp([0.0, 0.0, 0.5 * (lim[2][0] + lim[2][1])])
        });
        let mut c = Self {
            locus,
            home,
            frame: legs.frame,
            iks,
            hips,
            front,
            side,
            phase_offset,
            last: [[0.0; 3]; 4],
            worst_error_m: 0.0,
            speed_limits: None,
            sent: None,
        };
        c.reset();
        Ok(c)
    }

    /// The same controller with each joint's target moving at most `rad_s[i]` (leg-major,
    /// [`kestrel_sim::urdf::LegPosition::ALL`] order): the loci followed as fast as the
    /// servos can, so a locus faster than a servo is slowed rather than left to saturate it.
    /// The first targets of an episode (its starting posture) are not limited.
    pub fn with_target_speed_limits(mut self, rad_s: [Real; 12]) -> Self {
        self.speed_limits = Some(rad_s);
        self.reset();
        self
    }

    /// The gait.
    pub fn locus(&self) -> &GaitLocus {
        &self.locus
    }

    /// Forget the warm starts (call at every episode start).
    pub fn reset(&mut self) {
        self.last = self.home;
        self.worst_error_m = 0.0;
        self.sent = None;
        let _ = self.targets(0.0);
        self.sent = None;
        self.worst_error_m = 0.0;
    }

    /// The foot target of leg `l` at time `t`, in the base frame.
    pub fn foot_target(&self, l: usize, t: Real) -> Vector {
        let phase = t / self.locus.period + self.phase_offset[l];
        let o = self.locus.foot_offset(self.front[l], phase);
        let body = Vector::new(o.x, self.side[l] * o.y, o.z);
        self.hips[l] + self.frame.to_base(body)
    }

    /// The joint targets at t = 0: the posture an episode starts standing in
    /// ([`QuadrupedEnv::set_initial_joints`](kestrel_sim::quadruped::QuadrupedEnv::set_initial_joints)).
    /// Leaves the controller reset, ready for the episode.
    pub fn starting_posture(&mut self) -> [Real; 12] {
        self.reset();
        let posture = self.targets(0.0);
        self.reset();
        posture
    }

    /// Joint targets at time `t` (leg-major, [`kestrel_sim::urdf::LegPosition::ALL`] order).
    pub fn targets(&mut self, t: Real) -> [Real; 12] {
        let mut out = [0.0; 12];
        for l in 0..4 {
            let target = self.foot_target(l, t);
            let sol = self.iks[l].solve(target, self.last[l]);
            self.worst_error_m = self.worst_error_m.max(sol.error_m);
            self.last[l] = sol.q;
            out[3 * l..3 * l + 3].copy_from_slice(&sol.q);
        }
        self.limit_speed(t, &mut out);
        out
    }

    /// Moves `targets` (for time `t`) no farther from the last targets sent than the speed
    /// limits allow, and records them as sent.
    fn limit_speed(&mut self, t: Real, targets: &mut [Real; 12]) {
        let Some(limits) = self.speed_limits else {
            return;
        };
        if let Some((then, sent)) = self.sent {
            let elapsed = (t - then).max(0.0);
            for ((q, before), limit) in targets.iter_mut().zip(sent).zip(limits) {
                let reach = limit * elapsed;
                // max/min, not clamp: never panics, whatever the limit.
                *q = before + (*q - before).max(-reach).min(reach);
            }
        }
        self.sent = Some((t, *targets));
    }

    /// The fastest each joint is commanded to move over one period, rad/s: finite
    /// differences of the joint targets at `samples` instants of the period (the same IK,
    /// warm-started as in an episode, within the speed limits if any). What the gait asks of
    /// the servos, before any physics.
    pub fn peak_target_speeds(&self, samples: usize) -> [Real; 12] {
        let mut c = self.clone();
        c.reset();
        let dt = self.locus.period / samples.max(1) as Real;
        let mut previous = c.targets(0.0);
        let mut peak: [Real; 12] = [0.0; 12];
        for k in 1..=samples.max(1) {
            let q = c.targets(k as Real * dt);
            for ((p, now), before) in peak.iter_mut().zip(q).zip(previous) {
                *p = (*p).max(((now - before) / dt).abs());
            }
            previous = q;
        }
        peak
    }

    /// The largest IK error since the last reset, m: how far the loci leave the workspace.
    pub fn worst_ik_error_m(&self) -> Real {
        self.worst_error_m
    }
}

/// The gait is open loop: only the observation's time is used.
impl Policy<QuadrupedObservation, [Real; 12]> for GaitController {
    fn reset(&mut self) {
        GaitController::reset(self);
    }

    fn act(&mut self, obs: &QuadrupedObservation) -> [Real; 12] {
        self.targets(obs.time)
    }
}
