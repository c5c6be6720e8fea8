//! The getting-up body: the walker's torso and legs ([`crate::walker::body`]) with two arms, a
//! shoulder and an elbow each, built as an [`Articulated`] body.
//!
//! People push themselves up off the floor with their hands. The walker's legs alone, under
//! its lumped torso (trunk, head and arms, 46 of its 70 kg), got no further than sitting up or
//! kneeling in runs of up to 800 iterations, even with the hips flexing to 2.4 rad and 1.5 times
//! the torque (book chapter 8). So the arms are simulated here, their mass taken out of the
//! torso: the total is still 70 kg.
//!
//! | part             | size w × h (m) | mass (kg) | note                                |
//! |------------------|----------------|-----------|-------------------------------------|
//! | torso            | 0.30 × 0.80    | 38.8      | trunk + head; hips at the bottom    |
//! | thigh, shin, foot| as the walker's| 12.0/leg  |                                     |
//! | upper arm (×2)   | 0.09 × 0.30    | 2.0       | shoulder 0.08 m below the torso top |
//! | forearm (×2)     | 0.07 × 0.34    | 1.6       | elbow to the end of the hand        |
//!
//! | joint    | parent → child       | limits (rad)  | peak torque (N·m) |
//! |----------|----------------------|---------------|-------------------|
//! | hip      | torso → thigh        | −0.50 … 2.40  | 225               |
//! | knee     | thigh → shin         | −2.60 … 0.00  | 225               |
//! | ankle    | shin → foot          | −0.80 … 0.50  | 120               |
//! | shoulder | torso → upper arm    | −1.00 … 3.10  | 100               |
//! | elbow    | upper arm → forearm  | 0.00 … 2.60   | 70                |
//!
//! Angles as for the walker: counter-clockwise positive with the body facing +x, so a positive
//! shoulder angle swings the arm forward and up and a positive elbow angle folds the forearm
//! forward. The hips flex to 2.4 rad and the knees to 2.6 (the walker's stops, 1.6 and 2.3,
//! are a walker's: nobody brings the knees to the chest with them). The arms meet only the
//! ground, the legs the ground and the torso, as in the walker.

use crate::walker::articulated::Articulated;
use crate::walker::body::{JOINTS, JointSpec, PARTS, PartSpec};
use rapier2d::prelude::*;

/// Index of the torso in [`HUMANOID_PARTS`].
pub const TORSO: usize = 0;
/// Indices of the feet in [`HUMANOID_PARTS`] (left, right).
pub const FEET: [usize; 2] = [3, 6];
/// Indices of the forearms (whose ends are the hands), left and right.
pub const HANDS: [usize; 2] = [8, 10];
/// Number of joints (and of actions).
pub const JOINT_COUNT: usize = 10;

const UPPER_ARM: PartSpec = PartSpec {
    name: "upper arm",
    width: 0.09,
    height: 0.30,
    mass: 2.0,
};
const FOREARM: PartSpec = PartSpec {
    name: "forearm",
    width: 0.07,
    height: 0.34,
    mass: 1.6,
};
const TORSO_SPEC: PartSpec = PartSpec {
    mass: PARTS[0].mass - 2.0 * (UPPER_ARM.mass + FOREARM.mass),
    ..PARTS[0]
};

/// The parts: torso, left leg (thigh, shin, foot), right leg, left arm (upper arm, forearm),
/// right arm.
pub const HUMANOID_PARTS: [PartSpec; 11] = [
    TORSO_SPEC, PARTS[1], PARTS[2], PARTS[3], PARTS[4], PARTS[5], PARTS[6], UPPER_ARM, FOREARM,
    UPPER_ARM, FOREARM,
];

/// Where the shoulder sits below the top of the torso, m.
const SHOULDER_DROP: f64 = 0.08;

const fn arm(upper: usize) -> [JointSpec; 2] {
    [
        JointSpec {
            name: "shoulder",
            parent: TORSO,
            child: upper,
            anchor_parent: [0.0, TORSO_SPEC.height / 2.0 - SHOULDER_DROP],
            anchor_child: [0.0, UPPER_ARM.height / 2.0],
            limits: [-1.0, 3.1],
            max_torque: 100.0,
        },
        JointSpec {
            name: "elbow",
            parent: upper,
            child: upper + 1,
            anchor_parent: [0.0, -UPPER_ARM.height / 2.0],
            anchor_child: [0.0, FOREARM.height / 2.0],
            limits: [0.0, 2.6],
            max_torque: 70.0,
        },
    ]
}

/// The joints with hips flexing to `hip_flexion` and knees bending to `knee_flexion` (rad):
/// left hip, knee, ankle, right hip, knee, ankle, left shoulder, elbow, right shoulder, elbow
/// (the action order).
pub fn humanoid_joints(hip_flexion: f64, knee_flexion: f64) -> Vec<JointSpec> {
    let mut legs = JOINTS;
    for leg in [0, 3] {
        legs[leg].limits[1] = hip_flexion;
        legs[leg + 1].limits[0] = -knee_flexion;
    }
    let mut joints = legs.to_vec();
    joints.extend(arm(7));
    joints.extend(arm(9));
    joints
}

/// Collision groups per part: the torso meets the legs and the ground, each leg the torso and
/// the ground (never the other leg: in a plane they overlap), each arm only the ground.
fn groups() -> [InteractionGroups; 11] {
    let torso = InteractionGroups::new(
        Group::GROUP_1,
        Group::GROUP_2 | Group::GROUP_3 | Group::GROUP_4,
        InteractionTestMode::And,
    );
    let leg = |g: Group| {
        InteractionGroups::new(g, Group::GROUP_1 | Group::GROUP_4, InteractionTestMode::And)
    };
    let arm = InteractionGroups::new(Group::GROUP_5, Group::GROUP_4, InteractionTestMode::And);
    let (l, r) = (leg(Group::GROUP_2), leg(Group::GROUP_3));
    [torso, l, l, l, r, r, r, arm, arm, arm, arm]
}

/// A humanoid with the torso turned by `tilt` rad and joint angles `angles`, on the ground at
/// rest, with hips and knees reaching `hip_flexion` and `knee_flexion` rad and a passive joint
/// damping of `damping` N·m·s/rad.
pub fn humanoid(
    tilt: f64,
    angles: &[f64],
    hip_flexion: f64,
    knee_flexion: f64,
    damping: f64,
) -> Articulated {
    Articulated::new(
        &HUMANOID_PARTS,
        humanoid_joints(hip_flexion, knee_flexion),
        &groups(),
        tilt,
        angles,
        [0.0; 2],
        damping,
    )
}

/// Total mass, kg.
pub fn total_mass() -> f64 {
    HUMANOID_PARTS.iter().map(|p| p.mass).sum()
}
