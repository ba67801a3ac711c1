//! Every malformed scene of `validation/bad-scenes/` is rejected by the real `levee`
//! binary before any computation — exit code 2, no panic, no output file, and a message that
//! contains every `# expect:` line of the scene (the field and its allowed range).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

fn corpus() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("validation/bad-scenes");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    files
}

fn expectations(text: &str) -> Vec<String> {
    text.lines()
        .filter_map(|l| l.strip_prefix("# expect:"))
        .map(|e| e.trim().to_string())
        .collect()
}

fn temp_out(tag: &str) -> PathBuf {
    std::env::temp_dir().join(format!("levee-bad-{}-{tag}.h5", std::process::id()))
}

#[test]
fn every_bad_scene_is_rejected_with_a_precise_message() {
    let files = corpus();
    assert!(files.len() >= 40, "only {} bad scenes", files.len());
    let mut failures = Vec::new();
    for file in &files {
        let text = std::fs::read_to_string(file).unwrap();
        let expect = expectations(&text);
        let name = file.file_name().unwrap().to_string_lossy().into_owned();
        assert!(!expect.is_empty(), "{name} has no `# expect:` line");
        let out = temp_out(&name);
        let _ = std::fs::remove_file(&out);
        let clock = Instant::now();
        let result = Command::new(env!("CARGO_BIN_EXE_levee"))
            .arg("run")
            .arg(file)
            .arg("-o")
            .arg(&out)
            .arg("--quiet")
            .current_dir(file.parent().unwrap())
            .output()
            .unwrap();
        let elapsed = clock.elapsed();
        let stderr = String::from_utf8_lossy(&result.stderr);
        let mut problems = Vec::new();
        if result.status.code() != Some(2) {
            problems.push(format!("exit status {:?}, not 2", result.status.code()));
        }
        if stderr.contains("panicked") || stderr.contains("RUST_BACKTRACE") {
            problems.push("panicked".to_string());
        }
        for e in &expect {
            if !stderr.contains(e.as_str()) {
                problems.push(format!("message lacks {e:?}"));
            }
        }
        if out.exists() {
            problems.push("an output file was created".into());
            let _ = std::fs::remove_file(&out);
        }
        // Rejected before any computation: well under the time of a single solver step
        // on the default grid (generous for a loaded machine).
        if elapsed > Duration::from_secs(10) {
            problems.push(format!("took {elapsed:?}"));
        }
        if !problems.is_empty() {
            failures.push(format!(
                "{name}: {}\n  stderr: {stderr}",
                problems.join("; ")
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} bad scenes mishandled:\n{}",
        failures.len(),
        files.len(),
        failures.join("\n")
    );
}

/// The same faults given as `--set` overrides on the default scene are rejected the same way
/// (a sample: type, range and unknown-key errors).
#[test]
fn bad_overrides_are_rejected_with_the_field_and_range() {
    let cases: &[(&str, &[&str])] = &[
        (
            "physics.alpha=abc",
            &["physics.alpha", "a finite number > 0"],
        ),
        ("physics.alpha=-2", &["physics.alpha", "> 0"]),
        ("domain.cells=7", &["domain.cells", "[8, 10000000]"]),
        (
            "output.checkpoint_steps=-1",
            &["output.checkpoint_steps", ">= 0"],
        ),
        ("solver.rtol=2", &["solver.rtol", "(0, 1)"]),
        ("physics.alpah=1", &["physics.alpah", "mu_s, alpha"]),
    ];
    for (set, expect) in cases {
        let out = temp_out("override");
        let result = Command::new(env!("CARGO_BIN_EXE_levee"))
            .args(["run", "--quiet", "--set", set, "-o"])
            .arg(&out)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&result.stderr);
        assert_eq!(result.status.code(), Some(2), "{set}: {stderr}");
        assert!(!stderr.contains("panicked"), "{set}: {stderr}");
        for e in *expect {
            assert!(stderr.contains(e), "{set}: {stderr:?} lacks {e:?}");
        }
        assert!(!out.exists(), "{set}: output file created");
    }
}

/// `run` refuses to overwrite an existing file without `--force` (exit 2, file untouched).
#[test]
fn run_refuses_to_overwrite_without_force() {
    let out = temp_out("exists");
    std::fs::write(&out, "precious").unwrap();
    let result = Command::new(env!("CARGO_BIN_EXE_levee"))
        .args([
            "run",
            "--quiet",
            "--set",
            "t_end=0.001",
            "--set",
            "output.times=[]",
        ])
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(result.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("already exists") && stderr.contains("--force"),
        "{stderr}"
    );
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "precious");
    let _ = std::fs::remove_file(&out);
}
