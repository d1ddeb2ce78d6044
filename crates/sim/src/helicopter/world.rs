//! The helicopter's rapier world: built once, restored between episodes, and advanced by
//! rapier's direct integration while airborne and by the full pipeline near the ground.
//!
//! A hovering helicopter touches nothing, and for a lone free body rapier's own public
//! integration functions do exactly what `PhysicsPipeline::step` does, at a fraction of the
//! cost (the pipeline's island solver has fixed costs no setting removes). They know nothing
//! of contacts, though, so whenever the airframe could reach the ground within a substep the
//! world is stepped by the full pipeline instead, which collides.

use rapier3d::prelude::*;

use super::body::HelicopterBody;
use crate::world::SimWorld;

/// Extra clearance, metres, beyond the airframe's reach and a substep's travel, below which
/// the full pipeline takes over: it covers the pipeline's contact prediction distance and
/// leaves the narrow phase a few substeps to see the ground coming.
const GROUND_MARGIN_M: f32 = 0.5;

/// How one physics substep was advanced.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PhysicsPath {
    /// rapier's public integration functions on the lone body.
    Direct,
    /// rapier's full `PhysicsPipeline::step` (broad phase, contacts, solver, CCD).
    Pipeline,
}

/// The helicopter's body (and the ground) in a rapier world.
pub(crate) struct HeliWorld {
    world: SimWorld,
    handle: RigidBodyHandle,
    /// The pipeline has stepped since the last restore: its contact caches, broad phase and
    /// solver warm starts now hold this episode's history.
    pipeline_dirty: bool,
    /// World z (NED, down) of the ground's surface.
    ground_z: f32,
    /// The farthest point of any collision shape from the centre of mass, metres.
    reach_m: f32,
}

impl HeliWorld {
    /// A world with `body` (mass properties from the URDF, shapes massless) under `gravity`
    /// (world +z) stepped every `dt` seconds, and a ground whose surface is at world
    /// z = `ground_z`.
    pub(crate) fn new(body: &HelicopterBody, gravity: f32, dt: f32, ground_z: f32) -> Self {
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::new(0.0, 0.0, gravity);
        world.integration_parameters.dt = dt;
        let i = body.inertia_kg_m2.map(|v| v as f32);
        let mass_props = MassProperties::with_inertia_matrix(
            Vector::ZERO,
            body.mass_kg as f32,
            Matrix::from_cols_array(&[
                i[(0, 0)],
                i[(1, 0)],
                i[(2, 0)],
                i[(0, 1)],
                i[(1, 1)],
                i[(2, 1)],
                i[(0, 2)],
                i[(1, 2)],
                i[(2, 2)],
            ]),
        );
        let rigid_body = RigidBodyBuilder::dynamic()
            .additional_mass_properties(mass_props)
            .can_sleep(false)
            .build();
        let handle = world.insert_body(rigid_body);
        let mut reach_m: f32 = 0.0;
        for (shape, pose) in &body.shapes {
            let sphere = shape.compute_local_bounding_sphere();
            let centre = pose.rotation * sphere.center + pose.translation;
            reach_m = reach_m.max(centre.length() + sphere.radius);
            // Mass comes from the URDF's inertials alone, so the shapes carry none.
            let collider = ColliderBuilder::new(shape.clone())
                .position(*pose)
                .density(0.0)
                .build();
            world.insert_collider(collider, Some(handle));
        }
        // The ground: a thick slab whose top face is at ground_z (z is down, so the slab
        // extends to larger z), wide enough for any flight the crash box allows.
        const HALF_THICKNESS_M: f32 = 1.0;
        const HALF_WIDTH_M: f32 = 10_000.0;
        let ground = RigidBodyBuilder::fixed()
            .translation(Vector::new(0.0, 0.0, ground_z + HALF_THICKNESS_M))
            .build();
        let ground = world.insert_body(ground);
        world.insert_collider(
            ColliderBuilder::cuboid(HALF_WIDTH_M, HALF_WIDTH_M, HALF_THICKNESS_M).build(),
            Some(ground),
        );
        // The pipeline would compute the mass properties on its first step; the direct path
        // may never run it, so compute them now.
        let PhysicsWorld {
            bodies, colliders, ..
        } = &mut world;
        bodies[handle].recompute_mass_properties_from_colliders(colliders);
        Self {
            world: SimWorld::seal(world),
            handle,
            pipeline_dirty: false,
            ground_z,
            reach_m,
        }
    }

    /// The helicopter's rigid body.
    pub(crate) fn body(&self) -> &RigidBody {
        &self.world.physics().bodies[self.handle]
    }

    /// The farthest point of any collision shape from the centre of mass, metres.
    pub(crate) fn reach_m(&self) -> f32 {
        self.reach_m
    }

    /// The world z of the centre of mass from which [`near_ground`](Self::near_ground)
    /// holds at rest (its threshold before the substep's travel).
    pub(crate) fn ground_limit_z(&self) -> f32 {
        self.ground_z - self.reach_m - GROUND_MARGIN_M
    }

    /// The pipeline's constraint solver iterations.
    pub(crate) fn solver_iterations(&self) -> usize {
        self.world
            .physics()
            .integration_parameters
            .num_solver_iterations
    }

    /// Puts the body at `pose`, at rest, with every other part of the world as it was when
    /// built, so an episode never depends on what ran in this world before.
    pub(crate) fn reset(&mut self, pose: Pose) {
        if self.pipeline_dirty {
            // Only the pipeline leaves history in the world (contacts, warm starts, the
            // broad phase); the direct path touches the body alone, which is reset below.
            self.world.restore();
            self.pipeline_dirty = false;
        }
        let body = &mut self.world.physics_mut().bodies[self.handle];
        body.set_position(pose, true);
        body.set_vels(RigidBodyVelocity::zero(), true);
        body.reset_forces(true);
        body.reset_torques(true);
    }

    /// Whether the airframe could touch the ground during the coming substep: its lowest
    /// possible point (centre of mass plus reach, whatever the attitude) plus this
    /// substep's travel at twice the current sink rate, plus a margin.
    pub(crate) fn near_ground(&self) -> bool {
        let body = self.body();
        let z = body.translation().z;
        let sink = body.linvel().z.abs();
        let travel = 2.0 * sink * self.world.physics().integration_parameters.dt;
        z + self.reach_m + travel + GROUND_MARGIN_M >= self.ground_z
    }

    /// Advances one substep under world `force` and `torque` (gravity added here): directly
    /// when `allow_direct` and the ground is out of reach, else through the full pipeline.
    pub(crate) fn advance(
        &mut self,
        force: Vector,
        torque: Vector,
        allow_direct: bool,
    ) -> PhysicsPath {
        if allow_direct && !self.near_ground() {
            self.integrate_directly(force, torque);
            PhysicsPath::Direct
        } else {
            let body = &mut self.world.physics_mut().bodies[self.handle];
            // rapier keeps user forces until reset: replace, never accumulate.
            body.reset_forces(false);
            body.reset_torques(false);
            body.add_force(force, false);
            body.add_torque(torque, false);
            if let Err(panicked) = self.world.step() {
                // The helicopter has no diverged outcome for a rapier panic: it stays a panic.
                std::panic::resume_unwind(panicked.0);
            }
            self.pipeline_dirty = true;
            PhysicsPath::Pipeline
        }
    }

    /// One substep through rapier's public integration functions, in the pipeline's order:
    /// forces (with gravity) into velocities, the gyroscopic correction of the angular
    /// velocity, then the pose from the new velocities (semi-implicit Euler).
    fn integrate_directly(&mut self, force: Vector, torque: Vector) {
        let physics = self.world.physics_mut();
        let dt = physics.integration_parameters.dt;
        let gravity = physics.gravity;
        let body = &mut physics.bodies[self.handle];
        let mprops = body.mass_properties();
        let mut forces = RigidBodyForces {
            user_force: force,
            user_torque: torque,
            ..RigidBodyForces::default()
        };
        forces.compute_effective_force_and_torque(gravity, mprops.effective_mass());
        let vels = forces.integrate(dt, body.vels(), mprops);
        body.set_vels(vels, false);
        let vels = RigidBodyVelocity::new(vels.linvel, body.angvel_with_gyroscopic_forces(dt));
        let mut pose = vels.integrate(dt, body.position(), &body.local_center_of_mass());
        // Without renormalising, the quaternion drifts and the gyroscopic term goes wrong.
        pose.rotation = pose.rotation.normalize();
        body.set_vels(vels, false);
        body.set_position(pose, false);
    }
}
