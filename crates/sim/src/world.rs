//! [`SimWorld`]: a rapier world built once, sealed, and put back exactly as sealed between
//! episodes, so that no episode depends on what ran in the world before it.
//!
//! Both robots hold their world through it. The helicopter restores only after the full
//! pipeline has stepped (its direct integration touches the body alone, which it resets
//! itself); the quadruped restores before every episode, then adds the scenario's ground.

use std::any::Any;
use std::panic::{AssertUnwindSafe, catch_unwind};

use rapier3d::prelude::*;

/// A rapier world and the state it was sealed in.
pub(crate) struct SimWorld {
    physics: PhysicsWorld,
    sealed: Sealed,
}

/// Every part of a `PhysicsWorld` but its two pipelines, as it was when sealed.
///
/// `PhysicsWorld` is not `Clone` (its pipelines are workspaces); every other part is.
struct Sealed {
    gravity: Vector,
    integration_parameters: IntegrationParameters,
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    bodies: RigidBodySet,
    colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    soft_bodies: SoftBodySet,
    ccd_solver: CCDSolver,
}

/// rapier panicked inside a step, on a state that the callers' finiteness checks did not
/// foresee. Holds the panic's payload, to resume unwinding with or to drop.
pub(crate) struct StepPanicked(pub(crate) Box<dyn Any + Send>);

impl SimWorld {
    /// Seals `physics` as built: [`restore`](Self::restore) returns it to this state.
    pub(crate) fn seal(physics: PhysicsWorld) -> Self {
        // Destructured in full, so that a part rapier adds cannot go unsnapshotted.
        let PhysicsWorld {
            gravity,
            integration_parameters,
            physics_pipeline: _,
            collision_pipeline: _,
            islands,
            broad_phase,
            narrow_phase,
            bodies,
            colliders,
            impulse_joints,
            multibody_joints,
            soft_bodies,
            ccd_solver,
        } = &physics;
        let sealed = Sealed {
            gravity: *gravity,
            integration_parameters: *integration_parameters,
            islands: islands.clone(),
            broad_phase: broad_phase.clone(),
            narrow_phase: narrow_phase.clone(),
            bodies: bodies.clone(),
            colliders: colliders.clone(),
            impulse_joints: impulse_joints.clone(),
            multibody_joints: multibody_joints.clone(),
            soft_bodies: soft_bodies.clone(),
            ccd_solver: ccd_solver.clone(),
        };
        Self { physics, sealed }
    }

    /// Puts every set and structure back as sealed (gravity and integration parameters
    /// included) and gives the world fresh pipelines: they are workspaces only, but a fresh
    /// one leaves nothing of the last episode behind.
    pub(crate) fn restore(&mut self) {
        let PhysicsWorld {
            gravity,
            integration_parameters,
            physics_pipeline,
            collision_pipeline,
            islands,
            broad_phase,
            narrow_phase,
            bodies,
            colliders,
            impulse_joints,
            multibody_joints,
            soft_bodies,
            ccd_solver,
        } = &mut self.physics;
        let sealed = &self.sealed;
        *gravity = sealed.gravity;
        *integration_parameters = sealed.integration_parameters;
        islands.clone_from(&sealed.islands);
        broad_phase.clone_from(&sealed.broad_phase);
        narrow_phase.clone_from(&sealed.narrow_phase);
        bodies.clone_from(&sealed.bodies);
        colliders.clone_from(&sealed.colliders);
        impulse_joints.clone_from(&sealed.impulse_joints);
        multibody_joints.clone_from(&sealed.multibody_joints);
        soft_bodies.clone_from(&sealed.soft_bodies);
        ccd_solver.clone_from(&sealed.ccd_solver);
        *physics_pipeline = PhysicsPipeline::new();
        *collision_pipeline = CollisionPipeline::new();
    }

    /// One step of rapier's full pipeline, without hooks or events.
    ///
    /// rapier can panic on a state no finiteness check foresaw; the panic is caught and
    /// returned, and the world is then unusable until the next [`restore`](Self::restore).
    pub(crate) fn step(&mut self) -> Result<(), StepPanicked> {
        let physics = &mut self.physics;
        catch_unwind(AssertUnwindSafe(|| physics.step())).map_err(StepPanicked)
    }

    /// The world as it stands.
    pub(crate) fn physics(&self) -> &PhysicsWorld {
        &self.physics
    }

    /// The world, to change between steps; [`restore`](Self::restore) undoes every change.
    pub(crate) fn physics_mut(&mut self) -> &mut PhysicsWorld {
        &mut self.physics
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A ball dropped onto a fixed slab: it lands within the steps the tests take, so the
    /// narrow phase, islands and solver all gather history.
    fn ball_on_slab() -> PhysicsWorld {
        let mut physics = PhysicsWorld::new();
        physics.gravity = Vector::new(0.0, 0.0, -9.81);
        let slab = physics.insert_body(RigidBodyBuilder::fixed());
        physics.insert_collider(ColliderBuilder::cuboid(5.0, 5.0, 0.1), Some(slab));
        physics.insert(
            RigidBodyBuilder::dynamic()
                .translation(Vector::new(0.0, 0.0, 0.5))
                .angvel(Vector::new(0.3, -0.2, 0.1)),
            ColliderBuilder::ball(0.1).friction(0.8),
        );
        physics
    }

    /// Every body's pose and velocities, bit by bit, after each of `steps` steps.
    fn trajectory(world: &mut SimWorld, steps: usize) -> Vec<u32> {
        let mut bits = Vec::new();
        for _ in 0..steps {
            assert!(world.step().is_ok());
            for (_, body) in world.physics().bodies.iter() {
                let pose = body.position();
                let words = [pose.translation, body.linvel(), body.angvel()];
                bits.extend(words.iter().flat_map(|v| v.to_array()).map(f32::to_bits));
                bits.extend(pose.rotation.to_array().map(f32::to_bits));
            }
        }
        bits
    }

    #[test]
    fn a_restored_world_replays_a_fresh_worlds_steps_to_the_bit() {
        let mut fresh = SimWorld::seal(ball_on_slab());
        let expected = trajectory(&mut fresh, 120);
        let mut world = SimWorld::seal(ball_on_slab());
        trajectory(&mut world, 300);
        assert!(
            world.physics().contact_pairs().next().is_some(),
            "the ball has landed: the world holds contact history"
        );
        world.restore();
        assert!(world.physics().contact_pairs().next().is_none());
        assert_eq!(trajectory(&mut world, 120), expected);
    }

    #[test]
    fn a_panic_inside_a_step_is_returned_and_restore_recovers_the_world() {
        let mut fresh = SimWorld::seal(ball_on_slab());
        let expected = trajectory(&mut fresh, 60);
        let mut world = SimWorld::seal(ball_on_slab());
        let physics = world.physics_mut();
        let ball = physics.bodies.iter().last().map(|(h, _)| h).unwrap();
        // A joint to a body that is not in the set: rapier indexes the set with it and panics.
        let absent = RigidBodyHandle::from_raw_parts(99, 0);
        physics.insert_impulse_joint(ball, absent, FixedJointBuilder::new());
        assert!(world.step().is_err());
        world.restore();
        assert_eq!(trajectory(&mut world, 60), expected);
    }

    #[test]
    fn restore_undoes_changes_to_the_sets_and_parameters() {
        let mut world = SimWorld::seal(ball_on_slab());
        let before = world.physics().colliders.len();
        let physics = world.physics_mut();
        physics.insert_collider(ColliderBuilder::ball(1.0), None);
        physics.gravity = Vector::ZERO;
        physics.integration_parameters.dt = 0.5;
        world.restore();
        let physics = world.physics();
        assert_eq!(physics.colliders.len(), before);
        assert_eq!(physics.gravity, Vector::new(0.0, 0.0, -9.81));
        assert_eq!(
            physics.integration_parameters.dt,
            IntegrationParameters::default().dt
        );
    }
}
