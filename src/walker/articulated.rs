//! A planar articulated body of any shape on rapier2d: boxes joined by limited hinges, each
//! hinge driven by a torque the caller sets. Built from the same rows ([`PartSpec`],
//! [`JointSpec`]) and helpers as the biped ([`super::body`]); the quadruped
//! ([`crate::quadruped::body`]) and the getting-up humanoid ([`crate::getup::body`]) are two.

use super::Actuation;
use super::body::{
    JointSpec, PartPose, PartSpec, apply_hinge_torques, chain_poses, insert_box, insert_hinge,
    lift_onto_ground, pose_of, relative_angle, relative_speed, state_of, touching, v2,
    world_with_ground,
};
use rapier2d::prelude::*;

/// Boxes and hinges in their own physics world with a flat ground; part 0 is the torso.
pub struct Articulated {
    world: PhysicsWorld,
    parts: Vec<RigidBodyHandle>,
    colliders: Vec<ColliderHandle>,
    ground: ColliderHandle,
    specs: &'static [PartSpec],
    joints: Vec<JointSpec>,
    torques: Vec<f64>,
    /// The joint angles read before each step, kept so the step allocates nothing.
    angles: Vec<f64>,
}

impl Articulated {
    /// The body of `specs` joined by `joints` (each joint's parent listed before its child),
    /// part `i` in collision groups `groups[i]`, with the torso (part 0) turned by `tilt` rad
    /// and joint angles `angles` (clamped to the limits), lowered until its lowest corner is
    /// 5 mm above the ground, every part moving at `velocity` m/s; each joint has only its
    /// limits and a passive damping of `damping` N·m·s/rad.
    pub fn new(
        specs: &'static [PartSpec],
        joints: Vec<JointSpec>,
        groups: &[InteractionGroups],
        tilt: f64,
        angles: &[f64],
        velocity: [f64; 2],
        damping: f64,
    ) -> Self {
        let q: Vec<f64> = joints
            .iter()
            .zip(angles.iter().chain(std::iter::repeat(&0.0)))
            .map(|(spec, &a)| a.clamp(spec.limits[0], spec.limits[1]))
            .collect();
        let mut poses = chain_poses(specs, &joints, (0.0, 0.0, tilt), &q);
        lift_onto_ground(&mut poses);
        let (mut world, ground) = world_with_ground();
        let (parts, colliders): (Vec<_>, Vec<_>) = poses
            .iter()
            .zip(specs)
            .zip(groups)
            .map(|((pose, spec), &g)| insert_box(&mut world, spec, g, pose))
            .unzip();
        for &h in &parts {
            if let Some(b) = world.bodies.get_mut(h) {
                b.set_linvel(v2(velocity), true);
            }
        }
        let actuation = Actuation::Torque { damping };
        for (spec, &target) in joints.iter().zip(&q) {
            insert_hinge(&mut world, &parts, spec, &actuation, target);
        }
        let torques = vec![0.0; joints.len()];
        let angles = vec![0.0; joints.len()];
        Articulated {
            world,
            parts,
            colliders,
            ground,
            specs,
            joints,
            torques,
            angles,
        }
    }

    /// Sets the physics time step, s.
    pub fn set_dt(&mut self, dt: f64) {
        self.world.integration_parameters.dt = dt as f32;
    }

    /// Sets how many constraint-solver iterations each physics step runs.
    pub fn set_solver_iterations(&mut self, n: usize) {
        self.world.integration_parameters.num_solver_iterations = n.max(1);
    }

    /// The joints as built.
    pub fn joints(&self) -> &[JointSpec] {
        &self.joints
    }

    /// Sets the torque in every joint, N·m (positive turns the child counter-clockwise
    /// relative to its parent), held until the next call; non-finite torques count as zero.
    /// As for the biped, a joint at a limit gets no torque pushing it further in.
    pub fn set_torques(&mut self, torques: &[f64]) {
        for (slot, &t) in self.torques.iter_mut().zip(torques) {
            *slot = if t.is_finite() { t } else { 0.0 };
        }
    }

    /// Adds an instantaneous push to the torso: `impulse` (N·s) applied at its centre.
    pub fn push(&mut self, impulse: [f64; 2]) {
        if let Some(b) = self.world.bodies.get_mut(self.parts[0]) {
            b.apply_impulse(v2(impulse), true);
        }
    }

    /// Fault injection for tests: gives the torso a non-finite velocity.
    pub fn poison(&mut self) {
        if let Some(b) = self.world.bodies.get_mut(self.parts[0]) {
            b.set_linvel(Vector::new(f32::NAN, 0.0), true);
        }
    }

    /// Advances the physics by one time step; false if rapier quarantined a body whose state
    /// went non-finite.
    pub fn step(&mut self) -> bool {
        for j in 0..self.joints.len() {
            self.angles[j] = self.joint_angle(j);
        }
        apply_hinge_torques(
            &mut self.world,
            &self.parts,
            &self.joints,
            &self.torques,
            &self.angles,
        );
        self.world.step();
        self.world.quarantine().is_empty()
    }

    /// The pose and size of every part, in the order of its specs.
    pub fn poses(&self) -> Vec<PartPose> {
        self.parts
            .iter()
            .zip(self.specs)
            .map(|(&h, spec)| pose_of(&self.world.bodies[h], spec))
            .collect()
    }

    /// The torso's centre (x, y) in m, its angle in rad, its velocity (vx, vy) in m/s and its
    /// angular velocity in rad/s.
    pub fn torso_state(&self) -> [f64; 6] {
        state_of(&self.world.bodies[self.parts[0]])
    }

    /// Joint `j`'s angle (child relative to parent, wrapped to (−π, π]), rad.
    pub fn joint_angle(&self, j: usize) -> f64 {
        let s = &self.joints[j];
        relative_angle(&self.world, self.parts[s.parent], self.parts[s.child])
    }

    /// Joint `j`'s angular speed (child minus parent), rad/s.
    pub fn joint_speed(&self, j: usize) -> f64 {
        let s = &self.joints[j];
        relative_speed(&self.world, self.parts[s.parent], self.parts[s.child])
    }

    /// Every joint's angle (child relative to parent, wrapped to (−π, π]), rad.
    pub fn joint_angles(&self) -> Vec<f64> {
        (0..self.joints.len())
            .map(|j| self.joint_angle(j))
            .collect()
    }

    /// Every joint's angular speed (child minus parent), rad/s.
    pub fn joint_speeds(&self) -> Vec<f64> {
        (0..self.joints.len())
            .map(|j| self.joint_speed(j))
            .collect()
    }

    /// Whether part `i` touches the ground.
    pub fn on_ground(&self, i: usize) -> bool {
        touching(&self.world, self.colliders[i], self.ground)
    }

    /// The physics time step, s.
    pub fn dt(&self) -> f64 {
        self.world.integration_parameters.dt as f64
    }

    /// The normal contact force between part `i` and the ground over the last step, N (the
    /// contact impulses summed, divided by the step).
    pub fn ground_force(&self, i: usize) -> f64 {
        self.world
            .contact_pair(self.colliders[i], self.ground)
            .map_or(0.0, |p| p.total_impulse_magnitude() as f64 / self.dt())
    }

    /// Whether the torso's state and the joint angles are finite.
    pub fn is_finite(&self) -> bool {
        self.torso_state().iter().all(|v| v.is_finite())
            && self.joint_angles().iter().all(|v| v.is_finite())
    }
}
