//! `walker lambda-study --shard K/N` and `--merge N` through the command line, on a study small
//! enough for a test: the merged CSV must be byte for byte the unsharded one.

use std::path::Path;
use std::process::Command;

/// The small study's flags: 2 λ × 2 seeds × 2 iterations of 300 steps, small networks.
const STUDY: &[&str] = &[
    "lambda-study",
    "--lambdas",
    "0.9,1",
    "--seeds",
    "2",
    "--iters",
    "2",
    "--eval-every",
    "2",
    "--batch",
    "300",
    "--hidden",
    "4",
    "--threads",
    "1",
];

fn walker(args: &[&str], out: &Path) -> String {
    let dir = out.to_str().expect("a UTF-8 path");
    let output = Command::new(env!("CARGO_BIN_EXE_walker"))
        .args(STUDY)
        .args(args)
        .args(["--out", dir, "--md", dir])
        .output()
        .expect("the walker binary runs");
    let text = String::from_utf8_lossy(&output.stdout).into_owned();
    assert!(
        output.status.success(),
        "walker {args:?}: {}\n{text}",
        String::from_utf8_lossy(&output.stderr)
    );
    text
}

#[test]
fn three_shards_merge_to_the_unsharded_csv_byte_for_byte() {
    let base = std::env::temp_dir().join(format!("gae-shards-{}", std::process::id()));
    let (whole, cut) = (base.join("whole"), base.join("cut"));
    for d in [&whole, &cut] {
        std::fs::create_dir_all(d).expect("a temporary folder");
    }
    walker(&[], &whole);
    for k in 0..3 {
        let said = walker(&["--shard", &format!("{k}/3")], &cut);
        assert!(said.contains(&format!("shard {k}/3")), "{said}");
    }
    // Before merging, only the parts exist; merging as if there had been four shards is refused
    // with the first part it cannot find.
    let csv = "walker-lambda-torque.csv";
    assert!(!cut.join(csv).exists());
    let missing = Command::new(env!("CARGO_BIN_EXE_walker"))
        .args(STUDY)
        .args([
            "--merge",
            "4",
            "--out",
            cut.to_str().unwrap(),
            "--md",
            cut.to_str().unwrap(),
        ])
        .output()
        .expect("runs");
    assert!(!missing.status.success());
    let why = String::from_utf8_lossy(&missing.stderr);
    assert!(why.contains("part 0 of 4"), "{why}");
    walker(&["--merge", "3"], &cut);
    let a = std::fs::read(whole.join(csv)).expect("the unsharded CSV");
    let b = std::fs::read(cut.join(csv)).expect("the merged CSV");
    assert!(a.len() > 100);
    assert!(a == b, "the merged CSV differs from the unsharded one");
    assert!(cut.join("walker-lambda-torque.svg").exists());
    let _ = std::fs::remove_dir_all(&base);
}
