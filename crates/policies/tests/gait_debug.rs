use kestrel_policies::gait::{GaitController, GaitLocus, leg_length};
use kestrel_policies::ik::LegIk;
use kestrel_sim::quadruped::{QuadrupedConfig, QuadrupedRobot};

#[test]
#[ignore]
fn debug_ers7() {
    let p = format!(
        "{}/../../../shared/urdf-corpus/aibo_ers7_dkotfis.urdf",
        env!("CARGO_MANIFEST_DIR")
    );
    let mut c = QuadrupedConfig {
        recompute_inertia: true,
        ..Default::default()
    };
    c.servo.effort_nm = Some(2.0);
    c.servo.velocity_rad_s = Some(6.0);
    c.servo.damping_nms = Some(0.02);
    let r = QuadrupedRobot::load(&p, &c).unwrap();
    println!("frame {:?} L {}", r.legs.frame, leg_length(&r.legs));
    let mut locus = GaitLocus::default_for(&r.legs);
    for h in [0.09f32, 0.1, 0.11, 0.12, 0.13] {
        locus.front_body_height = h;
        locus.rear_body_height = h;
        println!(
            "h {h} worst {}",
            kestrel_policies::gait::worst_ik_error(&r.legs, &locus, 40)
        );
    }
    let locus = GaitLocus::default_for(&r.legs);
    println!("{locus:?}");
    let g = GaitController::new(&r.legs, locus).unwrap();
    for (l, leg) in r.legs.legs.iter().enumerate() {
        let ik = LegIk::new(leg.chain);
        println!(
            "{:?} hip {:?} foot0 {:?} len {} limits {:?}",
            leg.position,
            leg.chain.hip(),
            leg.chain.foot_position([0.0; 3]),
            leg.chain.foot_position([0.0; 3]).distance(leg.chain.hip()),
            leg.chain.limits
        );
        for t in [0.0, 0.1, 0.2, 0.3, 0.4] {
            let target = g.foot_target(l, t);
            let s = ik.solve(target, [0.0, 0.0, 0.785]);
            println!("  t {t} target {target:?} err {} q {:?}", s.error_m, s.q);
        }
    }
}
