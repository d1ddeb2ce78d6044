//! A policy of your own on kestrel's hover environment.
//!
//! kestrel's environments take any controller: here a hand-written cascaded controller
//! (position -> desired tilt -> controls) flies the rapier helicopter beside the published
//! weak baseline, on the same gusty scenarios.
//!
//!     cargo run --release --example own_policy

use kestrel::policies::{HoverController, Policy};
use kestrel::sim::helicopter::{
    FlightStatus, HelicopterBody, HoverAction, HoverEnv, HoverEnvConfig, HoverObservation,
};
use kestrel::sim::run_episode;
use kestrel_config::Validate;

/// Position errors ask for a tilt; tilt and rate errors drive the cyclic controls.
struct Cascade {
    tilt_per_metre: f64,
    tilt_per_m_s: f64,
}

impl Policy<HoverObservation, HoverAction> for Cascade {
    fn act(&mut self, o: &HoverObservation) -> HoverAction {
        let [u, v, w] = o.body_velocity;
        let [ex, ey, ez] = o.body_position_error;
        let [p, q, r] = o.body_rate;
        let [qx, qy, qz] = o.quaternion_xyz;
        // Forward error -> pitch nose up to fly back (body x forward, z down).
        let pitch_wanted = (self.tilt_per_metre * ex + self.tilt_per_m_s * u).clamp(-0.2, 0.2);
        let roll_wanted = (-self.tilt_per_metre * ey - self.tilt_per_m_s * v).clamp(-0.2, 0.2);
        let aileron = 0.02 + 0.4 * (roll_wanted - 2.0 * qx) - 0.02 * p;
        let elevator = -0.4 * (pitch_wanted - 2.0 * qy) + 0.02 * q;
        let rudder = -0.2 * qz - 0.02 * r;
        let collective = 0.23 + 0.06 * ez + 0.15 * w;
        [aileron, elevator, rudder, collective].map(|c| c.clamp(-1.0, 1.0))
    }
}

/// Mean return and crashes of `policy` over `seeds`, each episode through kestrel's one
/// episode loop.
fn mean_return(
    env: &mut HoverEnv,
    policy: &mut impl Policy<HoverObservation, HoverAction>,
    seeds: std::ops::Range<u64>,
) -> (f64, usize) {
    let (mut total, mut crashes, n) = (0.0, 0, seeds.end - seeds.start);
    for seed in seeds {
        let episode = run_episode(env, seed, policy, &mut ());
        total += episode.episode_return;
        crashes += usize::from(episode.outcome.status != FlightStatus::Flying);
    }
    (total / n as f64, crashes)
}

fn main() {
    let mut env = HoverEnv::new(
        &HelicopterBody::bundled(),
        HoverEnvConfig::default().validated().unwrap(),
    )
    .expect("the default config is valid");
    let mut cascade = Cascade {
        tilt_per_metre: 0.03,
        tilt_per_m_s: 0.06,
    };
    let (ours, our_crashes) = mean_return(&mut env, &mut cascade, 0..10);
    let mut baseline = HoverController::weak_baseline();
    let (baseline, base_crashes) = mean_return(&mut env, &mut baseline, 0..10);
    println!("10 gusty 60 s episodes, mean return (closer to 0 is better):");
    println!("  cascade:       {ours:9.2}  crashes {our_crashes}");
    println!("  weak baseline: {baseline:9.2}  crashes {base_crashes}");
}
