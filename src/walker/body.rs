//! The planar ragdoll: a torso and two three-segment legs on rapier2d, its joints driven either
//! by PD motors or by torques the caller applies.
//!
//! Built the way rapier's ragdoll example builds one: a table of parts, a table of joints, and
//! two small helpers ([`insert_part`], [`insert_hinge`]) that turn a row into a rigid body or a
//! revolute joint. The figure is about 1.74 m tall and 70 kg; the torso lumps trunk, head and
//! arms together (about 67 % of body mass in people).
//!
//! | part        | size w × h (m) | mass (kg) | note                               |
//! |-------------|----------------|-----------|------------------------------------|
//! | torso       | 0.30 × 0.80    | 46.0      | trunk + head + arms; hips at bottom |
//! | thigh (×2)  | 0.14 × 0.45    | 7.0       | hip to knee                        |
//! | shin (×2)   | 0.10 × 0.43    | 3.5       | knee to ankle                      |
//! | foot (×2)   | 0.26 × 0.06    | 1.5       | ankle 0.07 m in front of the heel  |
//!
//! Leg length (hip to sole) 0.94 m, standing height 1.74 m, total mass 70 kg.
//!
//! | joint  | parent → child | limits (rad)   | peak torque (N·m) |
//! |--------|----------------|----------------|-------------------|
//! | hip    | torso → thigh  | −0.50 … 1.60   | 225               |
//! | knee   | thigh → shin   | −2.30 … 0.00   | 225               |
//! | ankle  | shin → foot    | −0.80 … 0.50   | 120               |
//!
//! Angles are the child's rotation relative to the parent, counter-clockwise positive, with the
//! walker facing +x: a positive hip angle swings the thigh forward, a negative knee angle bends
//! the knee, a negative ankle angle points the toes down. Rapier works in `f32`; this module
//! converts to `f64` at its surface.

use rapier2d::prelude::*;

/// One rigid part: a box of `width × height` metres with `mass` kilograms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PartSpec {
    /// Name, for rendering and messages.
    pub name: &'static str,
    /// Width along the part's local x axis, m.
    pub width: f64,
    /// Height along the part's local y axis (the limb's long axis), m.
    pub height: f64,
    /// Mass, kg.
    pub mass: f64,
}

/// One revolute joint between two parts, with its limits and motor strength.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointSpec {
    /// Name, for messages.
    pub name: &'static str,
    /// Index of the parent part in [`PARTS`].
    pub parent: usize,
    /// Index of the child part in [`PARTS`].
    pub child: usize,
    /// The hinge point in the parent's local frame, m.
    pub anchor_parent: [f64; 2],
    /// The hinge point in the child's local frame, m.
    pub anchor_child: [f64; 2],
    /// Lowest and highest child-relative-to-parent angle, rad.
    pub limits: [f64; 2],
    /// The motor's peak torque, N·m.
    pub max_torque: f64,
}

/// Index of the torso in [`PARTS`].
pub const TORSO: usize = 0;
/// Indices of the left and right feet in [`PARTS`].
pub const FEET: [usize; 2] = [3, 6];

const TORSO_SPEC: PartSpec = PartSpec {
    name: "torso",
    width: 0.30,
    height: 0.80,
    mass: 46.0,
};
const THIGH: PartSpec = PartSpec {
    name: "thigh",
    width: 0.14,
    height: 0.45,
    mass: 7.0,
};
const SHIN: PartSpec = PartSpec {
    name: "shin",
    width: 0.10,
    height: 0.43,
    mass: 3.5,
};
const FOOT: PartSpec = PartSpec {
    name: "foot",
    width: 0.26,
    height: 0.06,
    mass: 1.5,
};

/// The parts: torso, then the left leg (thigh, shin, foot), then the right leg.
pub const PARTS: [PartSpec; 7] = [TORSO_SPEC, THIGH, SHIN, FOOT, THIGH, SHIN, FOOT];

/// Where the ankle sits on the foot, measured from the foot's centre: 0.07 m from the heel.
const ANKLE_ON_FOOT: [f64; 2] = [-(FOOT.width / 2.0 - 0.07), FOOT.height / 2.0];

const fn leg(first: usize) -> [JointSpec; 3] {
    let (thigh, shin, foot) = (first, first + 1, first + 2);
    [
        JointSpec {
            name: "hip",
            parent: TORSO,
            child: thigh,
            anchor_parent: [0.0, -TORSO_SPEC.height / 2.0],
            anchor_child: [0.0, THIGH.height / 2.0],
            limits: [-0.5, 1.6],
            max_torque: 225.0,
        },
        JointSpec {
            name: "knee",
            parent: thigh,
            child: shin,
            anchor_parent: [0.0, -THIGH.height / 2.0],
            anchor_child: [0.0, SHIN.height / 2.0],
            limits: [-2.3, 0.0],
            max_torque: 225.0,
        },
        JointSpec {
            name: "ankle",
            parent: shin,
            child: foot,
            anchor_parent: [0.0, -SHIN.height / 2.0],
            anchor_child: ANKLE_ON_FOOT,
            limits: [-0.8, 0.5],
            max_torque: 120.0,
        },
    ]
}

const LEFT: [JointSpec; 3] = leg(1);
const RIGHT: [JointSpec; 3] = leg(4);

/// The joints: left hip, knee, ankle, then right hip, knee, ankle (the action order).
pub const JOINTS: [JointSpec; 6] = [LEFT[0], LEFT[1], LEFT[2], RIGHT[0], RIGHT[1], RIGHT[2]];

/// Total mass of the figure, kg.
pub fn total_mass() -> f64 {
    PARTS.iter().map(|p| p.mass).sum()
}

/// How the joint motors track their targets (a force-based PD motor: torque = k·error − d·speed).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MotorGains {
    /// Stiffness, N·m/rad.
    pub stiffness: f64,
    /// Damping, N·m·s/rad.
    pub damping: f64,
    /// Multiplies every joint's peak torque (1 = the table in the module docs).
    pub torque_scale: f64,
}

impl Default for MotorGains {
    fn default() -> Self {
        MotorGains {
            stiffness: 1500.0,
            damping: 60.0,
            torque_scale: 1.0,
        }
    }
}

/// How the joints are driven.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Actuation {
    /// PD motors tracking target angles ([`Ragdoll::set_targets`]).
    Servo(MotorGains),
    /// Torques set by [`Ragdoll::set_torques`]; the joints only have their limits and a
    /// passive damping, N·m·s/rad.
    Torque {
        /// Passive joint damping, N·m·s/rad.
        damping: f64,
    },
}

/// A part's pose and size, for drawing and for tests.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PartPose {
    /// Centre x, m.
    pub x: f64,
    /// Centre y (height above the ground), m.
    pub y: f64,
    /// Rotation, rad, counter-clockwise.
    pub angle: f64,
    /// Width along the local x axis, m.
    pub width: f64,
    /// Height along the local y axis, m.
    pub height: f64,
}

impl PartPose {
    /// The four corners of the part's box, counter-clockwise, in world metres.
    pub fn corners(&self) -> [(f64, f64); 4] {
        let (s, c) = (libm::sin(self.angle), libm::cos(self.angle));
        let (hw, hh) = (self.width / 2.0, self.height / 2.0);
        [(-hw, -hh), (hw, -hh), (hw, hh), (-hw, hh)]
            .map(|(u, v)| (self.x + c * u - s * v, self.y + s * u + c * v))
    }
}

/// The ragdoll in its own physics world with a flat ground.
pub struct Ragdoll {
    world: PhysicsWorld,
    parts: Vec<RigidBodyHandle>,
    colliders: Vec<ColliderHandle>,
    joints: Vec<ImpulseJointHandle>,
    ground: ColliderHandle,
    actuation: Actuation,
    torques: [f64; 6],
    /// The joints as built: [`JOINTS`], or a variant with other ranges of motion.
    specs: [JointSpec; 6],
}

/// Collision groups: the torso meets both legs and the ground; a leg meets the torso and the
/// ground but never the other leg (in a plane the legs overlap visually all the time).
fn groups_for(part: usize) -> InteractionGroups {
    let ground_and_torso = Group::GROUP_1 | Group::GROUP_4;
    match part {
        TORSO => InteractionGroups::new(
            Group::GROUP_1,
            Group::GROUP_2 | Group::GROUP_3 | Group::GROUP_4,
            InteractionTestMode::And,
        ),
        1..=3 => InteractionGroups::new(Group::GROUP_2, ground_and_torso, InteractionTestMode::And),
        _ => InteractionGroups::new(Group::GROUP_3, ground_and_torso, InteractionTestMode::And),
    }
}

pub(crate) fn v2(p: [f64; 2]) -> Vector {
    Vector::new(p[0] as f32, p[1] as f32)
}

/// Inserts one part as a dynamic body with a box collider of the part's size and mass.
pub fn insert_part(
    world: &mut PhysicsWorld,
    index: usize,
    pose: &PartPose,
) -> (RigidBodyHandle, ColliderHandle) {
    insert_box(world, &PARTS[index], groups_for(index), pose)
}

/// Inserts `spec` as a dynamic body at `pose` with a box collider of its size and mass,
/// friction 1 and collision `groups` (shared by every body built from [`PartSpec`] rows).
pub(crate) fn insert_box(
    world: &mut PhysicsWorld,
    spec: &PartSpec,
    groups: InteractionGroups,
    pose: &PartPose,
) -> (RigidBodyHandle, ColliderHandle) {
    let body = RigidBodyBuilder::dynamic()
        .translation(Vector::new(pose.x as f32, pose.y as f32))
        .rotation(pose.angle as f32)
        .can_sleep(false);
    let collider = ColliderBuilder::cuboid((spec.width / 2.0) as f32, (spec.height / 2.0) as f32)
        .mass(spec.mass as f32)
        .friction(1.0)
        .collision_groups(groups);
    world.insert(body, collider)
}

/// Inserts one joint of [`JOINTS`] as a limited revolute joint: with a servo holding `target`
/// rad, or for torque control with only a passive damper (a velocity motor aiming at rest).
pub fn insert_hinge(
    world: &mut PhysicsWorld,
    parts: &[RigidBodyHandle],
    spec: &JointSpec,
    actuation: &Actuation,
    target: f64,
) -> ImpulseJointHandle {
    let joint = RevoluteJointBuilder::new()
        .local_anchor1(v2(spec.anchor_parent))
        .local_anchor2(v2(spec.anchor_child))
        .limits([spec.limits[0] as f32, spec.limits[1] as f32])
        .contacts_enabled(false)
        .motor_model(MotorModel::ForceBased);
    let joint = match actuation {
        Actuation::Servo(gains) => joint
            .motor_position(target as f32, gains.stiffness as f32, gains.damping as f32)
            .motor_max_force((spec.max_torque * gains.torque_scale) as f32),
        Actuation::Torque { damping } if *damping > 0.0 => joint
            .motor_velocity(0.0, *damping as f32)
            .motor_max_force(spec.max_torque as f32),
        Actuation::Torque { .. } => joint,
    };
    world.insert_impulse_joint(parts[spec.parent], parts[spec.child], joint)
}

/// The poses of all parts for a torso pose and joint angles (forward kinematics through the
/// joint anchors), before lifting onto the ground.
fn forward_kinematics(
    specs: &[JointSpec; 6],
    torso: (f64, f64, f64),
    angles: &[f64; 6],
) -> Vec<PartPose> {
    chain_poses(&PARTS, specs, torso, angles)
}

/// The poses of `parts` for the pose of part 0 (x, y in m, angle in rad) and the angles of
/// `joints` (rad), each joint's parent listed before its child: forward kinematics through the
/// joint anchors.
pub(crate) fn chain_poses(
    parts: &[PartSpec],
    joints: &[JointSpec],
    torso: (f64, f64, f64),
    angles: &[f64],
) -> Vec<PartPose> {
    let mut poses = vec![
        PartPose {
            x: torso.0,
            y: torso.1,
            angle: torso.2,
            width: 0.0,
            height: 0.0,
        };
        parts.len()
    ];
    for (spec, q) in joints.iter().zip(angles) {
        let p = poses[spec.parent];
        let angle = p.angle + q;
        let rot = |a: f64, v: [f64; 2]| {
            let (s, c) = (libm::sin(a), libm::cos(a));
            (c * v[0] - s * v[1], s * v[0] + c * v[1])
        };
        let (ax, ay) = rot(p.angle, spec.anchor_parent);
        let (bx, by) = rot(angle, spec.anchor_child);
        poses[spec.child] = PartPose {
            x: p.x + ax - bx,
            y: p.y + ay - by,
            angle,
            width: 0.0,
            height: 0.0,
        };
    }
    for (pose, spec) in poses.iter_mut().zip(parts) {
        pose.width = spec.width;
        pose.height = spec.height;
    }
    poses
}

/// Moves `poses` up or down together until their lowest corner is 5 mm above the ground.
pub(crate) fn lift_onto_ground(poses: &mut [PartPose]) {
    let lowest = poses
        .iter()
        .flat_map(|p| p.corners())
        .map(|c| c.1)
        .fold(f64::INFINITY, f64::min);
    for p in poses {
        p.y += 0.005 - lowest;
    }
}

/// A physics world with the box-only contacts of [`super::contacts`] and a flat ground (its
/// top at y = 0, friction 1, colliding with every group), and the ground's handle.
pub(crate) fn world_with_ground() -> (PhysicsWorld, ColliderHandle) {
    let mut world = super::contacts::box_world();
    let ground = world.insert_collider(
        ColliderBuilder::cuboid(10_000.0, 1.0)
            .translation(Vector::new(0.0, -1.0))
            .friction(1.0),
        None,
    );
    (world, ground)
}

/// Sets each body's torque for one physics step from the joints' torques (N·m, child
/// relative to parent, applied equal and opposite), with `angles` the joints' current angles
/// (rad): a joint at a limit gets no torque pushing it further in (see
/// [`Ragdoll::set_torques`]).
pub(crate) fn apply_hinge_torques(
    world: &mut PhysicsWorld,
    parts: &[RigidBodyHandle],
    joints: &[JointSpec],
    torques: &[f64],
    angles: &[f64],
) {
    let mut per_part = vec![0.0f64; parts.len()];
    for ((spec, &t), &qj) in joints.iter().zip(torques).zip(angles) {
        let into_stop = (qj <= spec.limits[0] && t < 0.0) || (qj >= spec.limits[1] && t > 0.0);
        let t = if into_stop { 0.0 } else { t };
        per_part[spec.child] += t;
        per_part[spec.parent] -= t;
    }
    for (&h, &t) in parts.iter().zip(&per_part) {
        if let Some(b) = world.bodies.get_mut(h) {
            b.reset_torques(false);
            b.add_torque(t as f32, true);
        }
    }
}

/// The pose of rigid body `b`, a box of `spec`'s size.
pub(crate) fn pose_of(b: &RigidBody, spec: &PartSpec) -> PartPose {
    let t = b.translation();
    PartPose {
        x: t.x as f64,
        y: t.y as f64,
        angle: b.rotation().angle() as f64,
        width: spec.width,
        height: spec.height,
    }
}

/// Rigid body `b`'s centre (x, y) in m, its angle in rad, its velocity (vx, vy) in m/s and its
/// angular velocity in rad/s.
pub(crate) fn state_of(b: &RigidBody) -> [f64; 6] {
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

/// The angle of body `child` relative to body `parent`, wrapped to (−π, π], rad.
pub(crate) fn relative_angle(
    world: &PhysicsWorld,
    parent: RigidBodyHandle,
    child: RigidBodyHandle,
) -> f64 {
    let (p, c) = (&world.bodies[parent], &world.bodies[child]);
    (p.rotation().inverse() * *c.rotation()).angle() as f64
}

/// The angular speed of body `child` minus that of body `parent`, rad/s.
pub(crate) fn relative_speed(
    world: &PhysicsWorld,
    parent: RigidBodyHandle,
    child: RigidBodyHandle,
) -> f64 {
    (world.bodies[child].angvel() - world.bodies[parent].angvel()) as f64
}

/// Whether collider `a` touches collider `b` (an active contact in the last step).
pub(crate) fn touching(world: &PhysicsWorld, a: ColliderHandle, b: ColliderHandle) -> bool {
    world
        .contact_pair(a, b)
        .is_some_and(|p| p.has_any_active_contact())
}

impl Ragdoll {
    /// A ragdoll with torso tilt `tilt` rad and joint angles `angles` (clamped to the limits),
    /// lowered until its lowest corner is 5 mm above the ground, moving at `velocity` m/s.
    pub fn new(tilt: f64, angles: &[f64; 6], velocity: [f64; 2], actuation: Actuation) -> Self {
        Ragdoll::with_joints(JOINTS, tilt, angles, velocity, actuation)
    }

    /// [`Ragdoll::new`] with joints `specs` in place of [`JOINTS`] (the same hinges with other
    /// limits or strengths, as the getting-up course's wider hips).
    pub fn with_joints(
        specs: [JointSpec; 6],
        tilt: f64,
        angles: &[f64; 6],
        velocity: [f64; 2],
        actuation: Actuation,
    ) -> Self {
        let mut q = *angles;
        for (qi, spec) in q.iter_mut().zip(&specs) {
            *qi = qi.clamp(spec.limits[0], spec.limits[1]);
        }
        let mut poses = forward_kinematics(&specs, (0.0, 0.0, tilt), &q);
        lift_onto_ground(&mut poses);

        let (mut world, ground) = world_with_ground();
        let (parts, colliders): (Vec<_>, Vec<_>) = poses
            .iter()
            .enumerate()
            .map(|(i, pose)| insert_part(&mut world, i, pose))
            .unzip();
        for &h in &parts {
            if let Some(b) = world.bodies.get_mut(h) {
                b.set_linvel(v2(velocity), true);
            }
        }
        let joints = specs
            .iter()
            .zip(&q)
            .map(|(spec, &target)| insert_hinge(&mut world, &parts, spec, &actuation, target))
            .collect();
        Ragdoll {
            world,
            parts,
            colliders,
            joints,
            ground,
            actuation,
            torques: [0.0; 6],
            specs,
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

    /// Points every motor at a target angle, rad (clamped to that joint's limits).
    /// Does nothing under torque control.
    pub fn set_targets(&mut self, targets: &[f64]) {
        let Actuation::Servo(gains) = self.actuation else {
            return;
        };
        for ((&h, spec), &t) in self.joints.iter().zip(&self.specs).zip(targets) {
            let t = t.clamp(spec.limits[0], spec.limits[1]);
            if let Some(j) = self.world.impulse_joints.get_mut(h, true) {
                j.data.set_motor_position(
                    JointAxis::AngX,
                    t as f32,
                    gains.stiffness as f32,
                    gains.damping as f32,
                );
            }
        }
    }

    /// Sets the torque in every joint, N·m (positive turns the child counter-clockwise
    /// relative to its parent), applied equal and opposite to the two parts and held until the
    /// next call. Non-finite torques count as zero. Like an actuator with end stops, a joint at
    /// a limit gets no torque pushing it further in (checked before every physics step):
    /// otherwise full torque slams the light feet through their stops.
    pub fn set_torques(&mut self, torques: &[f64]) {
        for (slot, &t) in self.torques.iter_mut().zip(torques) {
            *slot = if t.is_finite() { t } else { 0.0 };
        }
    }

    fn apply_torques(&mut self) {
        let q = self.joint_angles();
        apply_hinge_torques(&mut self.world, &self.parts, &self.specs, &self.torques, &q);
    }

    /// Adds an instantaneous push to the torso: `impulse` (N·s) applied at its centre.
    pub fn push(&mut self, impulse: [f64; 2]) {
        if let Some(b) = self.world.bodies.get_mut(self.parts[TORSO]) {
            b.apply_impulse(v2(impulse), true);
        }
    }

    /// Fault injection for tests: gives the torso a non-finite velocity, as a blown-up
    /// simulation would.
    pub fn poison(&mut self) {
        if let Some(b) = self.world.bodies.get_mut(self.parts[TORSO]) {
            b.set_linvel(Vector::new(f32::NAN, 0.0), true);
        }
    }

    /// Advances the physics by one time step; false if rapier had to quarantine a body whose
    /// state went non-finite (its report is cleared by the next step, so check every step).
    pub fn step(&mut self) -> bool {
        if let Actuation::Torque { .. } = self.actuation {
            self.apply_torques();
        }
        self.world.step();
        self.world.quarantine().is_empty()
    }

    fn body(&self, part: usize) -> &RigidBody {
        &self.world.bodies[self.parts[part]]
    }

    /// The pose and size of every part, in [`PARTS`] order.
    pub fn poses(&self) -> Vec<PartPose> {
        (0..PARTS.len())
            .map(|i| pose_of(self.body(i), &PARTS[i]))
            .collect()
    }

    /// The torso's centre (x, y) in m, its angle in rad, its velocity (vx, vy) in m/s and its
    /// angular velocity in rad/s.
    pub fn torso_state(&self) -> [f64; 6] {
        state_of(self.body(TORSO))
    }

    /// Every joint's angle (child relative to parent, wrapped to (−π, π]), rad.
    pub fn joint_angles(&self) -> [f64; 6] {
        std::array::from_fn(|i| {
            let j = &self.specs[i];
            relative_angle(&self.world, self.parts[j.parent], self.parts[j.child])
        })
    }

    /// Every joint's angular speed (child minus parent), rad/s.
    pub fn joint_speeds(&self) -> [f64; 6] {
        std::array::from_fn(|i| {
            let j = &self.specs[i];
            relative_speed(&self.world, self.parts[j.parent], self.parts[j.child])
        })
    }

    /// The x of each foot's centre (left, right), m: which foot is in front.
    pub fn feet_x(&self) -> [f64; 2] {
        FEET.map(|f| self.body(f).translation().x as f64)
    }

    /// Whether each foot (left, right) touches the ground.
    pub fn foot_contacts(&self) -> [bool; 2] {
        FEET.map(|f| touching(&self.world, self.colliders[f], self.ground))
    }

    /// Whether the torso's state and the joint angles are finite.
    pub fn is_finite(&self) -> bool {
        self.torso_state().iter().all(|v| v.is_finite())
            && self.joint_angles().iter().all(|v| v.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rapier2d::parry::query::DefaultQueryDispatcher;

    fn state_bits(r: &Ragdoll) -> Vec<u64> {
        r.poses()
            .iter()
            .flat_map(|p| [p.x, p.y, p.angle])
            .chain(r.torso_state())
            .map(f64::to_bits)
            .collect()
    }

    /// The box-only dispatcher (`super::super::contacts`) changes nothing: a ragdoll that
    /// lands, kicks and falls steps bit for bit as under rapier's default dispatcher.
    #[test]
    fn box_contacts_step_exactly_as_the_default_dispatcher() {
        let make = || {
            Ragdoll::new(
                0.1,
                &[0.3, -0.5, 0.1, -0.2, -0.3, 0.2],
                [0.5, 0.0],
                Actuation::Torque { damping: 5.0 },
            )
        };
        let (mut a, mut b) = (make(), make());
        b.world
            .narrow_phase
            .set_query_dispatcher(DefaultQueryDispatcher);
        let mut touchdowns = 0;
        for t in 0..600 {
            let torques: Vec<f64> = (0..6)
                .map(|j| if (t / 10 + j) % 2 == 0 { 80.0 } else { -60.0 })
                .collect();
            a.set_torques(&torques);
            b.set_torques(&torques);
            a.step();
            b.step();
            touchdowns += a.foot_contacts().iter().filter(|&&c| c).count();
            assert_eq!(state_bits(&a), state_bits(&b), "step {t}");
            assert_eq!(a.foot_contacts(), b.foot_contacts(), "step {t}");
        }
        assert!(
            touchdowns > 100,
            "the feet met the ground {touchdowns} times"
        );
    }
}
