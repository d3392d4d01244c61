//! The README's commands, run as a newcomer would type them: every line of
//! its `sh` blocks, in a fresh folder that sees the repository's `tests/`
//! (the scenario files), with `cargo run -p granmpm-cli --` standing for
//! the `granmpm` command this test builds. The two commands of its top
//! (`cargo xtask validate`, `cargo test --workspace`) are what CI runs: this
//! test checks that `.ci/run` runs them as written. Its Rust block is a
//! doctest of granmpm-solver.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The commands of the README's `sh` blocks, a line continued by `\` joined
/// to the next.
fn commands(readme: &str) -> Vec<String> {
    let mut commands = Vec::new();
    let mut in_sh = false;
    let mut pending = String::new();
    for line in readme.lines() {
        if line.starts_with("```") {
            in_sh = line == "```sh";
            continue;
        }
        if !in_sh || line.trim().is_empty() || line.trim_start().starts_with('#') {
            continue;
        }
        match line.strip_suffix('\\') {
            Some(head) => pending.push_str(head),
            None => {
                pending.push_str(line);
                commands.push(std::mem::take(&mut pending));
            }
        }
    }
    commands
}

/// Run `command` with `sh` in `dir`; panic with its output if it fails.
fn sh(command: &str, dir: &Path) -> String {
    let output = Command::new("sh")
        .arg("-c")
        .arg(command)
        .current_dir(dir)
        .output()
        .unwrap();
    let (stdout, stderr) = (
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr),
    );
    assert!(
        output.status.success(),
        "the README's `{command}` failed ({}):\n{stdout}\n{stderr}",
        output.status
    );
    stdout.into_owned()
}

/// The title of a map granmpm wrote (its first text element).
fn title(svg: &str) -> &str {
    let text = &svg[svg.find("<text").expect("a title")..];
    let text = &text[text.find('>').unwrap() + 1..];
    text[..text.find("</text>").unwrap()].trim()
}

#[cfg(unix)]
#[test]
fn the_readmes_commands_work_as_written() {
    let root = root();
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let ci = std::fs::read_to_string(root.join(".ci/run")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    std::os::unix::fs::symlink(root.join("tests"), dir.path().join("tests")).unwrap();
    let granmpm = env!("CARGO_BIN_EXE_granmpm");
    let commands = commands(&readme);
    assert!(commands.len() >= 6, "{commands:?}");
    let mut ran = Vec::new();
    for command in &commands {
        let command = command.split(" # ").next().unwrap().trim();
        if command == "cargo xtask validate" || command == "cargo test --workspace" {
            assert!(
                ci.lines().any(|l| l.trim() == command),
                "the README's `{command}` is not run by .ci/run as written"
            );
            continue;
        }
        let local = command.replace("cargo run -p granmpm-cli --", granmpm);
        assert!(
            !local.contains("cargo "),
            "the README's `{command}` is neither CI's nor granmpm's: this test cannot run it"
        );
        ran.push((command.to_string(), sh(&local, dir.path())));
    }
    // What the prose says the commands give.
    let plots = dir.path().join("collapse/plots");
    for file in ["movie-phase.svg", "movie-speed.svg", "movie-field.svg"] {
        assert!(plots.join(file).is_file(), "no collapse/plots/{file}");
    }
    let square = std::fs::read_to_string(dir.path().join("square.toml")).unwrap();
    assert!(
        square.contains("\nupper = [0.1, 0.1]\n") && square.contains("\nvariant = \"mpm\"\n"),
        "the README's sed no longer changes the column:\n{square}"
    );
    let check = &ran
        .iter()
        .find(|(c, _)| c.contains(" check square.toml"))
        .expect("the README checks square.toml")
        .1;
    assert!(check.contains("mpm"), "{check}");
    // The README's picture is the collapse's middle map coloured by phase:
    // the same step and time as the one these commands drew.
    let picture = std::fs::read_to_string(root.join("docs/images/collapse.svg")).unwrap();
    let want = title(&picture);
    let step = want
        .strip_prefix("Step ")
        .and_then(|t| t.split(',').next())
        .expect("the picture's title names its step");
    let drawn = std::fs::read_to_string(
        plots.join(format!("phase-{:08}.svg", step.parse::<u64>().unwrap())),
    )
    .unwrap_or_else(|e| panic!("the commands drew no phase map at the picture's step {step}: {e}"));
    let (want, got) = (
        want.split(':').next().unwrap(),
        title(&drawn).split(':').next().unwrap(),
    );
    assert_eq!(
        want, got,
        "the README's picture and the map its commands draw"
    );
    assert!(
        readme.contains("t = 0.43 s"),
        "the caption's time is the picture's ({want})"
    );
    assert!(want.contains("t = 0.43"), "{want}");
}
