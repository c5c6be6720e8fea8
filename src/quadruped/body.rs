//! The planar quadruped: a horizontal torso and four two-segment legs on rapier2d, every joint
//! driven by a torque the caller sets.
//!
//! Built from the biped's rows and helpers ([`PartSpec`], [`JointSpec`],
//! [`crate::walker::body::insert_hinge`] and the shared world, ground and torque code of
//! [`crate::walker::body`]). Two legs hang from the front of the torso and two from the back;
//! in the plane the left and right leg of each pair overlap, as the biped's legs do, and
//! collide with nothing but the ground (nor does the torso meet the legs). The figure is a
//! large dog: 0.9 m long, 34 kg, the torso's centre 0.6 m above the ground when standing.
//!
//! | part            | size w × h (m) | mass (kg) | note                                  |
//! |-----------------|----------------|-----------|---------------------------------------|
//! | torso           | 0.90 × 0.20    | 18.0      | horizontal; hips on its underside     |
//! | thigh (×4)      | 0.08 × 0.26    | 2.5       | hip to knee                           |
//! | shin (×4)       | 0.06 × 0.26    | 1.5       | knee to the ground (its end is the foot) |
//!
//! Leg length (hip to sole) 0.52 m, hips 0.38 m in front of and behind the torso's centre,
//! total mass 34 kg. The legs are heavy for a dog (16 of the 34 kg): with a 22 kg torso on
//! 1 kg shins, rapier's joint stops (12 solver iterations) gave way by up to 0.62 rad when the
//! torso came down on a leg under random torques; with these masses the worst is 0.23 rad.
//!
//! | joint       | parent → child | limits (rad)   | peak torque (N·m) |
//! |-------------|----------------|----------------|-------------------|
//! | front hip   | torso → thigh  | −0.80 … 0.80   | 60                |
//! | front knee  | thigh → shin   | −0.10 … 1.50   | 50                |
//! | hind hip    | torso → thigh  | −0.80 … 0.80   | 60                |
//! | hind knee   | thigh → shin   | −1.50 … 0.10   | 50                |
//!
//! Angles are the child's rotation relative to the parent, counter-clockwise positive, with the
//! body facing +x (as in the biped): a positive hip angle swings the thigh forward. The front
//! knees bend with the shin swinging forward (the joint points backward, like a dog's elbow),
//! the hind knees with the shin swinging back (the joint points forward, like a dog's stifle).
//! With hips free to ±1.0 rad and knees to 2.0 rad, the first policies to walk folded the front
//! thighs back onto their stops and dragged the front shins along the ground; with these
//! ranges seed 1 steps with all four legs under a level torso.
//! Rapier works in `f32`; this module converts to `f64` at its surface.

use crate::walker::Actuation;
use crate::walker::body::{
    JointSpec, PartPose, PartSpec, apply_hinge_torques, chain_poses, insert_box, insert_hinge,
    lift_onto_ground, relative_angle, relative_speed, touching, v2, world_with_ground,
};
use rapier2d::prelude::*;

/// Index of the torso in [`PARTS`].
pub const TORSO: usize = 0;
/// Indices of the four shins in [`PARTS`] (front left, front right, hind left, hind right):
/// their lower ends are the feet.
pub const SHINS: [usize; 4] = [2, 4, 6, 8];
/// Number of joints (and of actions).
pub const JOINT_COUNT: usize = 8;

const TORSO_SPEC: PartSpec = PartSpec {
    name: "torso",
    width: 0.90,
    height: 0.20,
    mass: 18.0,
};
const THIGH: PartSpec = PartSpec {
    name: "thigh",
    width: 0.08,
    height: 0.26,
    mass: 2.5,
};
const SHIN: PartSpec = PartSpec {
    name: "shin",
    width: 0.06,
    height: 0.26,
    mass: 1.5,
};

/// The parts: torso, then the front left, front right, hind left and hind right legs (thigh,
/// shin each).
pub const PARTS: [PartSpec; 9] = [
    TORSO_SPEC, THIGH, SHIN, THIGH, SHIN, THIGH, SHIN, THIGH, SHIN,
];

/// Where the hips sit on the torso, measured forward from its centre, m.
pub const HIP_X: f64 = 0.38;

/// A leg's two joints: hip at `hip_x` on the torso's underside, knee bending within `knee`.
const fn leg(first: usize, hip_x: f64, knee: [f64; 2]) -> [JointSpec; 2] {
    [
        JointSpec {
            name: "hip",
            parent: TORSO,
            child: first,
            anchor_parent: [hip_x, -TORSO_SPEC.height / 2.0],
            anchor_child: [0.0, THIGH.height / 2.0],
            limits: [-0.8, 0.8],
            max_torque: 60.0,
        },
        JointSpec {
            name: "knee",
            parent: first,
            child: first + 1,
            anchor_parent: [0.0, -THIGH.height / 2.0],
            anchor_child: [0.0, SHIN.height / 2.0],
            limits: knee,
            max_torque: 50.0,
        },
    ]
}

const FRONT_KNEE: [f64; 2] = [-0.1, 1.5];
const HIND_KNEE: [f64; 2] = [-1.5, 0.1];
const FL: [JointSpec; 2] = leg(1, HIP_X, FRONT_KNEE);
const FR: [JointSpec; 2] = leg(3, HIP_X, FRONT_KNEE);
const HL: [JointSpec; 2] = leg(5, -HIP_X, HIND_KNEE);
const HR: [JointSpec; 2] = leg(7, -HIP_X, HIND_KNEE);

/// The joints: hip and knee of the front left, front right, hind left and hind right legs
/// (the action order).
pub const JOINTS: [JointSpec; JOINT_COUNT] =
    [FL[0], FL[1], FR[0], FR[1], HL[0], HL[1], HR[0], HR[1]];

/// The standing pose the episodes start from (before their noise), rad: front thighs 0.3 rad
/// back with the shins 0.6 rad forward of them, hind legs the mirror image, so each foot is
/// under its hip and the torso's centre 0.6 m up.
pub const STANDING: [f64; JOINT_COUNT] = [-0.3, 0.6, -0.3, 0.6, 0.3, -0.6, 0.3, -0.6];

/// Total mass of the quadruped, kg.
pub fn total_mass() -> f64 {
    PARTS.iter().map(|p| p.mass).sum()
}

/// Every part of the quadruped meets the ground and nothing else: one membership group that
/// its own filter leaves out (the ground is in every group and filters none).
fn groups() -> InteractionGroups {
    InteractionGroups::new(Group::GROUP_2, Group::GROUP_4, InteractionTestMode::And)
}

/// The quadruped in its own physics world with a flat ground.
pub struct Quadruped {
    world: PhysicsWorld,
    parts: Vec<RigidBodyHandle>,
    colliders: Vec<ColliderHandle>,
    ground: ColliderHandle,
    torques: [f64; JOINT_COUNT],
}

impl Quadruped {
    /// A quadruped with torso tilt `tilt` rad and joint angles `angles` (clamped to the
    /// limits), lowered until its lowest corner is 5 mm above the ground, every part moving at
    /// `velocity` m/s; each joint has only its limits and a passive damping of `damping`
    /// N·m·s/rad.
    pub fn new(tilt: f64, angles: &[f64; JOINT_COUNT], velocity: [f64; 2], damping: f64) -> Self {
        let mut q = *angles;
        for (qi, spec) in q.iter_mut().zip(&JOINTS) {
            *qi = qi.clamp(spec.limits[0], spec.limits[1]);
        }
        let mut poses = chain_poses(&PARTS, &JOINTS, (0.0, 0.0, tilt), &q);
        lift_onto_ground(&mut poses);
        let (mut world, ground) = world_with_ground();
        let (parts, colliders): (Vec<_>, Vec<_>) = poses
            .iter()
            .zip(&PARTS)
            .map(|(pose, spec)| insert_box(&mut world, spec, groups(), pose))
            .unzip();
        for &h in &parts {
            if let Some(b) = world.bodies.get_mut(h) {
                b.set_linvel(v2(velocity), true);
            }
        }
        let actuation = Actuation::Torque { damping };
        for (spec, &target) in JOINTS.iter().zip(&q) {
            insert_hinge(&mut world, &parts, spec, &actuation, target);
        }
        Quadruped {
            world,
            parts,
            colliders,
            ground,
            torques: [0.0; JOINT_COUNT],
        }
    }

    /// Sets the physics time step, s.
    pub fn set_dt(&mut self, dt: f64) {
        self.world.integration_parameters.dt = dt as f32;
    }

    /// The physics time step, s.
    pub fn dt(&self) -> f64 {
        self.world.integration_parameters.dt as f64
    }

    /// Sets how many constraint-solver iterations each physics step runs.
    pub fn set_solver_iterations(&mut self, n: usize) {
        self.world.integration_parameters.num_solver_iterations = n.max(1);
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
        if let Some(b) = self.world.bodies.get_mut(self.parts[TORSO]) {
            b.apply_impulse(v2(impulse), true);
        }
    }

    /// Fault injection for tests: gives the torso a non-finite velocity.
    pub fn poison(&mut self) {
        if let Some(b) = self.world.bodies.get_mut(self.parts[TORSO]) {
            b.set_linvel(Vector::new(f32::NAN, 0.0), true);
        }
    }

    /// Advances the physics by one time step; false if rapier quarantined a body whose state
    /// went non-finite.
    pub fn step(&mut self) -> bool {
        let q = self.joint_angles();
        apply_hinge_torques(&mut self.world, &self.parts, &JOINTS, &self.torques, &q);
        self.world.step();
        self.world.quarantine().is_empty()
    }

    /// The pose and size of every part, in [`PARTS`] order.
    pub fn poses(&self) -> Vec<PartPose> {
        self.parts
            .iter()
            .zip(&PARTS)
            .map(|(&h, spec)| {
                let b = &self.world.bodies[h];
                let t = b.translation();
                PartPose {
                    x: t.x as f64,
                    y: t.y as f64,
                    angle: b.rotation().angle() as f64,
                    width: spec.width,
                    height: spec.height,
                }
            })
            .collect()
    }

    /// The torso's centre (x, y) in m, its angle in rad, its velocity (vx, vy) in m/s and its
    /// angular velocity in rad/s.
    pub fn torso_state(&self) -> [f64; 6] {
        let b = &self.world.bodies[self.parts[TORSO]];
        let (t, v) = (b.translation(), b.linvel());
        [
            t.x as f64,
            t.y as f64,
            b.rotation().angle() as f64,
            v.x as f64,
            v.y as f64,
            b.angvel() as f64,
        ]
    }

    /// Every joint's angle (child relative to parent, wrapped to (−π, π]), rad, in [`JOINTS`]
    /// order.
    pub fn joint_angles(&self) -> [f64; JOINT_COUNT] {
        JOINTS.map(|j| relative_angle(&self.world, self.parts[j.parent], self.parts[j.child]))
    }

    /// Every joint's angular speed (child minus parent), rad/s.
    pub fn joint_speeds(&self) -> [f64; JOINT_COUNT] {
        JOINTS.map(|j| relative_speed(&self.world, self.parts[j.parent], self.parts[j.child]))
    }

    /// Whether each foot (the shins' lower ends, in [`SHINS`] order) touches the ground.
    pub fn foot_contacts(&self) -> [bool; 4] {
        SHINS.map(|s| touching(&self.world, self.colliders[s], self.ground))
    }

    /// The normal contact force between each part and the ground over the last step, N (the
    /// contact impulses summed, divided by the step), in [`PARTS`] order.
    pub fn contact_forces(&self) -> [f64; 9] {
        let dt = self.dt();
        std::array::from_fn(|i| {
            self.world
                .contact_pair(self.colliders[i], self.ground)
                .map_or(0.0, |p| p.total_impulse_magnitude() as f64 / dt)
        })
    }

    /// Whether the torso's state and the joint angles are finite.
    pub fn is_finite(&self) -> bool {
        self.torso_state().iter().all(|v| v.is_finite())
            && self.joint_angles().iter().all(|v| v.is_finite())
    }
}
