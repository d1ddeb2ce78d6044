//! The `[objective]` command keys against `kind`, and paths relative to the config file.

use super::*;

/// The error `objective` gives in a gait config, as `(key, expected)`.
fn refused(objective: GaitObjectiveSection) -> (String, String) {
    let mut config = GaitConfig::for_robot("robot.urdf");
    config.objective = objective;
    let e = config.validate().unwrap_err();
    (e.key, e.expected)
}

fn velocity() -> GaitObjectiveSection {
    GaitObjectiveSection {
        kind: ObjectiveKind::Velocity,
        ..Default::default()
    }
}

#[test]
fn the_default_objective_is_max_speed_with_no_command() {
    let o = GaitObjectiveSection::default();
    assert_eq!(o.kind, ObjectiveKind::MaxSpeed);
    assert_eq!(o.command(), None);
    assert!(GaitConfig::for_robot("r.urdf").validate().is_ok());
}

#[test]
fn a_command_without_kind_velocity_is_refused_naming_the_key() {
    for (key, o) in [
        (
            "objective.speed_m_s",
            GaitObjectiveSection {
                speed_m_s: Some(0.3),
                ..Default::default()
            },
        ),
        (
            "objective.froude",
            GaitObjectiveSection {
                froude: Some(0.25),
                ..Default::default()
            },
        ),
        (
            "objective.yaw_rate_rad_s",
            GaitObjectiveSection {
                yaw_rate_rad_s: Some(0.5),
                ..Default::default()
            },
        ),
    ] {
        let (k, expected) = refused(o);
        assert_eq!(k, key);
        assert!(expected.contains("kind = \"velocity\""), "{expected}");
    }
}

#[test]
fn a_velocity_command_takes_at_most_one_positive_speed() {
    // Neither: a moderate trot, Froude 0.25.
    assert_eq!(
        velocity().command(),
        Some(Command {
            speed: CommandedSpeed::Froude(0.25),
            yaw_rate_rad_s: 0.0
        })
    );
    let both = GaitObjectiveSection {
        speed_m_s: Some(0.3),
        froude: Some(0.25),
        ..velocity()
    };
    let (key, expected) = refused(both);
    assert_eq!(key, "objective.froude");
    assert!(expected.contains("not both"), "{expected}");
    let (key, _) = refused(GaitObjectiveSection {
        speed_m_s: Some(0.0),
        ..velocity()
    });
    assert_eq!(key, "objective.speed_m_s");
    let (key, _) = refused(GaitObjectiveSection {
        froude: Some(-0.1),
        ..velocity()
    });
    assert_eq!(key, "objective.froude");
    let (key, _) = refused(GaitObjectiveSection {
        froude: Some(0.25),
        yaw_rate_rad_s: Some(f64::NAN),
        ..velocity()
    });
    assert_eq!(key, "objective.yaw_rate_rad_s");
    let (key, _) = refused(GaitObjectiveSection {
        froude: Some(0.25),
        cost_of_transport_penalty: -1.0,
        ..velocity()
    });
    assert_eq!(key, "objective.cost_of_transport_penalty");
    let (key, _) = refused(GaitObjectiveSection {
        initial_period_scale: 0.0,
        ..velocity()
    });
    assert_eq!(key, "objective.initial_period_scale");
}

#[test]
fn a_velocity_command_turns_straight_unless_a_yaw_rate_is_given() {
    let o = GaitObjectiveSection {
        speed_m_s: Some(0.3),
        ..velocity()
    };
    assert_eq!(
        o.command(),
        Some(Command {
            speed: CommandedSpeed::MetresPerSecond(0.3),
            yaw_rate_rad_s: 0.0
        })
    );
    let o = GaitObjectiveSection {
        froude: Some(0.25),
        yaw_rate_rad_s: Some(-0.5),
        ..velocity()
    };
    assert_eq!(
        o.command(),
        Some(Command {
            speed: CommandedSpeed::Froude(0.25),
            yaw_rate_rad_s: -0.5
        })
    );
}

#[test]
fn package_paths_are_relative_to_the_config_file() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("packages")).unwrap();
    let file = dir.path().join("gait.toml");
    let text = "task = \"gait\"\n[robot]\nurdf = \"r.urdf\"\npackage_paths = [\"packages\"]\n";
    std::fs::write(&file, text).unwrap();
    let (config, _) = kestrel_config::file::load::<GaitConfig>(&file, &[]).unwrap();
    let want = std::fs::canonicalize(dir.path().join("packages")).unwrap();
    assert_eq!(config.robot.package_paths, vec![want]);
}
