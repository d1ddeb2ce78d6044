//! The book's "Use as a library" program (docs/src/library.md) compiles and runs from a new
//! crate that depends on the three crates by path.

use std::path::Path;
use std::process::Command;

/// The first ```rust block after the "# Use as a library" heading.
fn readme_program(readme: &str) -> String {
    let section = readme
        .split("# Use as a library")
        .nth(1)
        .expect("docs/src/library.md has a \"Use as a library\" heading");
    let start = section.find("```rust\n").expect("a rust block") + "```rust\n".len();
    let end = start + section[start..].find("\n```").expect("the block ends");
    section[start..end].to_owned()
}

#[test]
fn readme_library_example_builds_and_runs_in_a_new_crate() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let program =
        readme_program(&std::fs::read_to_string(root.join("docs/src/library.md")).unwrap());
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    std::fs::create_dir_all(dir.join("src")).unwrap();
    let crate_path = |name: &str| root.join("crates").join(name).display().to_string();
    std::fs::write(
        dir.join("Cargo.toml"),
        format!(
            "[package]\nname = \"my-hover-tuner\"\nversion = \"0.1.0\"\nedition = \"2024\"\n\n\
             [dependencies]\n\
             kestrel-config = {{ path = \"{}\" }}\n\
             kestrel-sim = {{ path = \"{}\" }}\n\
             kestrel-policies = {{ path = \"{}\" }}\n\
             kestrel-optim = {{ path = \"{}\" }}\n\n\
             [workspace]\n\n\
             # kestrel's patched rapier and mjcf-rs, as the book tells a crate of its own to\n\
             # use them (offline, crates.io's copies may not be in the registry cache).\n\
             [patch.crates-io]\nrapier3d = {{ path = \"{}\" }}\nmjcf-rs = {{ path = \"{}\" }}\n\n\
             # Simulation needs optimisation; this matches kestrel's own test profile so the\n\
             # dependencies already built for kestrel's tests are reused.\n\
             [profile.dev]\nopt-level = 3\n",
            crate_path("config"),
            crate_path("sim"),
            crate_path("policies"),
            crate_path("optim"),
            root.join("vendor/rapier3d").display(),
            root.join("vendor/mjcf-rs").display()
        ),
    )
    .unwrap();
    std::fs::write(dir.join("src/main.rs"), program).unwrap();
    // The same versions as kestrel itself, from the local registry cache.
    std::fs::copy(root.join("Cargo.lock"), dir.join("Cargo.lock")).unwrap();
    let target = std::env::var("CARGO_TARGET_DIR")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|_| root.join("target"));
    let out = Command::new(env!("CARGO"))
        .args(["run", "--offline", "--quiet"])
        .current_dir(dir)
        .env("CARGO_TARGET_DIR", target.join("readme-example"))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("held-out mean return"), "{stdout}");
}
