//! The CSV export: trajectory.csv (a row per control step) and joints.csv (a row per joint).

use std::fmt::Write;

use kestrel_tasks::gait::GaitPlayback;

use super::{Clock, seconds};

/// `segment,time_s,JOINT...`: the `stand` row, the `transition` rows, the `cycle` rows;
/// `time_s` since setting off. Angles are written to f32's round-trip precision: the
/// targets the simulation sent, to the bit.
pub fn trajectory(gait: &GaitPlayback) -> String {
    let clock = Clock::of(gait);
    let mut out = format!("segment,time_s,{}\n", gait.joint_names.join(","));
    let mut row = |segment: &str, ns: u64, q: &[f32; 12]| {
        // The actuated joints' columns only (no absent abduction).
        let angles: Vec<String> = gait.actuated(q).map(f32::to_string).collect();
        let _ = writeln!(out, "{segment},{},{}", seconds(ns), angles.join(","));
    };
    row("stand", 0, &gait.stand);
    for (k, q) in gait.transition.iter().enumerate() {
        row("transition", k as u64 * clock.dt_ns, q);
    }
    for (k, q) in gait.cycle.iter().enumerate() {
        row("cycle", clock.cycle_start_ns + k as u64 * clock.dt_ns, q);
    }
    out
}

/// One row per joint: its position limits and the simulated servo's PD gains and torque
/// limits.
pub fn joints(gait: &GaitPlayback) -> String {
    let mut out = String::from(
        "joint,lower_rad,upper_rad,kp_nm_per_rad,kd_nm_s_per_rad,effort_nm,\
         no_load_speed_rad_s,damping_nm_s_per_rad\n",
    );
    for (name, s) in gait.joint_names.iter().zip(gait.actuated(&gait.servos)) {
        let _ = writeln!(
            out,
            "{name},{},{},{},{},{},{},{}",
            s.limits[0], s.limits[1], s.kp, s.kd, s.effort, s.velocity, s.damping
        );
    }
    out
}
