//! One physics trial: the scene (table, object, kinematic palm, two motor-driven fingers) and
//! the approach, close, lift and shake sequence with its checks.

use gripper_collision::ParallelGripper;
use nalgebra::{Isometry3, Point3, Translation3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rapier3d_f64::math::{Pose, Vector};
use rapier3d_f64::prelude::{
    CoefficientCombineRule, ColliderBuilder, ColliderHandle, Group, ImpulseJointHandle,
    IntegrationParameters, InteractionGroups, InteractionTestMode, JointAxis, MassProperties,
    PhysicsWorld, PrismaticJointBuilder, RigidBodyBuilder, RigidBodyHandle, SpringCoefficients,
};

use crate::convert::{iso_from_rapier, iso_to_rapier, mat_to_rapier, point_to_rapier};
use crate::grasp::SimGrasp;
use crate::object::ObjectModel;
use crate::protocol::Protocol;

/// Why a valid trial failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[non_exhaustive]
pub enum FailureMode {
    /// A contact force above [`Protocol::approach_abort_force`] while approaching.
    ApproachCollision,
    /// After closing, a finger carried no more than [`Protocol::min_finger_force`].
    NoGrip,
    /// The object slipped out or fell while lifting.
    DropDuringLift,
    /// The object slipped out or fell while shaking.
    DropDuringShake,
}

/// Why a trial does not count.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum InvalidReason {
    /// The object moved faster than [`Protocol::invalid_speed`]: a simulation blow-up.
    TooFast,
    /// The object sank deeper than [`Protocol::invalid_sink`] into the table.
    SankIntoTable,
}

/// The result of one trial.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Outcome {
    /// The object rose with the gripper and both fingers still held it.
    Success,
    /// A valid trial that failed.
    Failure(FailureMode),
    /// The trial does not count.
    Invalid(InvalidReason),
}

/// One trial's outcome and measurements.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrialRecord {
    /// What happened.
    pub outcome: Outcome,
    /// Finger-object friction drawn for this trial.
    pub friction: f64,
    /// Rise of the object (m, world z) from its settled pose at the end of the trial.
    pub rise: f64,
    /// Displacement (m) of the object's origin in the palm frame from the end of closing to
    /// the end of the trial; `None` when the trial ended before the gripper closed.
    pub slip: Option<f64>,
    /// Contact force of finger 1 and finger 2 on the object at the end of the trial (N).
    pub finger_forces: [f64; 2],
    /// Simulated time when the trial ended (s, from the start of the approach).
    pub end_time: f64,
}

const TABLE_HALF: [f64; 3] = [0.5, 0.5, 0.05];
const GRIPPER: Group = Group::GROUP_1;
const OBJECT: Group = Group::GROUP_2;
const TABLE: Group = Group::GROUP_3;
/// Velocity motors with a large damping factor act as hard velocity constraints, so
/// `max_force` is the only limit (a small factor scales the force with the body's mass).
const MOTOR_FACTOR: f64 = 1e6;

fn groups(member: Group, filter: Group) -> InteractionGroups {
    InteractionGroups::new(member, filter, InteractionTestMode::And)
}

pub(crate) fn integration_parameters(protocol: &Protocol, dt: f64) -> IntegrationParameters {
    let e = &protocol.engine;
    let softness = SpringCoefficients::new(e.contact_frequency, e.contact_damping_ratio);
    IntegrationParameters {
        dt,
        num_solver_iterations: e.solver_iterations,
        contact_softness: softness,
        static_contact_softness: softness,
        length_unit: e.length_unit,
        normalized_prediction_distance: e.prediction_distance / e.length_unit,
        ..IntegrationParameters::default()
    }
}

fn empty_world(protocol: &Protocol, dt: f64) -> (PhysicsWorld, ColliderHandle) {
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::new(0.0, 0.0, -protocol.engine.gravity);
    world.integration_parameters = integration_parameters(protocol, dt);
    // Friction coefficients multiply: the object carries 1, so each pair's friction is its
    // partner's coefficient.
    let (_, table) = world.insert(
        RigidBodyBuilder::fixed().translation(Vector::new(0.0, 0.0, -TABLE_HALF[2])),
        ColliderBuilder::cuboid(TABLE_HALF[0], TABLE_HALF[1], TABLE_HALF[2])
            .friction(protocol.table_friction)
            .friction_combine_rule(CoefficientCombineRule::Multiply)
            .collision_groups(groups(TABLE, GRIPPER | OBJECT)),
    );
    (world, table)
}

fn insert_object(
    world: &mut PhysicsWorld,
    object: &ObjectModel,
    protocol: &Protocol,
    X_WO: &Pose,
) -> (RigidBodyHandle, ColliderHandle) {
    let mass = protocol.object_mass;
    let props = MassProperties::with_inertia_matrix(
        point_to_rapier(&object.p_OC()),
        mass,
        mat_to_rapier(&object.inertia(mass)),
    );
    world.insert(
        RigidBodyBuilder::dynamic()
            .pose(*X_WO)
            .additional_mass_properties(props)
            .can_sleep(false),
        ColliderBuilder::new(object.shape.clone())
            .position(object.X_OS)
            .density(0.0)
            .friction(1.0)
            .friction_combine_rule(CoefficientCombineRule::Multiply)
            .collision_groups(groups(OBJECT, GRIPPER | OBJECT | TABLE)),
    )
}

/// Places the object with its lowest point on the table, centred over the world origin, and
/// lets it settle. Returns `X_WO`.
pub(crate) fn settle(object: &ObjectModel, protocol: &Protocol, dt: f64) -> Isometry3<f64> {
    let (min, max) = object.bounds_O();
    // 0.1 mm of clearance so the first step starts without penetration.
    let X_WO0 = Isometry3::translation(
        -(min.x + max.x) / 2.0,
        -(min.y + max.y) / 2.0,
        -min.z + 1e-4,
    );
    let (mut world, _) = empty_world(protocol, dt);
    let (body, _) = insert_object(&mut world, object, protocol, &iso_to_rapier(&X_WO0));
    let steps = (protocol.settle_time / dt).round() as usize;
    for _ in 0..steps {
        world.step();
    }
    let mut X_WO = iso_from_rapier(world.bodies[body].position());
    X_WO.rotation.renormalize();
    X_WO
}

fn min_jerk(tau: f64) -> f64 {
    let t = tau.clamp(0.0, 1.0);
    t * t * t * (10.0 + t * (-15.0 + 6.0 * t))
}

struct Scene {
    world: PhysicsWorld,
    object: RigidBodyHandle,
    object_collider: ColliderHandle,
    table_collider: ColliderHandle,
    palm: RigidBodyHandle,
    palm_collider: ColliderHandle,
    fingers: [RigidBodyHandle; 2],
    finger_colliders: [ColliderHandle; 2],
    joints: [ImpulseJointHandle; 2],
    dt: f64,
}

impl Scene {
    fn build(
        object: &ObjectModel,
        gripper: &ParallelGripper,
        protocol: &Protocol,
        X_WO: &Isometry3<f64>,
        X_WP0: &Isometry3<f64>,
        friction: f64,
        dt: f64,
    ) -> Self {
        let (mut world, table_collider) = empty_world(protocol, dt);
        let (object_body, object_collider) =
            insert_object(&mut world, object, protocol, &iso_to_rapier(X_WO));
        let g = gripper.params();
        let palm_z = g.contact_depth - g.palm_offset - g.palm_size.z / 2.0;
        let P0 = iso_to_rapier(X_WP0);
        let (palm, palm_collider) = world.insert(
            RigidBodyBuilder::kinematic_position_based().pose(P0),
            ColliderBuilder::cuboid(
                g.palm_size.x / 2.0,
                g.palm_size.y / 2.0,
                g.palm_size.z / 2.0,
            )
            .translation(Vector::new(0.0, 0.0, palm_z))
            .friction(friction)
            .friction_combine_rule(CoefficientCombineRule::Multiply)
            .collision_groups(groups(GRIPPER, OBJECT | TABLE)),
        );
        let a = &protocol.actuation;
        let open = gripper.open_width();
        let closed = g.opening_min;
        // Each finger body's origin lies on its pad face, mid-length, in the palm frame's axes.
        let z_mid = g.contact_depth - g.finger_length / 2.0;
        let mut fingers = [palm; 2];
        let mut finger_colliders = [palm_collider; 2];
        let mut joints = [ImpulseJointHandle::invalid(); 2];
        for (i, side) in [-1.0f64, 1.0].into_iter().enumerate() {
            let X_PF = Pose::from_translation(Vector::new(0.0, side * open / 2.0, z_mid));
            let (finger, collider) = world.insert(
                RigidBodyBuilder::dynamic()
                    .pose(P0 * X_PF)
                    // The arm carries the fingers' weight.
                    .gravity_scale(0.0)
                    .can_sleep(false),
                ColliderBuilder::cuboid(
                    g.finger_width / 2.0,
                    g.finger_thickness / 2.0,
                    g.finger_length / 2.0,
                )
                .translation(Vector::new(0.0, side * g.finger_thickness / 2.0, 0.0))
                .mass(a.finger_mass)
                .friction(friction)
                .friction_combine_rule(CoefficientCombineRule::Multiply)
                .collision_groups(groups(GRIPPER, OBJECT | TABLE)),
            );
            let limits = if side < 0.0 {
                [-open / 2.0, -closed / 2.0]
            } else {
                [closed / 2.0, open / 2.0]
            };
            let joint = PrismaticJointBuilder::new(Vector::Y)
                .local_anchor1(Vector::new(0.0, 0.0, z_mid))
                .local_anchor2(Vector::ZERO)
                .limits(limits)
                // Opening: finger 1 moves to -y, finger 2 to +y.
                .motor_velocity(side * a.finger_speed, MOTOR_FACTOR)
                .motor_max_force(a.grip_force)
                .contacts_enabled(false);
            joints[i] = world.insert_impulse_joint(palm, finger, joint);
            fingers[i] = finger;
            finger_colliders[i] = collider;
        }
        Self {
            world,
            object: object_body,
            object_collider,
            table_collider,
            palm,
            palm_collider,
            fingers,
            finger_colliders,
            joints,
            dt,
        }
    }

    fn set_closing(&mut self, protocol: &Protocol) {
        let speed = protocol.actuation.finger_speed;
        for (i, side) in [-1.0f64, 1.0].into_iter().enumerate() {
            if let Some(joint) = self.world.impulse_joints.get_mut(self.joints[i], true) {
                joint
                    .data
                    .set_motor_velocity(JointAxis::LinX, -side * speed, MOTOR_FACTOR);
            }
        }
    }

    /// Moves the palm to `X_WP` over the next step, applies the midpoint coupling and steps.
    fn step(&mut self, X_WP: &Isometry3<f64>, protocol: &Protocol) {
        let P = iso_to_rapier(X_WP);
        let y_W = P.rotation * Vector::Y;
        let palm = &self.world.bodies[self.palm];
        let (p_palm, v_palm) = (palm.translation(), palm.linvel());
        let mut mid = 0.0;
        let mut mid_rate = 0.0;
        for &f in &self.fingers {
            let b = &self.world.bodies[f];
            mid += 0.5 * (b.translation() - p_palm).dot(y_W);
            mid_rate += 0.5 * (b.linvel() - v_palm).dot(y_W);
        }
        let a = &protocol.actuation;
        let coupling = -(a.coupling_stiffness * mid + a.coupling_damping * mid_rate);
        for &f in &self.fingers {
            let b = &mut self.world.bodies[f];
            b.reset_forces(false);
            b.add_force(y_W * coupling, true);
        }
        self.world.bodies[self.palm].set_next_kinematic_position(P);
        self.world.step();
    }

    fn pair_force(&self, a: ColliderHandle, b: ColliderHandle) -> f64 {
        self.world
            .contact_pair(a, b)
            .map_or(0.0, |p| p.total_impulse_magnitude() / self.dt)
    }

    fn finger_forces(&self) -> [f64; 2] {
        [0, 1].map(|i| self.pair_force(self.finger_colliders[i], self.object_collider))
    }

    /// The largest contact force of a gripper part on the object or the table (N).
    fn gripper_contact_force(&self) -> f64 {
        let mut worst: f64 = 0.0;
        for part in [
            self.palm_collider,
            self.finger_colliders[0],
            self.finger_colliders[1],
        ] {
            worst = worst.max(self.pair_force(part, self.object_collider));
            worst = worst.max(self.pair_force(part, self.table_collider));
        }
        worst
    }

    fn object_speed(&self) -> f64 {
        self.world.bodies[self.object].linvel().length()
    }

    /// Deepest penetration of the object into the table (m, >= 0).
    fn table_sink(&self) -> f64 {
        self.world
            .contact_pair(self.object_collider, self.table_collider)
            .and_then(|p| p.find_deepest_contact())
            .map_or(0.0, |(_, c)| (-c.dist).max(0.0))
    }

    fn X_WO(&self) -> Isometry3<f64> {
        iso_from_rapier(self.world.bodies[self.object].position())
    }

    fn X_WP(&self) -> Isometry3<f64> {
        iso_from_rapier(self.world.bodies[self.palm].position())
    }

    fn p_PO(&self) -> Point3<f64> {
        self.X_WP().inverse() * Point3::from(self.X_WO().translation.vector)
    }
}

/// Trial `index` of seed `seed`: its own ChaCha8 stream, so trials are independent of the
/// order and thread they run on.
pub(crate) fn trial_rng(seed: u64, index: usize) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index as u64);
    rng
}

pub(crate) fn draw_trial(
    grasp: &SimGrasp,
    protocol: &Protocol,
    seed: u64,
    index: usize,
) -> (SimGrasp, f64) {
    let mut rng = trial_rng(seed, index);
    let noisy = grasp.perturbed(
        protocol.noise.contact_sigma,
        protocol.noise.independent_contacts,
        &mut rng,
    );
    let [lo, hi] = protocol.noise.friction_range;
    let friction = if hi > lo {
        rng.random_range(lo..=hi)
    } else {
        lo
    };
    (noisy, friction)
}

/// Runs one trial of an already drawn grasp and friction on an object settled at `X_WO`.
pub(crate) fn run(
    object: &ObjectModel,
    gripper: &ParallelGripper,
    protocol: &Protocol,
    X_WO: &Isometry3<f64>,
    grasp: &SimGrasp,
    friction: f64,
    dt: f64,
) -> TrialRecord {
    let X_WG = X_WO * grasp.X_OG();
    let back = |d: f64| X_WG * Translation3::new(0.0, 0.0, -d);
    let X_WP0 = back(protocol.approach_distance);
    let mut scene = Scene::build(object, gripper, protocol, X_WO, &X_WP0, friction, dt);
    let z0 = X_WO.translation.z;
    let mut t = 0.0;

    let finish = |scene: &Scene, outcome: Outcome, t: f64, slip_origin: Option<Point3<f64>>| {
        let rise = scene.X_WO().translation.z - z0;
        let slip = slip_origin.map(|p| (scene.p_PO() - p).norm());
        TrialRecord {
            outcome,
            friction,
            rise,
            slip,
            finger_forces: scene.finger_forces(),
            end_time: t,
        }
    };
    let steps = |duration: f64| (duration / dt).round().max(1.0) as usize;
    let invalid = |scene: &Scene| -> Option<InvalidReason> {
        if scene.object_speed() > protocol.invalid_speed {
            Some(InvalidReason::TooFast)
        } else if scene.table_sink() > protocol.invalid_sink {
            Some(InvalidReason::SankIntoTable)
        } else {
            None
        }
    };

    // Approach along G's z from `approach_distance` behind the grasp, jaws open.
    let n = steps(protocol.approach_time);
    for k in 1..=n {
        let s = min_jerk(k as f64 / n as f64);
        scene.step(&back(protocol.approach_distance * (1.0 - s)), protocol);
        t += dt;
        if let Some(reason) = invalid(&scene) {
            return finish(&scene, Outcome::Invalid(reason), t, None);
        }
        if scene.gripper_contact_force() > protocol.approach_abort_force {
            return finish(
                &scene,
                Outcome::Failure(FailureMode::ApproachCollision),
                t,
                None,
            );
        }
    }

    // Close at the grasp pose.
    scene.set_closing(protocol);
    for _ in 0..steps(protocol.close_time) {
        scene.step(&X_WG, protocol);
        t += dt;
        if let Some(reason) = invalid(&scene) {
            return finish(&scene, Outcome::Invalid(reason), t, None);
        }
    }
    let holding = |scene: &Scene| {
        scene
            .finger_forces()
            .iter()
            .all(|&f| f > protocol.min_finger_force)
    };
    if !holding(&scene) {
        return finish(&scene, Outcome::Failure(FailureMode::NoGrip), t, None);
    }
    let slip_origin = Some(scene.p_PO());

    // Lift (minimum jerk), then shake along world x, y, z.
    let lifted = |h: f64, offset: Vector3<f64>| {
        Isometry3::from_parts(
            Translation3::from(Vector3::new(0.0, 0.0, h) + offset),
            nalgebra::UnitQuaternion::identity(),
        ) * X_WG
    };
    let n = steps(protocol.lift_time);
    let shake_amplitude = protocol.shake_speed / (std::f64::consts::TAU * protocol.shake_frequency);
    let m = steps(protocol.shake_cycles as f64 / protocol.shake_frequency);
    let total_lift_steps = n;
    let shake_steps = 3 * m;
    for k in 1..=(total_lift_steps + shake_steps) {
        let (pose, mode) = if k <= total_lift_steps {
            let h = protocol.lift_height * min_jerk(k as f64 / n as f64);
            (lifted(h, Vector3::zeros()), FailureMode::DropDuringLift)
        } else {
            let j = k - total_lift_steps - 1;
            let axis = j / m;
            let phase = ((j % m) + 1) as f64 / m as f64 * protocol.shake_cycles as f64;
            let d = shake_amplitude * (1.0 - (std::f64::consts::TAU * phase).cos());
            let mut offset = Vector3::zeros();
            offset[axis] = d;
            (
                lifted(protocol.lift_height, offset),
                FailureMode::DropDuringShake,
            )
        };
        scene.step(&pose, protocol);
        t += dt;
        if let Some(reason) = invalid(&scene) {
            return finish(&scene, Outcome::Invalid(reason), t, slip_origin);
        }
        let palm_rise = scene.X_WP().translation.z - X_WG.translation.z;
        let lag = palm_rise - (scene.X_WO().translation.z - z0);
        let phase_end = k == total_lift_steps || k == total_lift_steps + shake_steps;
        if lag > protocol.drop_lag
            || (phase_end
                && !(holding(&scene)
                    && scene.X_WO().translation.z - z0
                        >= protocol.lift_height - protocol.rise_tolerance))
        {
            return finish(&scene, Outcome::Failure(mode), t, slip_origin);
        }
    }
    finish(&scene, Outcome::Success, t, slip_origin)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn min_jerk_profile_hits_its_ends_with_zero_slope() {
        assert_eq!(min_jerk(0.0), 0.0);
        assert_eq!(min_jerk(1.0), 1.0);
        assert!((min_jerk(0.5) - 0.5).abs() < 1e-15);
        assert!(min_jerk(1e-3) < 1e-8);
        assert!((1.0 - min_jerk(1.0 - 1e-3)) < 1e-8);
    }

    #[test]
    fn trial_streams_differ_and_repeat() {
        let a: u64 = trial_rng(7, 0).random();
        let b: u64 = trial_rng(7, 1).random();
        let c: u64 = trial_rng(7, 0).random();
        assert_ne!(a, b);
        assert_eq!(a, c);
    }
}
