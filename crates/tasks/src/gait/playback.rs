//! The learned gait as what a robot plays: the joint targets the controller sends at the
//! control rate, from the standing posture through the first cycle (the transition) into
//! the cycle to repeat, and the servos the simulation drove them with.
//!
//! The gait is open loop (its targets depend on time alone, and on the targets sent before
//! through the speed limit of `policy.target_speed_fraction`), so these rows are exactly
//! what a simulated episode sends, one per control step; [`PlaybackPolicy`] plays them
//! back and walks the robot as the gait does.
//!
//! A searched gait's period falls off the control grid (0.3337 s is 33.37 steps), so one
//! period of rows cannot be looped as it is sent: looping it by phase, interpolating
//! between rows, sends targets the controller never sent, rounded at the corners the
//! speed limit puts in them, and walked that way the gait lost 4 to 11 % of its speed
//! (the cycle taken after 1 to 12 settled periods, 12 s episodes). So the cycle spans as
//! many whole periods as close on the grid ([`grid_loop`]: 11 periods in 367 steps for
//! 0.3337 s, 3 in 91 for 0.3033 s), rows one per control step and no interpolation; the
//! loop slips by under 0.05 of a step (0.5 ms) each time round. It is taken from where the
//! targets have settled: the first period boundary after which a loop repeats the loop
//! before it (within [`SETTLED_RAD`] plus what the slip accounts for), since the speed
//! limit makes the first period from standing differ (by 0.17 rad); the transition is
//! every row before it.

use kestrel_policies::GaitController;
use kestrel_policies::gait::GaitError;
use kestrel_sim::Policy;
use kestrel_sim::quadruped::{QuadrupedObservation, QuadrupedRobot, Servo};
use kestrel_sim::urdf::Leg;

use super::GaitObjective;

/// One gait's joint targets over time, per joint, radians.
#[derive(Clone, Debug, PartialEq)]
pub struct GaitPlayback {
    /// The actuated joints in target order (leg-major: front-left, front-right, rear-left,
    /// rear-right; body outwards), by their robot-file names: 12, or 8 for legs without
    /// abduction.
    pub joint_names: Vec<String>,
    /// Each named joint's slot in the 12-wide target rows and servos (the rows keep a slot
    /// for an absent abduction, held at 0, which no robot joint plays).
    pub joint_slots: Vec<usize>,
    /// The control period, s: one row of targets per period.
    pub control_dt_s: f32,
    /// The gait's period, s: the cycle repeats with it.
    pub period_s: f32,
    /// The posture the robot stands in before it sets off (the episode's initial joints;
    /// also the first transition row).
    pub stand: [f32; 12],
    /// The targets sent at each control step from the standing posture until they settle
    /// (the speed limit of `policy.target_speed_fraction` shapes the first period).
    pub transition: Vec<[f32; 12]>,
    /// The targets sent at each control step after the transition, from
    /// [`Self::cycle_start_s`], over [`Self::cycle_periods`] gait periods: the cycle to
    /// loop, its last row leading back to its first one control step later.
    pub cycle: Vec<[f32; 12]>,
    /// The gait periods the cycle spans: the fewest that close on the control grid.
    pub cycle_periods: usize,
    /// The simulated servos, in target order: gains and torque limits.
    pub servos: [Servo; 12],
    /// The PD tracked the targets' rate (their change over the last control period) too.
    pub velocity_feedforward: bool,
    /// The available torque fell linearly from `effort` at rest to zero at the no-load
    /// speed (the servo model); off, a constant cap of `effort`.
    pub torque_speed_line: bool,
}

/// The most gait periods the cycle spans to close on the control grid.
pub const MAX_CYCLE_PERIODS: usize = 16;
/// How far off the grid the cycle may close, in control steps: its phase slip per loop.
const GRID_TOLERANCE_STEPS: f32 = 0.05;
/// How close (rad, every joint and row) a loop of targets must come to the loop before it
/// for the targets to count as settled, beyond what the loop's slip off the grid accounts
/// for (the targets' fastest change per control step times the slip in steps).
pub const SETTLED_RAD: f32 = 1e-3;
/// The most periods the transition may take to settle.
const MAX_SETTLING_PERIODS: usize = 20;

/// The names of `robot`'s actuated leg joints, in target order (12, or fewer where legs
/// lack abduction); [`joint_slots`] gives their slots.
pub fn joint_names(robot: &QuadrupedRobot) -> Vec<String> {
    robot
        .legs
        .legs
        .iter()
        .flat_map(Leg::actuated_joints)
        .map(|j| robot.model.joints[j].name.clone())
        .collect()
}

/// The slot in the 12-wide targets of each of [`joint_names`]' joints.
pub fn joint_slots(robot: &QuadrupedRobot) -> Vec<usize> {
    let actuated = robot.legs.actuated_slots();
    (0..12).filter(|&i| actuated[i]).collect()
}

/// The fewest whole gait periods that close on the control grid (within
/// [`GRID_TOLERANCE_STEPS`]), up to [`MAX_CYCLE_PERIODS`], else the count that comes
/// closest: (periods, control steps).
pub fn grid_loop(period_s: f32, dt_s: f32) -> (usize, usize) {
    let slip = |m: usize| {
        let steps = m as f32 * period_s / dt_s;
        (steps - steps.round()).abs()
    };
    let periods = (1..=MAX_CYCLE_PERIODS)
        .find(|&m| slip(m) <= GRID_TOLERANCE_STEPS)
        .or_else(|| (1..=MAX_CYCLE_PERIODS).min_by(|&a, &b| slip(a).total_cmp(&slip(b))))
        .unwrap_or(1);
    let steps = ((periods as f32 * period_s / dt_s).round() as usize).max(1);
    (periods, steps)
}

/// The largest difference between the `steps` rows from `start` and the `steps` after them.
fn loop_gap(sent: &[[f32; 12]], start: usize, steps: usize) -> f32 {
    (start..start + steps)
        .flat_map(|row| sent[row].iter().zip(&sent[row + steps]))
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f32::max)
}

/// `params`' gait on `objective`'s robot as a playback, or why they are not a valid gait.
pub fn playback(objective: &GaitObjective, params: &[f64]) -> Result<GaitPlayback, GaitError> {
    let mut controller: GaitController = objective.controller(params)?;
    let env = objective.env_config();
    let dt = env.control_dt();
    let period = controller.locus().period;
    let stand = controller.starting_posture();
    // Control steps whose start lies within one period: ceil(period / dt).
    let steps_per_period = ((period / dt) - 1e-4).ceil().max(1.0) as usize;
    let (cycle_periods, cycle_steps) = grid_loop(period, dt);
    // What an episode sends, at the times it asks: its clock adds the control period at
    // every step. Enough for the last candidate start and two loops after it.
    let rows = MAX_SETTLING_PERIODS * steps_per_period + 2 * cycle_steps;
    let mut time = 0.0;
    let sent: Vec<[f32; 12]> = (0..rows)
        .map(|_| {
            let q = controller.targets(time);
            time += dt;
            q
        })
        .collect();
    // A settled loop differs from the one before only by the loop's slip off the grid
    // (the targets' fastest change per step times the slip, in steps).
    let slip_steps = (cycle_periods as f32 * period / dt - cycle_steps as f32).abs();
    let fastest_step = sent[steps_per_period..]
        .windows(2)
        .flat_map(|w| w[0].iter().zip(&w[1]).map(|(a, b)| (a - b).abs()))
        .fold(0.0, f32::max);
    let settled = SETTLED_RAD + slip_steps * fastest_step;
    // The first period from standing always differs; from the next on, the first start
    // whose loop repeats (else the one that comes closest).
    let starts = (1..=MAX_SETTLING_PERIODS).map(|k| k * steps_per_period);
    let start = starts
        .clone()
        .find(|&s| loop_gap(&sent, s, cycle_steps) <= settled)
        .or_else(|| {
            starts.min_by(|&a, &b| {
                loop_gap(&sent, a, cycle_steps).total_cmp(&loop_gap(&sent, b, cycle_steps))
            })
        })
        .unwrap_or(steps_per_period);
    Ok(GaitPlayback {
        joint_names: joint_names(objective.robot()),
        joint_slots: joint_slots(objective.robot()),
        control_dt_s: dt,
        period_s: period,
        stand,
        transition: sent[..start].to_vec(),
        cycle: sent[start..start + cycle_steps].to_vec(),
        cycle_periods,
        servos: objective.robot().servos,
        velocity_feedforward: env.servo.velocity_feedforward,
        torque_speed_line: env.servo.enabled,
    })
}

impl GaitPlayback {
    /// The named joints' values of a 12-wide row (targets or servos), in
    /// [`Self::joint_names`] order: the actuated joints only.
    pub fn actuated<'a, T>(&'a self, row: &'a [T; 12]) -> impl Iterator<Item = &'a T> + 'a {
        self.joint_slots.iter().map(move |&i| &row[i])
    }

    /// When the cycle starts, s since the robot set off.
    pub fn cycle_start_s(&self) -> f32 {
        self.transition.len() as f32 * self.control_dt_s
    }

    /// How long the cycle lasts, s: a whole number of control steps.
    pub fn cycle_s(&self) -> f32 {
        self.cycle.len() as f32 * self.control_dt_s
    }

    /// The targets at time `t` as a player sends them: the transition row of the control
    /// step `t` falls in, then the cycle's rows one per control step, over and over (linear
    /// between rows, should `t` fall between control steps).
    pub fn targets_at(&self, t: f32) -> [f32; 12] {
        let dt = self.control_dt_s;
        let step = (t / dt).round().max(0.0) as usize;
        if step < self.transition.len() || self.cycle.is_empty() {
            return self.transition[step.min(self.transition.len() - 1)];
        }
        let steps = (t - self.cycle_start_s()) / dt;
        let n = self.cycle.len() as i64;
        // On a control step (to float rounding of the clock): that row, to the bit.
        let nearest = steps.round();
        if (steps - nearest).abs() < 1e-3 {
            return self.cycle[(nearest as i64).rem_euclid(n) as usize];
        }
        let base = steps.floor();
        let w = (steps - base).clamp(0.0, 1.0);
        let row = (base as i64).rem_euclid(n) as usize;
        let next = (row + 1) % self.cycle.len();
        std::array::from_fn(|j| self.cycle[row][j] + w * (self.cycle[next][j] - self.cycle[row][j]))
    }
}

/// A [`GaitPlayback`] played open loop: the targets at each observation's time.
pub struct PlaybackPolicy<'a>(pub &'a GaitPlayback);

impl Policy<QuadrupedObservation, [f32; 12]> for PlaybackPolicy<'_> {
    fn act(&mut self, observation: &QuadrupedObservation) -> [f32; 12] {
        self.0.targets_at(observation.time)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gait::GaitConfig;
    use crate::{GaitTask, Task};
    use kestrel_config::Validate;
    use kestrel_sim::run_episode;

    fn task(episode_s: f32) -> GaitTask {
        let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/aibo.urdf");
        let mut config = GaitConfig::for_robot(urdf);
        config.env.episode_s = episode_s;
        GaitTask::new(config.validated().unwrap()).unwrap()
    }

    #[test]
    fn the_transition_and_cycle_are_what_an_episode_sends_and_the_cycle_closes() {
        let t = task(1.0);
        let params = t.default_params();
        let p = playback(t.gait(), &params).unwrap();
        assert_eq!(p.joint_names.len(), 12);
        assert_eq!(
            p.transition[0], p.stand,
            "it sets off from the standing posture"
        );
        // The cycle is whole periods, on the grid to within 0.05 of a step.
        let steps = p.cycle_periods as f32 * p.period_s / p.control_dt_s;
        assert_eq!(p.cycle.len(), steps.round() as usize);
        assert!((steps - steps.round()).abs() <= 0.05, "{steps}");
        // Played back step by step, transition and cycle are the controller's targets to
        // the bit, and a loop later the controller sends the cycle again (settled).
        let mut controller = t.gait().controller(&params).unwrap();
        controller.reset();
        let mut time = 0.0;
        for row in p.transition.iter().chain(&p.cycle) {
            assert_eq!(controller.targets(time), *row);
            assert_eq!(p.targets_at(time), *row);
            time += p.control_dt_s;
        }
        for row in &p.cycle {
            let again = controller.targets(time);
            let gap = again.iter().zip(row).map(|(a, b)| (a - b).abs());
            assert!(gap.fold(0.0, f32::max) <= SETTLED_RAD);
            time += p.control_dt_s;
        }
        // The player's loop closes on the first row one control step after the last.
        let closed = p.targets_at(p.cycle_start_s() + p.cycle_s());
        let gap = closed.iter().zip(p.cycle[0]).map(|(a, b)| (a - b).abs());
        assert!(gap.fold(0.0, f32::max) < 1e-4);
    }

    #[test]
    fn a_period_off_the_grid_loops_over_the_fewest_periods_that_close_on_it() {
        assert_eq!(grid_loop(0.3, 0.01), (1, 30));
        assert_eq!(grid_loop(0.334, 0.01), (5, 167));
        assert_eq!(grid_loop(0.333_680_7, 0.01), (11, 367));
    }

    #[test]
    fn played_open_loop_the_playback_walks_as_the_gait_does() {
        let t = task(3.0);
        let params = t.default_params();
        let watched = t.watch(&params, 3).unwrap().metrics;
        let p = playback(t.gait(), &params).unwrap();
        let mut env = t.gait().env();
        env.set_initial_joints(p.stand);
        let replayed = run_episode(&mut env, 3, &mut PlaybackPolicy(&p), &mut ()).outcome;
        let ratio = replayed.speed_m_s / watched.speed_m_s;
        println!("replayed / watched speed = {ratio}");
        assert!(!replayed.fell && watched.speed_m_s > 0.05, "{watched:?}");
        assert!((ratio - 1.0).abs() < 0.02, "speed ratio {ratio}");
    }
}
