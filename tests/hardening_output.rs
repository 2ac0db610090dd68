//! The output contract under attack (issue 14): nothing outside the output folder is touched, one
//! run at a time writes into a folder, a failed write keeps what was finished and leaves no
//! temporary, SIGINT ends with the partial result (exit 130), and an edited result file is
//! refused with the JSON path of the bad field instead of a panic.

mod support;

use std::path::{Path, PathBuf};
use std::process::Command;

fn whirl() -> Command {
    Command::new(env!("CARGO_BIN_EXE_whirl"))
}

fn study(name: &str) -> PathBuf {
    PathBuf::from(format!(
        "{}/studies/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

/// The hidden files of a folder other than its lock: temporaries that must not survive.
fn temporaries(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.') && n != ".whirl.lock")
        .collect()
}

/// `o/frf.csv` and `o/frf.json` planted as links to a file outside `o`: the run replaces the
/// links and the victim keeps its bytes (the CSV used to be written through the link).
#[test]
fn links_in_the_output_folder_are_never_followed() {
    let tmp = tempfile::tempdir().unwrap();
    let victim = tmp.path().join("victim.txt");
    std::fs::write(&victim, "precious").unwrap();
    let out = tmp.path().join("o");
    std::fs::create_dir(&out).unwrap();
    for f in [
        "frf.csv",
        "frf.json",
        "frf.svg",
        ".frf.partial.csv",
        "summary.json",
    ] {
        std::os::unix::fs::symlink(&victim, out.join(f)).unwrap();
    }
    let (code, err) = support::run(&study("duffing_frf"), &out);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
    for f in ["frf.csv", "frf.json", "frf.svg", "summary.json"] {
        let m = std::fs::symlink_metadata(out.join(f)).unwrap();
        assert!(m.file_type().is_file(), "{f} is still a link");
    }
    assert!(temporaries(&out).is_empty(), "{:?}", temporaries(&out));
}

/// While another process holds the folder's lock, a run is refused with exit 2 and writes
/// nothing (two runs into one folder used to interleave their CSV rows).
#[test]
fn a_second_run_into_a_busy_folder_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("o");
    std::fs::create_dir(&out).unwrap();
    let lock = std::fs::File::create(out.join(".whirl.lock")).unwrap();
    lock.try_lock().unwrap();
    let (code, err) = support::run(&study("duffing_frf"), &out);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("another whirl run is writing into this folder"),
        "{err}"
    );
    assert!(!out.join("summary.json").exists());
    assert!(!out.join("frf.csv").exists());
    drop(lock);
    let (code, err) = support::run(&study("duffing_frf"), &out);
    assert_eq!(code, Some(0), "{err}");
}

/// A rerun that cannot put one analysis's files in place (its SVG is now a folder): exit 1,
/// that analysis is `write_failed` with no files listed and its earlier files untouched, the
/// other analyses are written, summary.json still lists all three, and no temporary is left.
#[test]
fn a_failed_write_keeps_finished_results_and_leaves_no_temporary() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("o");
    let (code, err) = support::run(&study("duffing_frf"), &out);
    assert_eq!(code, Some(0), "{err}");
    let first_csv = std::fs::read(out.join("frf.csv")).unwrap();
    std::fs::remove_file(out.join("frf.svg")).unwrap();
    std::fs::create_dir(out.join("frf.svg")).unwrap();
    std::fs::write(out.join("frf.csv"), "earlier").unwrap();
    let (code, err) = support::run(&study("duffing_frf"), &out);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("frf.svg"), "{err}");
    let s = summary(&out);
    let a = s["analyses"].as_array().unwrap();
    assert_eq!(a.len(), 3);
    assert_eq!(a[0]["name"], "frf");
    assert_eq!(a[0]["status"], "write_failed");
    assert_eq!(a[0]["files"].as_array().unwrap().len(), 0);
    assert!(a[0]["error"].as_str().unwrap().contains("frf.svg"));
    assert_eq!(a[1]["status"], "success");
    assert_eq!(a[2]["status"], "success");
    // The whole group is held back: the CSV of the failed analysis is the earlier one.
    assert_eq!(
        std::fs::read_to_string(out.join("frf.csv")).unwrap(),
        "earlier"
    );
    assert!(temporaries(&out).is_empty(), "{:?}", temporaries(&out));
    assert!(!first_csv.is_empty());
}

/// `--only` reruns one analysis and keeps the other's entry: summary.json lists every result
/// in the folder.
#[test]
fn only_keeps_the_other_entries() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("o");
    assert_eq!(support::run(&study("duffing_frf"), &out).0, Some(0));
    let o = whirl()
        .arg("run")
        .arg(study("duffing_frf"))
        .args(["--only", "force_sweep", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0));
    let s = summary(&out);
    let names: Vec<_> = s["analyses"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a["name"].as_str().unwrap().to_string())
        .collect();
    assert_eq!(names, ["frf", "force_sweep", "frf_shooting"]);
}

/// A dangling link or a file given as `--out` is bad input with its own message (exit 2; it
/// used to say "File exists").
#[test]
fn unusable_output_folders_are_named() {
    let tmp = tempfile::tempdir().unwrap();
    let link = tmp.path().join("dangling");
    std::os::unix::fs::symlink(tmp.path().join("nowhere"), &link).unwrap();
    let (code, err) = support::run(&study("duffing_frf"), &link);
    assert_eq!(code, Some(2));
    assert!(
        err.contains("which does not exist; expected a folder"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "said once: {err}");
    let file = tmp.path().join("file");
    std::fs::write(&file, "x").unwrap();
    let (code, err) = support::run(&study("duffing_frf"), &file);
    assert_eq!(code, Some(2));
    assert!(err.contains("exists and is not a folder"), "{err}");
}

/// SIGINT during a long bifurcation diagram: the analysis ends `interrupted` with the values
/// it finished in its CSV and JSON (which re-plots), summary.json says so, no later analysis
/// runs, nothing temporary is left, exit 130.
#[test]
fn sigint_keeps_the_partial_result() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("long.toml");
    std::fs::write(
        &file,
        r#"name = "long"
[model]
kind = "duffing"
damping = 0.3
stiffness = -1.0
cubic = 1.0
force = 0.2

[[analysis]]
kind = "bifurcation_diagram"
name = "diagram"
parameter = "force"
range = [0.20, 0.40]
omega = 1.2
values = 100000
transient_periods = 200
points = 40
threads = 1
initial_state = [1.0, 0.0]

[[analysis]]
kind = "time_series"
name = "after"
omega = 1.2
"#,
    )
    .unwrap();
    let out = tmp.path().join("o");
    let mut child = whirl()
        .arg("run")
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Wait until rows stream into the CSV's temporary, then interrupt.
    let tmp_csv = out.join(".diagram.partial.csv");
    let t0 = std::time::Instant::now();
    while std::fs::read_to_string(&tmp_csv).map_or(0, |s| s.lines().count()) < 200 {
        assert!(t0.elapsed().as_secs() < 60, "no rows streamed");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    // SAFETY: sends SIGINT to the child we spawned.
    unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) };
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130));
    let s = summary(&out);
    let a = s["analyses"].as_array().unwrap();
    assert_eq!(a.len(), 1, "no analysis after the interrupted one");
    assert_eq!(a[0]["status"], "interrupted");
    assert_eq!(a[0]["files"].as_array().unwrap().len(), 4);
    let csv = std::fs::read_to_string(out.join("diagram.csv")).unwrap();
    assert!(csv.lines().count() > 200);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("diagram.json")).unwrap()).unwrap();
    assert_eq!(json["status"]["kind"], "interrupted");
    assert!(temporaries(&out).is_empty(), "{:?}", temporaries(&out));
    support::assert_replots(&out.join("diagram.json"));
}

/// Edits of saved results that used to panic, abort or hang `whirl plot` (an empty
/// `responses`, a 32 TB allocation, a mode number of 1e12) and others: each is refused with
/// exit 2 and the JSON path of the bad field, and no plot is written.
#[test]
fn edited_results_are_refused_with_their_json_path() {
    let tmp = tempfile::tempdir().unwrap();
    let frf = tmp.path().join("frf");
    assert_eq!(support::run(&study("duffing_frf"), &frf).0, Some(0));
    let rotor = tmp.path().join("rotor");
    assert_eq!(support::run(&study("two_disk_rotor"), &rotor).0, Some(0));
    let read = |p: PathBuf| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
    };
    type Edit = fn(&mut serde_json::Value);
    let cases: Vec<(PathBuf, Edit, &str)> = vec![
        (
            frf.join("frf.json"),
            |v| v["schema_version"] = 99.into(),
            "at `schema_version`",
        ),
        (
            frf.join("frf.json"),
            |v| v["response_dof"] = 7.into(),
            "at `response_dof`",
        ),
        (
            frf.join("frf.json"),
            |v| v["harmonics"] = 1_000_000_000u64.into(),
            "at `harmonics`",
        ),
        (
            frf.join("frf.json"),
            |v| v["points"][3]["parameter"] = "fast".into(),
            "at `points[3].parameter`",
        ),
        (
            frf.join("frf.json"),
            |v| v["events"][0]["point"] = 100000.into(),
            "at `events[0].point`",
        ),
        (
            frf.join("frf.json"),
            |v| v["kind"] = "mystery".into(),
            "at `kind`",
        ),
        (
            rotor.join("unbalance.json"),
            |v| v["points"][0]["responses"] = serde_json::json!([]),
            "at `points[0].responses`",
        ),
        (
            rotor.join("campbell.json"),
            |v| v["points"][0]["mode"] = 1_000_000_000_000u64.into(),
            "at `points[0].mode`",
        ),
    ];
    for (k, (path, edit, expect)) in cases.iter().enumerate() {
        let mut v = read(path.clone());
        edit(&mut v);
        let edited = path.with_file_name(format!("edited{k}.json"));
        std::fs::write(&edited, serde_json::to_string(&v).unwrap()).unwrap();
        let o = whirl().arg("plot").arg(&edited).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "case {k}: {err}");
        assert!(
            err.contains(expect),
            "case {k}: expected `{expect}` in {err}"
        );
        assert!(
            !edited.with_extension("svg").exists(),
            "case {k}: plot written"
        );
        assert!(temporaries(path.parent().unwrap()).is_empty(), "case {k}");
    }
}
