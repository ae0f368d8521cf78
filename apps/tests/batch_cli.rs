//! `batch` and `generate-objects` on the command line: shard files and manifests, the shard
//! from a Slurm array's environment, resume, and bad input by name.

mod common;

use std::path::Path;
use std::process::Command;

use common::{BIN, fixture, s, tmp};

fn run(args: &[&str], env: &[(&str, &str)]) -> (i32, serde_json::Value, String) {
    let mut c = Command::new(BIN);
    c.args(args).args(["--quiet", "--json", "-"]);
    for k in [
        "SLURM_ARRAY_TASK_ID",
        "SLURM_ARRAY_TASK_COUNT",
        "JOB_COMPLETION_INDEX",
    ] {
        c.env_remove(k);
    }
    c.envs(env.iter().copied());
    let o = c.output().expect("run baxter-grasp");
    let json = serde_json::from_slice(&o.stdout).unwrap_or(serde_json::Value::Null);
    (
        o.status.code().unwrap_or(-1),
        json,
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// A manifest of random/000-005 at the fixtures README's scale.
fn manifest(dir: &Path) -> std::path::PathBuf {
    let path = dir.join("objects.jsonl");
    let lines: String = (0..6)
        .map(|i| {
            let mesh = fixture(&format!("random/{i:03}.obj"));
            format!(
                "{}\n",
                serde_json::json!({ "mesh": s(&mesh), "scale": 0.006 })
            )
        })
        .collect();
    std::fs::write(&path, lines).unwrap();
    path
}

#[test]
fn shards_cover_the_objects_once_and_a_written_shard_is_skipped() {
    let dir = tmp("batch-shards");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let m = manifest(&dir);
    let out = dir.join("out");
    let common = [
        "batch",
        "--manifest",
        s(&m),
        "--out",
        s(&out),
        "--candidates",
        "5",
    ];
    let mut ids = Vec::new();
    let mut rows = 0;
    for i in 0..3 {
        // Shard 1 from a Slurm array's environment (task ids 1-3), the others by flag.
        let (code, j, err) = if i == 1 {
            let env = [
                ("SLURM_ARRAY_TASK_ID", "2"),
                ("SLURM_ARRAY_TASK_MIN", "1"),
                ("SLURM_ARRAY_TASK_COUNT", "3"),
            ];
            run(&common, &env)
        } else {
            let shard = format!("{i}/3");
            run(&[&common[..], &["--shard", &shard]].concat(), &[])
        };
        assert_eq!(code, 0, "{err}");
        assert_eq!(j["outcome"], "written");
        assert_eq!(
            (
                j["manifest"]["shard"].as_u64(),
                j["manifest"]["shards"].as_u64()
            ),
            (Some(i), Some(3))
        );
        let stem = format!("shard-{i:05}-of-00003");
        assert!(out.join(format!("{stem}.parquet")).is_file());
        let on_disk: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out.join(format!("{stem}.manifest.json"))).unwrap(),
        )
        .unwrap();
        assert_eq!(on_disk, j["manifest"]);
        for o in j["manifest"]["objects"].as_array().unwrap() {
            assert_eq!(o["sha256"].as_str().unwrap().len(), 64);
            assert!(
                ["ok", "no_feasible"].contains(&o["status"].as_str().unwrap()),
                "{o}"
            );
            ids.push(o["id"].as_str().unwrap().to_string());
        }
        rows += j["manifest"]["rows"].as_u64().unwrap();
    }
    ids.sort();
    let expected: Vec<String> = (0..6).map(|i| format!("{i:03}")).collect();
    assert_eq!(ids, expected);
    assert!(rows >= 6 * 5, "{rows}");
    // The same shard again is skipped; another seed rewrites it.
    let (code, j, _) = run(&[&common[..], &["--shard", "0/3"]].concat(), &[]);
    assert_eq!((code, j["outcome"].as_str()), (0, Some("skipped")));
    let (code, j, _) = run(
        &[&common[..], &["--shard", "0/3", "--seed", "1"]].concat(),
        &[],
    );
    assert_eq!((code, j["outcome"].as_str()), (0, Some("written")));
}

#[test]
fn bad_input_is_named_and_exits_2() {
    let dir = tmp("batch-bad");
    std::fs::create_dir_all(&dir).unwrap();
    let m = manifest(&dir);
    let out = dir.join("out");
    let base = ["batch", "--manifest", s(&m), "--out", s(&out)];
    type Env<'a> = &'a [(&'a str, &'a str)];
    let cases: [(&[&str], Env<'_>, &str); 4] = [
        (&["--shard", "3/3"], &[], "shard must be I/N"),
        (
            &[],
            &[("JOB_COMPLETION_INDEX", "1")],
            "given with JOB_COMPLETION_INDEX",
        ),
        (
            &["--pfc-samples", "0"],
            &[],
            "pfc samples must be at least 1",
        ),
        (&["--mass", "-1"], &[], "mass must be positive"),
    ];
    for (extra, env, says) in cases {
        let (code, _, err) = run(&[&base[..], extra].concat(), env);
        assert_eq!(code, 2, "{extra:?}: {err}");
        assert!(err.contains(says), "{extra:?}: {err}");
    }
    let missing = dir.join("missing.jsonl");
    let (code, _, err) = run(&["batch", "--manifest", s(&missing), "--out", s(&out)], &[]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("cannot read") && err.contains("missing.jsonl"),
        "{err}"
    );
    let bad = dir.join("bad.jsonl");
    std::fs::write(&bad, "{\"mesh\": \"a.obj\"}\n{\"mesh\": 1}\n").unwrap();
    let (code, _, err) = run(&["batch", "--manifest", s(&bad), "--out", s(&out)], &[]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("line 2"), "{err}");
    // An Indexed Job's index with its count is a shard.
    let env = [("JOB_COMPLETION_INDEX", "5")];
    let (code, j, err) = run(
        &[&base[..], &["--shard-count", "6", "--candidates", "2"]].concat(),
        &env,
    );
    assert_eq!(code, 0, "{err}");
    assert_eq!(j["manifest"]["shard"], 5);
    assert_eq!(j["manifest"]["objects"][0]["id"], "005");
}

#[test]
fn generated_objects_are_seeded_files_a_batch_reads() {
    let dir = tmp("generate");
    let _ = std::fs::remove_dir_all(&dir);
    let (a, b) = (dir.join("a"), dir.join("b"));
    for d in [&a, &b] {
        let (code, j, err) = run(
            &[
                "generate-objects",
                "--count",
                "3",
                "--seed",
                "5",
                "--out",
                s(d),
            ],
            &[],
        );
        assert_eq!(code, 0, "{err}");
        assert_eq!(j["meshes"].as_array().unwrap().len(), 3);
    }
    for f in ["00000.obj", "00002.obj", "manifest.jsonl"] {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f}"
        );
    }
    assert_ne!(
        std::fs::read(a.join("00000.obj")).unwrap(),
        std::fs::read(a.join("00001.obj")).unwrap()
    );
    let m = a.join("manifest.jsonl");
    let (code, j, err) = run(
        &[
            "batch",
            "--manifest",
            s(&m),
            "--out",
            s(&a.join("out")),
            "--candidates",
            "3",
        ],
        &[],
    );
    assert_eq!(code, 0, "{err}");
    assert_eq!(j["manifest"]["objects"].as_array().unwrap().len(), 3);
    let (code, _, err) = run(&["generate-objects", "--count", "0", "--out", s(&a)], &[]);
    assert_eq!(code, 2);
    assert!(err.contains("--count must be at least 1"), "{err}");
}
