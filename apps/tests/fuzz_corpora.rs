//! Replays the committed fuzz corpora with the stable toolchain: every file of
//! `fuzz/corpus/<target>/` and `fuzz/seeds/<target>/` goes through the very function its
//! cargo-fuzz target runs (`fuzz/src/lib.rs`, compiled into this test), and none may panic or
//! take a second or more. See `fuzz/README.md` for running the fuzzers themselves.

use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::{Duration, Instant};

#[path = "../../fuzz/src/lib.rs"]
mod targets;

const FUZZ: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../fuzz");

/// What libFuzzer runs with `-timeout=1`: an input that takes longer is a hang.
const LIMIT: Duration = Duration::from_secs(1);

/// The files of one directory, sorted; the directory must exist and hold at least one.
fn files(dir: &Path) -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .collect();
    out.sort();
    assert!(!out.is_empty(), "{} is empty", dir.display());
    out
}

/// Runs `run` on every file of `fuzz/corpus/<target>/` and `fuzz/seeds/<target>/`, each
/// input on its own thread so that a hang fails the test (naming the input) instead of
/// stalling it; panics naming every input that panicked or took `LIMIT` or more. Returns each
/// input's file name and result.
fn replay<T: Send + 'static>(target: &str, run: fn(&[u8]) -> T) -> Vec<(String, T)> {
    let paths: Vec<PathBuf> = ["corpus", "seeds"]
        .iter()
        .flat_map(|d| files(&Path::new(FUZZ).join(d).join(target)))
        .collect();
    let mut results = Vec::with_capacity(paths.len());
    let mut failures = Vec::new();
    for path in &paths {
        let data = std::fs::read(path).unwrap();
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            let start = Instant::now();
            let outcome = std::panic::catch_unwind(|| run(&data));
            let _ = tx.send((outcome.ok(), start.elapsed()));
        });
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        match rx.recv_timeout(10 * LIMIT) {
            Err(_) => {
                // Left running: the test process ends with the harness anyway.
                failures.push(format!(
                    "{}: no answer after {:?}",
                    path.display(),
                    10 * LIMIT
                ));
                break;
            }
            Ok((None, _)) => failures.push(format!("{}: panicked", path.display())),
            Ok((Some(_), took)) if took >= LIMIT => {
                failures.push(format!("{}: took {took:?}", path.display()))
            }
            Ok((Some(r), _)) => results.push((name, r)),
        }
    }
    assert!(failures.is_empty(), "{target}:\n{}", failures.join("\n"));
    results
}

/// At least one input accepted and one rejected (so the corpus reaches both paths), and the
/// named seeds give the expected answer.
fn check(target: &str, results: &[(String, bool)], accepted: &[&str], rejected: &[&str]) {
    assert!(
        results.iter().any(|r| r.1),
        "{target}: no input was accepted"
    );
    assert!(
        results.iter().any(|r| !r.1),
        "{target}: no input was rejected"
    );
    for (names, want) in [(accepted, true), (rejected, false)] {
        for name in names {
            let got = results.iter().find(|r| r.0 == *name).map(|r| r.1);
            assert_eq!(got, Some(want), "{target}: seed {name}");
        }
    }
}

#[test]
fn obj_corpus_replays() {
    let results = replay("obj", targets::obj);
    let ok = ["cube.obj", "tetrahedron_vt_vn.obj", "negative_indices.obj"];
    let err = [
        "empty.obj",
        "face_missing_vertex.obj",
        "nan_vertex.obj",
        "not_utf8.obj",
    ];
    check("obj", &results, &ok, &err);
}

#[test]
fn stl_corpus_replays() {
    let results = replay("stl", targets::stl);
    let ok = ["tetrahedron_ascii.stl", "cube_binary_solid_header.stl"];
    let err = [
        "truncated_binary.stl",
        "huge_count_binary.stl",
        "nan_binary.stl",
    ];
    check("stl", &results, &ok, &err);
}

#[test]
fn plan_grasps_corpus_replays() {
    let results = replay("plan_grasps", targets::plan_grasps);
    for (k, parser) in ["simulate --grasps", "pick --grasps", "score --grasps"]
        .iter()
        .enumerate()
    {
        let one: Vec<(String, bool)> = results.iter().map(|(n, r)| (n.clone(), r[k])).collect();
        let err = ["truncated.json", "empty.json", "nan_rotation_check.json"];
        check(parser, &one, &["plan.json"], &err);
    }
}

#[test]
fn camera_corpus_replays() {
    let results = replay("camera", targets::camera);
    let err = ["camera_d_two.json", "camera_not_rigid.json"];
    check("camera", &results, &["camera.json"], &err);
}

#[test]
fn object_pose_corpus_replays() {
    let results = replay("object_pose", targets::object_pose);
    let ok = [
        "pose_matrix_flat.json",
        "pose_matrix_rows.json",
        "pose_quaternion.json",
    ];
    let err = ["pose_both_forms.json", "pose_quaternion_not_unit.json"];
    check("object_pose", &results, &ok, &err);
}
