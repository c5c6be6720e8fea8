//! The walker's collision dispatcher: every collider of the ragdoll and its ground is a box, so
//! box–box contact is the only query its physics asks for.
//!
//! rapier's default dispatcher knows every pair of parry's shapes (balls, capsules, polygons,
//! triangle meshes, height fields, voxels, compounds) and every query (contact manifolds,
//! distances, ray and shape casts, time of impact). Reached through a trait object, all of that
//! code is linked into the walker's wasm module whether a box ever meets a height field or not:
//! almost a fifth of the module's bytes (book/src/measured.md, "Bytes per page"). This
//! dispatcher answers the one query the simulation makes, a box–box contact manifold, by the
//! same parry function called the same way as the default dispatcher calls it (so every step is
//! bit-identical to the default's), and reports every other pair or query as unsupported.

use rapier2d::geometry::{ContactData, ContactManifoldData};
use rapier2d::math::{Pose, Real, Vector};
use rapier2d::parry::query::details::{
    ContactManifoldsWorkspace, NormalConstraints, ShapeCastOptions, contact_manifold_cuboid_cuboid,
};
use rapier2d::parry::query::{
    ClosestPoints, Contact, ContactManifold, NonlinearRigidMotion, PersistentQueryDispatcher,
    QueryDispatcher, ShapeCastHit, ShapeDistance, ShapeIntersection, Unsupported,
};
use rapier2d::parry::shape::Shape;
use rapier2d::prelude::*;

/// Box–box contact manifolds only (see the module's documentation).
#[derive(Clone, Copy, Debug, Default)]
pub struct BoxContacts;

impl QueryDispatcher for BoxContacts {
    fn intersection_test(
        &self,
        _: &Pose,
        _: &dyn Shape,
        _: &dyn Shape,
    ) -> Result<ShapeIntersection, Unsupported> {
        Err(Unsupported)
    }

    fn distance(
        &self,
        _: &Pose,
        _: &dyn Shape,
        _: &dyn Shape,
    ) -> Result<ShapeDistance, Unsupported> {
        Err(Unsupported)
    }

    fn contact(
        &self,
        _: &Pose,
        _: &dyn Shape,
        _: &dyn Shape,
        _: Real,
    ) -> Result<Option<Contact>, Unsupported> {
        Err(Unsupported)
    }

    fn closest_points(
        &self,
        _: &Pose,
        _: &dyn Shape,
        _: &dyn Shape,
        _: Real,
    ) -> Result<ClosestPoints, Unsupported> {
        Err(Unsupported)
    }

    fn cast_shapes(
        &self,
        _: &Pose,
        _: Vector,
        _: &dyn Shape,
        _: &dyn Shape,
        _: ShapeCastOptions,
    ) -> Result<Option<ShapeCastHit>, Unsupported> {
        Err(Unsupported)
    }

    fn cast_shapes_nonlinear(
        &self,
        _: &NonlinearRigidMotion,
        _: &dyn Shape,
        _: &NonlinearRigidMotion,
        _: &dyn Shape,
        _: Real,
        _: Real,
        _: bool,
    ) -> Result<Option<ShapeCastHit>, Unsupported> {
        Err(Unsupported)
    }
}

impl PersistentQueryDispatcher<ContactManifoldData, ContactData> for BoxContacts {
    // The default dispatcher's path for two convex, non-composite shapes: one manifold, made
    // by the convex–convex query.
    fn contact_manifolds(
        &self,
        pos12: &Pose,
        shape1: &dyn Shape,
        shape2: &dyn Shape,
        prediction: Real,
        manifolds: &mut Vec<ContactManifold<ContactManifoldData, ContactData>>,
        _: &mut Option<ContactManifoldsWorkspace>,
    ) -> Result<(), Unsupported> {
        if manifolds.is_empty() {
            manifolds.push(ContactManifold::new());
        }
        self.contact_manifold_convex_convex(
            pos12,
            shape1,
            shape2,
            None,
            None,
            prediction,
            &mut manifolds[0],
        )
    }

    fn contact_manifold_convex_convex(
        &self,
        pos12: &Pose,
        shape1: &dyn Shape,
        shape2: &dyn Shape,
        _: Option<&dyn NormalConstraints>,
        _: Option<&dyn NormalConstraints>,
        prediction: Real,
        manifold: &mut ContactManifold<ContactManifoldData, ContactData>,
    ) -> Result<(), Unsupported> {
        match (shape1.as_cuboid(), shape2.as_cuboid()) {
            (Some(c1), Some(c2)) => {
                contact_manifold_cuboid_cuboid(pos12, c1, c2, prediction, manifold);
                Ok(())
            }
            _ => Err(Unsupported),
        }
    }
}

/// An empty physics world whose narrow phase uses [`BoxContacts`], with every other setting
/// as rapier's `PhysicsWorld::default()` makes it. Built field by field: going through
/// `default()` would construct (and so link) the default dispatcher.
pub fn box_world() -> PhysicsWorld {
    PhysicsWorld {
        gravity: Vector::Y * -9.81,
        integration_parameters: IntegrationParameters::default(),
        physics_pipeline: PhysicsPipeline::new(),
        collision_pipeline: CollisionPipeline::new(),
        islands: IslandManager::new(),
        broad_phase: DefaultBroadPhase::default(),
        narrow_phase: NarrowPhase::with_query_dispatcher(BoxContacts),
        bodies: RigidBodySet::new(),
        colliders: ColliderSet::new(),
        impulse_joints: ImpulseJointSet::new(),
        multibody_joints: MultibodyJointSet::new(),
        soft_bodies: SoftBodySet::new(),
        ccd_solver: CCDSolver::new(),
    }
}
