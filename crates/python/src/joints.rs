//! A quadruped's joints as Python sees them: its actuated leg joints only.
//!
//! kestrel's simulator keeps 12 leg joint slots (leg-major, three per leg, body outwards); a
//! leg of two joints (hip pitch and knee, no abduction) leaves its abduction slot absent, with
//! no simulated joint and a servo that drives nothing. Python's actions, observations, joint
//! targets and joint positions list the actuated slots alone, in the same order: a robot
//! of three-joint legs keeps all 12, an 8-actuator robot has 8.

use kestrel_sim::quadruped::QuadrupedRobot;

/// Which of the 12 leg joint slots are actuated, and so visible from Python.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ActuatedJoints {
    slots: [bool; 12],
}

impl ActuatedJoints {
    /// The actuated slots of `robot`'s legs.
    pub fn of(robot: &QuadrupedRobot) -> Self {
        Self {
            slots: robot.legs.actuated_slots(),
        }
    }

    /// How many there are: the length of an action.
    pub fn len(&self) -> usize {
        self.slots.iter().filter(|&&a| a).count()
    }

    /// The actuated entries of a 12-slot vector, in slot order.
    pub fn pick<'a, T: Copy>(&'a self, all: &'a [T; 12]) -> impl Iterator<Item = T> + 'a {
        all.iter()
            .zip(self.slots)
            .filter_map(|(&value, actuated)| actuated.then_some(value))
    }

    /// The 12-slot vector of `values` (one per actuated slot, [`Self::len`] of them, checked
    /// by the caller): an absent slot gets 0, the angle its locked hinge is held at.
    pub fn spread(&self, values: &[f32]) -> [f32; 12] {
        debug_assert_eq!(values.len(), self.len(), "one value per actuated joint");
        let mut out = [0.0; 12];
        let mut given = values.iter();
        for (slot, actuated) in out.iter_mut().zip(self.slots) {
            if actuated {
                *slot = *given.next().expect("one value per actuated joint");
            }
        }
        out
    }
}
