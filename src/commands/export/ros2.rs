//! The ROS 2 export: `trajectory_msgs/msg/JointTrajectory` messages as YAML (what `ros2
//! topic pub` takes), and the servos as ros2_control-style gains and limits.
//!
//! start.yaml holds the transition (its first point is the standing posture, at time 0);
//! cycle.yaml the cycle (whole gait periods, closing on the control grid), timed from its
//! own start, ending with its first point again one control period after its last, so a
//! player that sends it over and over loops the gait.

use std::fmt::Write;

use kestrel_tasks::gait::GaitPlayback;

use super::Clock;

/// A JointTrajectory of `points` (time since the message's start, ns; positions).
fn trajectory(gait: &GaitPlayback, what: &str, points: &[(u64, &[f32; 12])]) -> String {
    let mut out = format!(
        "# kestrel export: {what} (trajectory_msgs/msg/JointTrajectory)\n\
         header:\n  stamp:\n    sec: 0\n    nanosec: 0\n  frame_id: ''\njoint_names:\n"
    );
    for name in &gait.joint_names {
        let _ = writeln!(out, "  - {name}");
    }
    out.push_str("points:\n");
    for (ns, q) in points {
        let positions: Vec<String> = gait.actuated(q).map(|v| v.to_string()).collect();
        let _ = write!(
            out,
            "  - positions: [{}]\n    velocities: []\n    accelerations: []\n    effort: []\n    \
             time_from_start:\n      sec: {}\n      nanosec: {}\n",
            positions.join(", "),
            ns / 1_000_000_000,
            ns % 1_000_000_000
        );
    }
    out
}

/// The transition from the standing posture, one point per control period.
pub fn start(gait: &GaitPlayback) -> String {
    let clock = Clock::of(gait);
    let points: Vec<(u64, &[f32; 12])> = gait
        .transition
        .iter()
        .enumerate()
        .map(|(k, q)| (k as u64 * clock.dt_ns, q))
        .collect();
    trajectory(gait, "the transition from standing into the gait", &points)
}

/// The cycle, closed by its first point a control period after its last.
pub fn cycle(gait: &GaitPlayback) -> String {
    let clock = Clock::of(gait);
    let mut points: Vec<(u64, &[f32; 12])> = gait
        .cycle
        .iter()
        .enumerate()
        .map(|(k, q)| (k as u64 * clock.dt_ns, q))
        .collect();
    if let Some(first) = gait.cycle.first() {
        points.push((clock.cycle_ns, first));
    }
    trajectory(gait, "one gait cycle, to repeat", &points)
}

/// The servos: PD gains (`p` N m/rad, `d` N m s/rad) as ros2_control's joint trajectory
/// controller names them, and each joint's limits.
pub fn joints(gait: &GaitPlayback) -> String {
    let mut out = String::from(
        "# kestrel export: the simulated servos. gains: the PD the simulation drove the\n\
         # targets with (p N m/rad, d N m s/rad); limits: position (rad), effort (torque at\n\
         # rest, N m), velocity (no-load speed, rad/s), damping (N m s/rad).\njoints:\n",
    );
    for name in &gait.joint_names {
        let _ = writeln!(out, "  - {name}");
    }
    out.push_str("gains:\n");
    for (name, s) in gait.joint_names.iter().zip(gait.actuated(&gait.servos)) {
        let _ = writeln!(out, "  {name}: {{p: {}, d: {}, i: 0.0}}", s.kp, s.kd);
    }
    out.push_str("limits:\n");
    for (name, s) in gait.joint_names.iter().zip(gait.actuated(&gait.servos)) {
        let _ = writeln!(
            out,
            "  {name}: {{lower: {}, upper: {}, effort: {}, velocity: {}, damping: {}}}",
            s.limits[0], s.limits[1], s.effort, s.velocity, s.damping
        );
    }
    out
}
