//! Front or rear from a leg's names, in the usual naming conventions.

use super::super::model::RobotModel;

/// Whether a leg's names say it is a front leg (`Some(true)`) or a rear one, from its
/// joints' and their child links' names, hip first: the first name that says either wins.
pub(super) fn named_end(model: &RobotModel, joints: [Option<usize>; 3]) -> Option<bool> {
    joints.iter().flatten().find_map(|&j| {
        let joint = &model.joints[j];
        end_in_name(&joint.name).or_else(|| end_in_name(&model.links[joint.child].name))
    })
}

/// `Some(true)` for a name marking a front leg (`leftFrontLeg`, `FL_hip`, `fl_rotator`,
/// `legRF1`), `Some(false)` for a rear one (`rear_left`, `RL_calf`, `hl_knee`, `legLB1`).
fn end_in_name(name: &str) -> Option<bool> {
    // Words: split at non-letters and where a lower-case letter meets an upper-case one.
    let mut words: Vec<String> = Vec::new();
    let mut prev_lower = false;
    for ch in name.chars() {
        if !ch.is_ascii_alphabetic() {
            prev_lower = false;
            words.push(String::new());
            continue;
        }
        if ch.is_ascii_uppercase() && prev_lower {
            words.push(String::new());
        }
        prev_lower = ch.is_ascii_lowercase();
        match words.last_mut() {
            Some(w) => w.push(ch.to_ascii_lowercase()),
            None => words.push(ch.to_ascii_lowercase().to_string()),
        }
    }
    words.iter().find_map(|w| match w.as_str() {
        "front" | "fore" | "fl" | "fr" | "lf" | "rf" => Some(true),
        "rear" | "hind" | "back" | "rl" | "rr" | "hl" | "hr" | "lh" | "rh" | "lb" | "rb" | "bl"
        | "br" => Some(false),
        _ => None,
    })
}

#[cfg(test)]
mod tests {
    use super::end_in_name;

    #[test]
    fn leg_names_say_front_or_rear_in_the_usual_conventions() {
        for front in [
            "leftFrontLegMotor",
            "FL_hip_joint",
            "fl_rotator",
            "legRF1",
            "fore_leg",
        ] {
            assert_eq!(end_in_name(front), Some(true), "{front}");
        }
        for rear in [
            "rightRearToe",
            "RL_calf",
            "hl_knee",
            "legLB2",
            "hind_left_hip",
        ] {
            assert_eq!(end_in_name(rear), Some(false), "{rear}");
        }
        for neither in ["hip", "leg1", "thigh_joint", "rotator", "base_link"] {
            assert_eq!(end_in_name(neither), None, "{neither}");
        }
    }
}
