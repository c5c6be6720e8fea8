//! The planar quadruped: a horizontal torso and four two-segment legs on rapier2d, every joint
//! driven by a torque the caller sets.
//!
//! Built from the biped's rows ([`PartSpec`], [`JointSpec`]) as an [`Articulated`] body, the
//! shared world, ground and torque code of [`crate::walker::body`]. Two legs hang from the front of the torso and two from the back;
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

use crate::walker::articulated::Articulated;
use crate::walker::body::{JointSpec, PartPose, PartSpec};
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

/// The quadruped in its own physics world with a flat ground (an [`Articulated`] body of
/// [`PARTS`] and [`JOINTS`], read back in fixed-size arrays).
pub struct Quadruped {
    body: Articulated,
}

impl Quadruped {
    /// A quadruped with torso tilt `tilt` rad and joint angles `angles` (clamped to the
    /// limits), lowered until its lowest corner is 5 mm above the ground, every part moving at
    /// `velocity` m/s; each joint has only its limits and a passive damping of `damping`
    /// N·m·s/rad.
    pub fn new(tilt: f64, angles: &[f64; JOINT_COUNT], velocity: [f64; 2], damping: f64) -> Self {
        let groups = [groups(); 9];
        let body = Articulated::new(
            &PARTS,
            JOINTS.to_vec(),
            &groups,
            tilt,
            angles,
            velocity,
            damping,
        );
        Quadruped { body }
    }

    /// Sets the physics time step, s.
    pub fn set_dt(&mut self, dt: f64) {
        self.body.set_dt(dt);
    }

    /// The physics time step, s.
    pub fn dt(&self) -> f64 {
        self.body.dt()
    }

    /// Sets how many constraint-solver iterations each physics step runs.
    pub fn set_solver_iterations(&mut self, n: usize) {
        self.body.set_solver_iterations(n);
    }

    /// Sets the torque in every joint, N·m (positive turns the child counter-clockwise
    /// relative to its parent), held until the next call; non-finite torques count as zero.
    /// As for the biped, a joint at a limit gets no torque pushing it further in.
    pub fn set_torques(&mut self, torques: &[f64]) {
        self.body.set_torques(torques);
    }

    /// Adds an instantaneous push to the torso: `impulse` (N·s) applied at its centre.
    pub fn push(&mut self, impulse: [f64; 2]) {
        self.body.push(impulse);
    }

    /// Fault injection for tests: gives the torso a non-finite velocity.
    pub fn poison(&mut self) {
        self.body.poison();
    }

    /// Advances the physics by one time step; false if rapier quarantined a body whose state
    /// went non-finite.
    pub fn step(&mut self) -> bool {
        self.body.step()
    }

    /// The pose and size of every part, in [`PARTS`] order.
    pub fn poses(&self) -> Vec<PartPose> {
        self.body.poses()
    }

    /// The torso's centre (x, y) in m, its angle in rad, its velocity (vx, vy) in m/s and its
    /// angular velocity in rad/s.
    pub fn torso_state(&self) -> [f64; 6] {
        self.body.torso_state()
    }

    /// Every joint's angle (child relative to parent, wrapped to (−π, π]), rad, in [`JOINTS`]
    /// order.
    pub fn joint_angles(&self) -> [f64; JOINT_COUNT] {
        std::array::from_fn(|j| self.body.joint_angle(j))
    }

    /// Every joint's angular speed (child minus parent), rad/s.
    pub fn joint_speeds(&self) -> [f64; JOINT_COUNT] {
        std::array::from_fn(|j| self.body.joint_speed(j))
    }

    /// Whether each foot (the shins' lower ends, in [`SHINS`] order) touches the ground.
    pub fn foot_contacts(&self) -> [bool; 4] {
        SHINS.map(|s| self.body.on_ground(s))
    }

    /// The normal contact force between each part and the ground over the last step, N (the
    /// contact impulses summed, divided by the step), in [`PARTS`] order.
    pub fn contact_forces(&self) -> [f64; 9] {
        std::array::from_fn(|i| self.body.ground_force(i))
    }

    /// Whether the torso's state and the joint angles are finite.
    pub fn is_finite(&self) -> bool {
        self.body.is_finite()
    }
}
