//! Grasps from a file: the planner's JSON (`baxter-grasp plan --json`) or a bare list.

use baxter_pick::PickGrasp;
use gripper_collision::{GripperParams, ParallelGripper};
use nalgebra::{Quaternion, UnitQuaternion};
use serde::Deserialize;

use super::pose::MatrixJson;

#[derive(Debug, Deserialize)]
#[allow(non_snake_case)]
struct GraspEntry {
    X_OG: MatrixJson,
    width: Option<f64>,
    score: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum GraspsFile {
    /// The planner's output: `{"grasps": [...], ...}`.
    Plan { grasps: Vec<GraspEntry> },
    /// A bare list of grasps.
    List(Vec<GraspEntry>),
}

/// Parses grasps from the planner's JSON (`baxter-grasp plan --json`) or a bare list of
/// `{"X_OG": 4x4 or 16 numbers, "width": m, "score": s}`, in file order.
///
/// # Errors
/// A message naming the bad grasp and what was expected.
pub fn parse_grasps_json(text: &str) -> Result<Vec<PickGrasp>, String> {
    let file: GraspsFile = serde_json::from_str(text).map_err(|e| {
        format!("expected the planner's JSON (an object with a `grasps` array: {{\"grasps\": [{{\"X_OG\": ..., \"width\": ...}}]}}) or a list of grasps: {e}")
    })?;
    let entries = match file {
        GraspsFile::Plan { grasps } | GraspsFile::List(grasps) => grasps,
    };
    if entries.is_empty() {
        return Err("contains no grasps; expected at least one".to_string());
    }
    entries
        .into_iter()
        .enumerate()
        .map(|(i, e)| {
            let m = e
                .X_OG
                .row_major()
                .map_err(|m| format!("grasp #{}: X_OG: {m}", i + 1))?;
            let X_OG = baxter_pick::rigid_from_row_major(&m)
                .map_err(|m| format!("grasp #{}: X_OG: {m}", i + 1))?;
            if let Some(w) = e.width
                && !(w.is_finite() && w >= 0.0)
            {
                return Err(format!(
                    "grasp #{}: width must be finite and >= 0 m, got {w}",
                    i + 1
                ));
            }
            Ok(PickGrasp {
                other_rolls: Vec::new(),
                X_OG,
                width: e.width,
                score: e.score,
            })
        })
        .collect()
}

/// The record at JSON `pointer` of a plan file; `None` when the text is not JSON (a reader of
/// the grasps reports that) or has no such record.
fn plan_record(text: &str, pointer: &str) -> Option<serde_json::Value> {
    serde_json::from_str::<serde_json::Value>(text)
        .ok()?
        .pointer_mut(pointer)
        .map(serde_json::Value::take)
}

/// The gripper a plan file was planned for (`params.gripper`): its fingers, opening range
/// and how far its fingertips reach past the contacts. `None` for a bare list, or a file that
/// does not say.
///
/// # Errors
/// A message when the file's gripper is not a valid one.
pub fn plan_gripper(text: &str) -> Result<Option<ParallelGripper>, String> {
    let Some(g) = plan_record(text, "/params/gripper") else {
        return Ok(None);
    };
    let params: GripperParams = serde_json::from_value(g)
        .map_err(|e| format!("params.gripper: expected the planner's gripper record: {e}"))?;
    ParallelGripper::new(params)
        .map(Some)
        .map_err(|e| format!("params.gripper: {e}"))
}

/// The orientation `R_TO` of the object on the table that a plan file was planned for
/// (`rest.R_TO_xyzw`, written under placement `rest`); `None` for a bare list or a plan made
/// as modelled.
///
/// # Errors
/// A message when the record is not a unit quaternion.
pub fn plan_rest(text: &str) -> Result<Option<UnitQuaternion<f64>>, String> {
    let Some(q) = plan_record(text, "/rest/R_TO_xyzw") else {
        return Ok(None);
    };
    let q: [f64; 4] = serde_json::from_value(q)
        .map_err(|e| format!("rest.R_TO_xyzw: expected 4 numbers [x, y, z, w]: {e}"))?;
    let raw = Quaternion::new(q[3], q[0], q[1], q[2]);
    if !(q.iter().all(|c| c.is_finite()) && (raw.norm() - 1.0).abs() < 1e-6) {
        return Err(format!(
            "rest.R_TO_xyzw: expected a unit quaternion, got {q:?}"
        ));
    }
    Ok(Some(UnitQuaternion::new_normalize(raw)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_plan_output_and_bare_lists() {
        let plan = r#"{"params": {"seed": 0}, "grasps": [
            {"contacts": [[0,0,0],[0,0.02,0]], "width": 0.02, "score": 0.9,
             "X_OG": [[-1,0,0,0],[0,1,0,0.01],[0,0,-1,0.05],[0,0,0,1]]}]}"#;
        let g = parse_grasps_json(plan).unwrap();
        assert_eq!(g.len(), 1);
        assert_eq!(g[0].width, Some(0.02));
        assert_eq!(g[0].score, Some(0.9));
        assert!((g[0].X_OG.translation.z - 0.05).abs() < 1e-15);
        let list = r#"[{"X_OG": [1,0,0,0, 0,1,0,0, 0,0,1,0.1, 0,0,0,1]}]"#;
        let g = parse_grasps_json(list).unwrap();
        assert_eq!(g[0].width, None);
    }

    #[test]
    fn the_plan_says_which_gripper_it_planned_for() {
        let mut p = *ParallelGripper::baxter().params();
        p.contact_depth = 0.015;
        let record = serde_json::json!({ "params": { "gripper": p }, "grasps": [] });
        let g = plan_gripper(&record.to_string()).unwrap().unwrap();
        assert_eq!(g.params().contact_depth, 0.015);
        assert_eq!(plan_gripper(r#"[{"X_OG": []}]"#), Ok(None));
        p.contact_depth = -1.0;
        let bad = serde_json::json!({ "params": { "gripper": p } });
        assert!(
            plan_gripper(&bad.to_string())
                .unwrap_err()
                .contains("contact_depth")
        );
    }

    #[test]
    fn bad_grasps_are_named() {
        let e = parse_grasps_json(r#"{"grasps": []}"#).unwrap_err();
        assert!(e.contains("no grasps"), "{e}");
        let e = parse_grasps_json(
            r#"[{"X_OG": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]}, {"X_OG": [1,2,3]}]"#,
        )
        .unwrap_err();
        assert!(e.starts_with("grasp #2: X_OG: expected 16 numbers"), "{e}");
        let e =
            parse_grasps_json(r#"[{"X_OG": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1], "width": -1}]"#)
                .unwrap_err();
        assert!(e.contains("width must be finite and >= 0"), "{e}");
    }
}
