//! A seeded mutation test of every input whirl reads (issue 14): the bundled studies, the ROSS
//! rotor files and a saved result of each analysis kind, mutated by deleting keys, swapping
//! types, putting extreme and non-finite numbers in, adding huge and extra array elements and
//! truncating the text. For every case the real binary must
//! * exit 0, 1, 2 (or 130 when this harness interrupts a long run) — never panic (101), abort
//!   or die by a signal, and never hang (each process has a time limit);
//! * on exit 2 say where: the message starts with `FILE:` (a study or ROSS file position) or,
//!   for results, names the JSON path (`at `…``) or the JSON position; and write nothing;
//! * on exit 1 leave a summary.json whose failing analysis has its status.
//!
//! The seed and the case counts are fixed (README, "Hardening"), so a failure reproduces: the
//! failing case's text is printed in the panic message.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const SEED: u64 = 0x5eed_2026_1217;

/// The seed, or `WHIRL_FUZZ_SEED` (a number) for an exploratory run.
fn seed() -> u64 {
    std::env::var("WHIRL_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(SEED)
}

/// How many times the case counts below, `WHIRL_FUZZ_SCALE` for a longer exploratory run.
fn scale() -> usize {
    std::env::var("WHIRL_FUZZ_SCALE")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1)
}
/// Mutations of each bundled study and ROSS file checked with `whirl check`.
const CHECKS_PER_STUDY: usize = 40;
/// Mutations of each fast study that `whirl check` accepted and that are also run.
const RUNS_PER_STUDY: usize = 6;
/// Mutations of each saved result given to `whirl plot`.
const PLOTS_PER_RESULT: usize = 12;
/// Wall time one process may take before it is interrupted [s].
const LIMIT: Duration = Duration::from_secs(20);

/// splitmix64: a small, seeded, portable generator.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
    fn pick<'a, T>(&mut self, v: &'a [T]) -> &'a T {
        &v[self.below(v.len())]
    }
}

const EXTREMES: &[&str] = &[
    "0",
    "-1",
    "0.0",
    "-0.0",
    "1e308",
    "-1e308",
    "1e-308",
    "nan",
    "inf",
    "-inf",
    "1e12",
    "-1e12",
    "9223372036854775807",
    "-9223372036854775808",
    "18446744073709551616",
    "1000000000",
    "3.5",
    "2.0",
    "1",
];

/// Spans of the number literals of a TOML text, outside strings and comments.
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut spans = Vec::new();
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'#' => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
            }
            b'"' => {
                i += 1;
                while i < b.len() && b[i] != b'"' && b[i] != b'\n' {
                    i += if b[i] == b'\\' { 2 } else { 1 };
                }
                i += 1;
            }
            c if c.is_ascii_digit()
                || ((c == b'-' || c == b'+') && b.get(i + 1).is_some_and(u8::is_ascii_digit)) =>
            {
                let boundary = i == 0
                    || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_' || b[i - 1] == b'.');
                let start = i;
                i += 1;
                while i < b.len()
                    && (b[i].is_ascii_alphanumeric() || b"._+-".contains(&b[i]))
                    && (!b"+-".contains(&b[i]) || b"eE".contains(&b[i - 1]))
                {
                    i += 1;
                }
                if boundary {
                    spans.push((start, i));
                }
            }
            _ => i += 1,
        }
    }
    spans
}

/// Spans of the string literals (one line, double quotes) of a TOML text.
fn strings(text: &str) -> Vec<(usize, usize)> {
    let mut spans = Vec::new();
    for (n, line) in line_offsets(text) {
        let code = line.split('#').next().unwrap_or("");
        let mut start = None;
        for (k, c) in code.char_indices() {
            if c == '"' {
                match start {
                    None => start = Some(k),
                    Some(s) => {
                        spans.push((n + s, n + k + 1));
                        start = None;
                    }
                }
            }
        }
    }
    spans
}

fn line_offsets(text: &str) -> Vec<(usize, &str)> {
    let mut out = Vec::new();
    let mut at = 0;
    for line in text.split_inclusive('\n') {
        out.push((at, line));
        at += line.len();
    }
    out
}

fn splice(text: &str, (a, b): (usize, usize), with: &str) -> String {
    format!("{}{with}{}", &text[..a], &text[b..])
}

/// One random mutation of a TOML text.
fn mutate_toml(text: &str, rng: &mut Rng) -> String {
    let nums = numbers(text);
    let strs = strings(text);
    match rng.below(9) {
        // An extreme or non-finite number.
        0..=2 if !nums.is_empty() => splice(text, *rng.pick(&nums), rng.pick::<&str>(EXTREMES)),
        // A number of the wrong type.
        3 if !nums.is_empty() => {
            let with = *rng.pick(&["\"fast\"", "true", "[]", "{}", "[1.0, 2.0]"]);
            splice(text, *rng.pick(&nums), with)
        }
        // A string of the wrong type or an unknown name.
        4 if !strs.is_empty() => {
            let with = *rng.pick(&["1.0", "\"\"", "\"no_such_thing\"", "[\"a\"]"]);
            splice(text, *rng.pick(&strs), with)
        }
        // A key deleted (its whole line).
        5 => {
            let lines: Vec<_> = line_offsets(text)
                .into_iter()
                .filter(|(_, l)| l.contains(" = ") && !l.trim_start().starts_with('#'))
                .collect();
            if lines.is_empty() {
                return text.to_string();
            }
            let (at, l) = *rng.pick(&lines);
            splice(text, (at, at + l.len()), "")
        }
        // Extra or huge array elements after a number inside an array.
        6 if !nums.is_empty() => {
            let (_, b) = *rng.pick(&nums);
            let extra = if rng.below(2) == 0 {
                ", 100.0, -7.0".to_string()
            } else {
                ", 1.0".repeat(2000)
            };
            if text[b..].trim_start().starts_with([',', ']']) {
                splice(text, (b, b), &extra)
            } else {
                text.to_string()
            }
        }
        // Truncated at a character boundary.
        7 => {
            let mut cut = rng.below(text.len());
            while !text.is_char_boundary(cut) {
                cut -= 1;
            }
            text[..cut].to_string()
        }
        // Two mutations.
        8 => {
            let once = mutate_toml(text, rng);
            mutate_toml(&once, rng)
        }
        // A case that does not apply to this text (no numbers, no strings).
        _ => text.to_string(),
    }
}

/// JSON pointers of every node of `v`.
fn pointers(v: &serde_json::Value, at: String, out: &mut Vec<String>) {
    match v {
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                let p = format!("{at}/{k}");
                out.push(p.clone());
                pointers(x, p, out);
            }
        }
        serde_json::Value::Array(a) => {
            // Long arrays: a few elements are enough.
            for (k, x) in a.iter().enumerate().take(3) {
                let p = format!("{at}/{k}");
                out.push(p.clone());
                pointers(x, p, out);
            }
        }
        _ => {}
    }
}

/// One random mutation of a result's JSON text.
fn mutate_json(text: &str, rng: &mut Rng) -> String {
    let mut v: serde_json::Value = serde_json::from_str(text).unwrap();
    let mut ps = Vec::new();
    pointers(&v, String::new(), &mut ps);
    if rng.below(10) == 0 || ps.is_empty() {
        let mut cut = rng.below(text.len());
        while !text.is_char_boundary(cut) {
            cut -= 1;
        }
        return text[..cut].to_string();
    }
    let p = rng.pick(&ps).clone();
    let choice = rng.below(6);
    if choice == 0 {
        // Delete the field or element.
        let (parent, key) = p.rsplit_once('/').unwrap();
        match v.pointer_mut(parent) {
            Some(serde_json::Value::Object(m)) => {
                m.remove(key);
            }
            Some(serde_json::Value::Array(a)) => {
                a.remove(key.parse::<usize>().unwrap());
            }
            _ => {}
        }
    } else if let Some(node) = v.pointer_mut(&p) {
        *node = match choice {
            1 | 2 => {
                let n = *rng.pick(&[
                    1e308,
                    -1e308,
                    1e12,
                    -1.0,
                    0.0,
                    1e-308,
                    4294967296.0,
                    1.8e19,
                    0.5,
                ]);
                serde_json::json!(n)
            }
            3 => serde_json::Value::Null,
            4 => rng
                .pick(&[
                    serde_json::json!("x"),
                    serde_json::json!([]),
                    serde_json::json!({}),
                    serde_json::json!(true),
                ])
                .clone(),
            _ => match node {
                serde_json::Value::Array(a) if !a.is_empty() => {
                    let first = a[0].clone();
                    serde_json::Value::Array(std::iter::repeat_n(first, a.len() * 3 + 7).collect())
                }
                _ => serde_json::json!(1e12),
            },
        };
    }
    serde_json::to_string(&v).unwrap()
}

/// Runs `whirl ARGS` with the time limit; a run past it is interrupted (SIGINT) and must then
/// end within the limit again. Returns (exit code, stderr, interrupted).
fn whirl(args: &[&std::ffi::OsStr]) -> (Option<i32>, String, bool) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_whirl"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut err = child.stderr.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut err, &mut s).ok();
        s
    });
    let t0 = Instant::now();
    let mut interrupted = false;
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if t0.elapsed() > LIMIT && !interrupted {
            // SAFETY: sends SIGINT to our own child.
            unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) };
            interrupted = true;
        }
        if t0.elapsed() > 2 * LIMIT {
            child.kill().ok();
            let _ = child.wait();
            let mut input = std::fs::read_to_string(args[1]).unwrap_or_default();
            input.truncate(prefix(&input, 3000).len());
            panic!(
                "whirl {args:?} hung: still running {LIMIT:?} after SIGINT\n--- input ---\n{input}"
            );
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let stderr = reader.join().unwrap();
    use std::os::unix::process::ExitStatusExt;
    if let Some(sig) = status.signal() {
        panic!("whirl {args:?} died by signal {sig}: {stderr}");
    }
    (status.code(), stderr, interrupted)
}

/// The first `n` bytes of `s` or fewer, ending on a character boundary (for messages).
fn prefix(s: &str, n: usize) -> &str {
    let mut end = n.min(s.len());
    while !s.is_char_boundary(end) {
        end -= 1;
    }
    &s[..end]
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The bundled studies, with their relative `file = "…"` paths made absolute.
fn bundled_studies() -> Vec<(String, String)> {
    let mut v: Vec<_> = std::fs::read_dir(root().join("studies"))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    v.sort();
    v.iter()
        .map(|p| {
            let text = std::fs::read_to_string(p)
                .unwrap()
                .replace("\"../tests/", &format!("\"{}/tests/", root().display()));
            (p.file_stem().unwrap().to_string_lossy().into_owned(), text)
        })
        .collect()
}

/// Studies that run in well under a second: mutations accepted by `check` are also run.
const FAST: &[&str] = &[
    "duffing_frf",
    "contact_frf",
    "two_disk_rotor",
    "tapered_rotor",
    "internally_damped_shaft_exact",
];

/// What every case must satisfy, given the process's outcome.
fn judge(
    case: &str,
    text: &str,
    files: &[&Path],
    out: Option<&Path>,
    (code, err, interrupted): (Option<i32>, String, bool),
) {
    let show = || {
        format!(
            "{case}\n--- input ---\n{}\n--- stderr ---\n{err}",
            prefix(text, 3000)
        )
    };
    assert!(!err.contains("panicked"), "panic: {}", show());
    match code {
        Some(0) => {}
        Some(2) => {
            let located = files
                .iter()
                .any(|f| err.starts_with(&format!("{}:", f.display())))
                || err.contains("at `");
            assert!(located, "exit 2 without a location: {}", show());
            if let Some(o) = out {
                assert!(
                    !o.join("summary.json").exists(),
                    "exit 2 wrote output: {}",
                    show()
                );
            }
        }
        Some(1) => {
            let o = out.unwrap_or_else(|| panic!("exit 1 from check/plot: {}", show()));
            let s: serde_json::Value = serde_json::from_str(
                &std::fs::read_to_string(o.join("summary.json"))
                    .unwrap_or_else(|_| panic!("exit 1 without summary.json: {}", show())),
            )
            .unwrap();
            let failed = s["analyses"]
                .as_array()
                .unwrap()
                .iter()
                .any(|a| a["status"] != "success");
            assert!(failed, "exit 1 with every analysis successful: {}", show());
        }
        Some(130) if interrupted => {}
        other => panic!("exit {other:?}: {}", show()),
    }
}

#[test]
fn mutated_studies_and_ross_files() {
    let mut rng = Rng(seed());
    let tmp = tempfile::tempdir().unwrap();
    let mut cases = 0;
    let mut runs = 0;
    for (name, text) in bundled_studies() {
        let mut ran = 0;
        for k in 0..CHECKS_PER_STUDY * scale() {
            let dir = tmp.path().join(format!("{name}_{k}"));
            std::fs::create_dir(&dir).unwrap();
            let file = dir.join("study.toml");
            let mutated = mutate_toml(&text, &mut rng);
            std::fs::write(&file, &mutated).unwrap();
            let r = whirl(&["check".as_ref(), file.as_os_str()]);
            let accepted = r.0 == Some(0);
            judge(&format!("check {name} #{k}"), &mutated, &[&file], None, r);
            cases += 1;
            if accepted && FAST.contains(&name.as_str()) && ran < RUNS_PER_STUDY * scale() {
                ran += 1;
                let out = dir.join("o");
                let r = whirl(&[
                    "run".as_ref(),
                    file.as_os_str(),
                    "--out".as_ref(),
                    out.as_os_str(),
                ]);
                judge(
                    &format!("run {name} #{k}"),
                    &mutated,
                    &[&file],
                    Some(&out),
                    r,
                );
                runs += 1;
            }
        }
    }
    // ROSS files, read through a study that names them.
    let ross = root().join("tests/data/ross");
    let mut files: Vec<_> = std::fs::read_dir(&ross)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        let name = f.file_stem().unwrap().to_string_lossy().into_owned();
        for k in 0..CHECKS_PER_STUDY * scale() {
            let dir = tmp.path().join(format!("ross_{name}_{k}"));
            std::fs::create_dir(&dir).unwrap();
            let rotor = dir.join("rotor.toml");
            let mutated = mutate_toml(&text, &mut rng);
            std::fs::write(&rotor, &mutated).unwrap();
            let study = dir.join("study.toml");
            std::fs::write(
                &study,
                "name = \"r\"\n[model]\nkind = \"ross\"\nfile = \"rotor.toml\"\n\n[[analysis]]\nname = \"modal\"\nkind = \"modal\"\nspeed = 100.0\nmodes = 4\n",
            )
            .unwrap();
            let r = whirl(&["check".as_ref(), study.as_os_str()]);
            judge(
                &format!("ross {name} #{k}"),
                &mutated,
                &[&study, &rotor],
                None,
                r,
            );
            cases += 1;
        }
    }
    eprintln!(
        "fuzz: {cases} study/ROSS cases checked, {runs} run (seed {:#x})",
        seed()
    );
    assert!(runs > 0 && cases > 0);
}

/// A small study with one analysis of every time-domain and harmonic-balance kind, for results
/// to mutate (the rotor kinds come from two_disk_rotor and asymmetric_shaft_map).
const ZOO: &str = r#"name = "zoo"
[model]
kind = "duffing"
damping = 0.3
stiffness = -1.0
cubic = 1.0
force = 0.25

[[analysis]]
name = "frf"
kind = "frf"
harmonics = 3
omega = [0.8, 1.6]

[[analysis]]
name = "continuation"
kind = "continuation"
parameter = "force"
range = [0.2, 0.3]
omega = 1.2
harmonics = 3

[[analysis]]
name = "shooting"
kind = "shooting"
parameter = "force"
range = [0.20, 0.29]
omega = 1.2
initial_state = [1.0, 0.0]
continuation = { step = 0.01, step_max = 0.02 }

[[analysis]]
name = "diagram"
kind = "bifurcation_diagram"
parameter = "force"
range = [0.20, 0.40]
omega = 1.2
values = 6
transient_periods = 20
points = 8
initial_state = [1.0, 0.0]
overlay = "shooting"

[[analysis]]
name = "series"
kind = "time_series"
omega = 1.2
initial_state = [1.0, 0.0]

[[analysis]]
name = "phase"
kind = "phase_portrait"
omega = 1.2
initial_state = [1.0, 0.0]

[[analysis]]
name = "orbit"
kind = "orbit"
omega = 1.2
initial_state = [1.0, 0.0]

[[analysis]]
name = "section"
kind = "poincare_map"
omega = 1.2
samples = 40
initial_state = [1.0, 0.0]

[[analysis]]
name = "spectrum"
kind = "spectrum"
omega = 1.2
initial_state = [1.0, 0.0]

[[analysis]]
name = "lyapunov"
kind = "lyapunov"
omega = 1.2
initial_state = [1.0, 0.0]
"#;

#[test]
fn mutated_results() {
    let tmp = tempfile::tempdir().unwrap();
    let zoo = tmp.path().join("zoo.toml");
    std::fs::write(&zoo, ZOO).unwrap();
    let mut sources = vec![(zoo, tmp.path().join("zoo"))];
    for s in [
        "two_disk_rotor",
        "asymmetric_shaft_map",
        "duffing_cusp",
        "internal_damping_instability",
        "two_dof_manifold",
    ] {
        sources.push((root().join(format!("studies/{s}.toml")), tmp.path().join(s)));
    }
    let mut results = Vec::new();
    for (study, out) in &sources {
        let r = whirl(&[
            "run".as_ref(),
            study.as_os_str(),
            "--out".as_ref(),
            out.as_os_str(),
        ]);
        assert_eq!(r.0, Some(0), "{}: {}", study.display(), r.1);
        for e in std::fs::read_dir(out).unwrap().flatten() {
            let p = e.path();
            if p.extension().is_some_and(|x| x == "json")
                && p.file_name().unwrap() != "summary.json"
            {
                results.push(p);
            }
        }
    }
    results.sort();
    let mut kinds = std::collections::BTreeSet::new();
    let mut rng = Rng(seed() ^ 0x7e57);
    let mut cases = 0;
    for (n, r) in results.iter().enumerate() {
        let text = std::fs::read_to_string(r).unwrap();
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        kinds.insert(v["kind"].as_str().unwrap().to_string());
        for k in 0..PLOTS_PER_RESULT * scale() {
            let dir = tmp.path().join(format!(
                "plot{n}_{}_{k}",
                r.file_stem().unwrap().to_string_lossy()
            ));
            std::fs::create_dir(&dir).unwrap();
            let file = dir.join("edited.json");
            let mutated = mutate_json(&text, &mut rng);
            std::fs::write(&file, &mutated).unwrap();
            let res = whirl(&["plot".as_ref(), file.as_os_str()]);
            let code = res.0;
            judge(
                &format!("plot {} #{k}", r.display()),
                &mutated,
                &[&file],
                None,
                res,
            );
            if code == Some(2) {
                assert!(!dir.join("edited.svg").exists() && !dir.join("edited.png").exists());
            }
            cases += 1;
        }
    }
    eprintln!(
        "fuzz: {cases} result cases over {} kinds (seed {:#x})",
        kinds.len(),
        seed() ^ 0x7e57
    );
    // Every kind but the period-doubling cascade (its study takes seconds; its result's
    // round trip is checked by tests/cli.rs).
    assert!(kinds.len() >= 17, "{kinds:?}");
}
