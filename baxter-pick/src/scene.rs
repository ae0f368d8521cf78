//! The pick's scene: an object mesh as a simulated rigid object, where its table is, the table
//! as an obstacle for the arm, and the arm's collision scene read from a robot.

use baxter_driver::collision::{AabbObstacle, CollisionModel};
use baxter_driver::{BaxterModel, Robot, SimObject};
use mesh_sampling::{MeshSurface, sample_surface};
use nalgebra::{Isometry3, Point3};

use crate::error::PickError;
use crate::motion::MotionPlanner;
use crate::pick::PickSetup;

/// The table as a collision obstacle: its top at `top_z` (m, base), spanning x 0.35..1.3 m and
/// y -1..1 m in front of Baxter.
pub fn table_obstacle(top_z: f64) -> AabbObstacle {
    AabbObstacle::table(top_z, 0.35, 1.3, -1.0, 1.0)
}

/// A simulated rigid object for `mesh` at `X_BO`: `samples` area-uniform surface points plus
/// the mesh's vertices, each a sphere of about half the mean sample spacing.
pub fn sim_object(
    name: &str,
    mesh: &MeshSurface,
    X_BO: Isometry3<f64>,
    samples: usize,
    seed: u64,
) -> SimObject {
    let mut points_O: Vec<Point3<f64>> = sample_surface(mesh, samples, seed)
        .into_iter()
        .map(|s| s.p_OS)
        .collect();
    points_O.extend(mesh.vertices().iter().copied());
    let area = mesh.report().surface_area.max(0.0);
    let radius = 0.5 * (area / points_O.len().max(1) as f64).sqrt();
    SimObject {
        name: name.to_string(),
        X_BO,
        shape: baxter_driver::ObjectShape::Points { points_O, radius },
        color: [90, 90, 200],
    }
}

/// The lowest point of `mesh` at `X_BO`, in base z (m): where the table top is.
pub fn lowest_z_B(mesh: &MeshSurface, X_BO: &Isometry3<f64>) -> f64 {
    mesh.vertices()
        .iter()
        .map(|p| (X_BO * p).z)
        .fold(f64::INFINITY, f64::min)
}

/// What the executor plans in, read from the robot once: its model, the self-collision model
/// with the table, and the other arm's configuration. The reach check in
/// [`crate::plan_grasps`] plans in the same scene, so it accepts exactly what the
/// executor can execute.
pub struct ArmScene {
    model: BaxterModel,
    collision: CollisionModel,
    q_other: Vec<f64>,
}

impl ArmScene {
    /// Reads `robot` for `setup`'s arm and table.
    ///
    /// # Errors
    /// [`PickError::BadParameter`] when the collision model cannot be built,
    /// [`PickError::Robot`] when the other arm cannot be read (nothing was moving).
    pub fn read(robot: &mut dyn Robot, setup: &PickSetup) -> Result<Self, PickError> {
        let model = robot.model().clone();
        let collision = CollisionModel::new(&model)
            .map_err(|e| PickError::BadParameter(format!("collision model: {e}")))?
            .with_obstacle(table_obstacle(setup.table_z));
        let q_other: Vec<f64> = robot
            .joint_state(setup.arm.other())
            .map_err(|e| PickError::before_motion("read the other arm", e))?
            .positions
            .iter()
            .copied()
            .collect();
        Ok(Self {
            model,
            collision,
            q_other,
        })
    }

    /// The motion planner of `setup`'s arm in this scene.
    pub fn planner(&self, setup: &PickSetup) -> MotionPlanner<'_> {
        MotionPlanner {
            arm: setup.arm,
            chain: self.model.arm(setup.arm),
            collision: &self.collision,
            q_other: self.q_other.clone(),
            options: setup.motion.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mesh_sampling::{RepairOptions, shapes};
    use nalgebra::Vector3;

    #[test]
    fn a_box_on_the_table_becomes_points_resting_on_it() {
        let raw = shapes::cuboid(Vector3::new(0.04, 0.04, 0.06)).unwrap();
        let mesh = MeshSurface::from_raw(raw, &RepairOptions::default()).unwrap();
        let X_BO = Isometry3::translation(0.7, 0.3, -0.17);
        // The box is centred on O: its bottom is 3 cm below O.
        assert!((lowest_z_B(&mesh, &X_BO) + 0.2).abs() < 1e-12);
        let o = sim_object("box", &mesh, X_BO, 500, 1);
        assert_eq!(o.name, "box");
        let baxter_driver::ObjectShape::Points { points_O, radius } = &o.shape else {
            panic!("a mesh becomes surface points");
        };
        assert_eq!(points_O.len(), 500 + mesh.vertices().len());
        assert!(*radius > 0.0 && *radius < 0.005, "{radius}");
        assert!((o.lowest_z_B() + 0.2 + radius).abs() < 1e-9);
        let table = table_obstacle(-0.2);
        assert!((table.max_B.z + 0.2).abs() < 1e-12, "{table:?}");
    }
}
