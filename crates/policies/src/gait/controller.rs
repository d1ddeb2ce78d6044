//! [`GaitController`]: a gait driving a particular robot, through leg IK to joint targets.

use kestrel_sim::Policy;
use kestrel_sim::quadruped::QuadrupedObservation;
use kestrel_sim::urdf::{BodyFrame, Legs};
use rapier3d::math::{Real, Vector};

use super::{GaitError, GaitLocus};
use crate::ik::LegIk;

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
    /// The commanded turn the loci follow ([`Self::with_turn`]); `None` walks straight.
    turn: Option<Turn>,
}

/// A turn of constant curvature that every foot's locus follows.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Turn {
    /// Path curvature, 1/m, counter-clockwise positive.
    curvature_per_m: Real,
    /// Each foot's locus centre in the walking frame (forward, left), relative to the
    /// centre of the four hips (where the turn is taken about), m.
    nominal: [[Real; 2]; 4],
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
            turn: None,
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

    /// The same controller walking a turn of `curvature_per_m` (1/m, counter-clockwise
    /// positive: a commanded yaw rate over the commanded speed): each foot's stance follows
    /// the arc the ground under it describes in the body's frame while the body walks that
    /// turn, so a foot at (x, y) from the hips' centre (x forward, y left) sweeps
    /// (1 - k y, k x) per metre of stride instead of straight back. The inner feet's strides
    /// shorten, the outer ones' lengthen, and the front and rear feet push sideways in
    /// opposite directions: the yaw a walk engine's turn input gives. A skew alone cannot:
    /// it is mirrored left and right, so the two trot pairs' yaw moments cancel over a
    /// period. A curvature of 0 leaves the controller unchanged, to the bit.
    pub fn with_turn(mut self, curvature_per_m: Real) -> Self {
        if curvature_per_m == 0.0 {
            self.turn = None;
            return self;
        }
        let hips = self.hips.map(|h| self.frame.from_base(h));
        let centre = hips.iter().fold(Vector::ZERO, |a, h| a + *h) / 4.0;
        let nominal = std::array::from_fn(|l| {
            let (x0, y0) = if self.front[l] {
                (self.locus.front_locus_x, self.locus.front_locus_y)
            } else {
                (self.locus.rear_locus_x, self.locus.rear_locus_y)
            };
            let hip = hips[l] - centre;
            [hip.x + x0, hip.y + self.side[l] * y0]
        });
        self.turn = Some(Turn {
            curvature_per_m,
            nominal,
        });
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
        let along = self.locus.along_locus(self.front[l], phase);
        let o = self.locus.offset_along(self.front[l], along);
        let mut body = Vector::new(o.x, self.side[l] * o.y, o.z);
        if let Some(turn) = &self.turn {
            let (x, _) = along;
            let [ahead, left] = turn.nominal[l];
            body.x -= turn.curvature_per_m * left * x;
            body.y += turn.curvature_per_m * ahead * x;
        }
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
