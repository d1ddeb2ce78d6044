//! Where kestrel's tests find third-party robot files.
//!
//! The repository ships only files kestrel wrote itself. Tests over published robot
//! descriptions (the real-world URDF corpus, MuJoCo Menagerie MJCF files) read them from one
//! directory named by [`VAR`] (`KESTREL_TEST_DATA`, an absolute path), laid out as
//!
//! ```text
//! $KESTREL_TEST_DATA/urdf-corpus/unitree_a1.urdf
//! $KESTREL_TEST_DATA/mjcf-corpus/go1.xml
//! ```
//!
//! Where the variable is unset, [`file`] prints one line saying which test was skipped and
//! how to run it, and the test returns early; where [`REQUIRE_VAR`] is set as well (CI sets
//! both), a missing directory or file fails the test instead, so that nothing is skipped
//! unnoticed.
//!
//! ```
//! // In a test: skip (saying so) unless the corpus is there.
//! let Some(a1) = kestrel_test_data::file("urdf-corpus/unitree_a1.urdf") else {
//!     return;
//! };
//! assert!(a1.ends_with("unitree_a1.urdf"));
//! ```

use std::io::Write;
use std::path::{Path, PathBuf};

/// The environment variable naming the test-data directory.
pub const VAR: &str = "KESTREL_TEST_DATA";

/// Set (to anything non-empty) to make every test-data test required: a missing directory or
/// file fails the test instead of skipping it.
pub const REQUIRE_VAR: &str = "KESTREL_REQUIRE_TEST_DATA";

/// The path of `relative` inside the test-data directory, or `None` (after printing one line
/// that names the skipped test) when [`VAR`] is unset.
///
/// # Panics
/// When [`VAR`] is set but the file is not there, or when [`REQUIRE_VAR`] is set and [`VAR`]
/// is not: both are a broken test set-up, never a reason to skip.
pub fn file(relative: &str) -> Option<PathBuf> {
    let root = root(relative)?;
    Some(existing(&root, relative))
}

/// `root/relative`, which must exist: a test-data directory without it is a broken set-up.
fn existing(root: &Path, relative: &str) -> PathBuf {
    let path = root.join(relative);
    assert!(
        path.exists(),
        "{VAR}={} has no {relative} (expected the directory holding urdf-corpus/ and mjcf-corpus/)",
        root.display()
    );
    path
}

/// The paths of several files inside the test-data directory, or `None` (after printing one
/// line naming them all) when [`VAR`] is unset: for a test that goes over a list of files.
///
/// # Panics
/// As [`file`] does, for the first of them that is not there.
pub fn files(relative: &[&str]) -> Option<Vec<PathBuf>> {
    let needs = match relative {
        [one] => (*one).to_owned(),
        [first, rest @ ..] => format!("{first} and {} more files", rest.len()),
        [] => "no file".to_owned(),
    };
    let root = root(&needs)?;
    Some(relative.iter().map(|r| existing(&root, r)).collect())
}

/// The test-data directory itself, or `None` (after printing the skip line) when [`VAR`] is
/// unset; `needs` names what the caller reads from it, for that line.
///
/// # Panics
/// When [`VAR`] is a relative path, or when [`REQUIRE_VAR`] is set and [`VAR`] is not.
pub fn root(needs: &str) -> Option<PathBuf> {
    match std::env::var_os(VAR).filter(|v| !v.is_empty()) {
        Some(dir) => {
            // Cargo runs each test binary in its own package's directory, so a relative path
            // would name a different directory for each crate.
            let dir = PathBuf::from(dir);
            assert!(
                dir.is_absolute(),
                "{VAR}={} is relative: give an absolute path",
                dir.display()
            );
            Some(dir)
        }
        None => {
            let required = std::env::var_os(REQUIRE_VAR).is_some_and(|v| !v.is_empty());
            assert!(
                !required,
                "{REQUIRE_VAR} is set but {VAR} is not (the test needs {needs})"
            );
            skip(needs);
            None
        }
    }
}

/// Prints the one skip line ("the part that needs": a test that also checks the project's
/// own files runs those and skips only the rest). It goes to the process's standard error directly, not
/// through `eprintln!`, so that the test harness's output capture does not hide it.
fn skip(needs: &str) {
    let thread = std::thread::current();
    let test = thread.name().unwrap_or("a test");
    let _ = writeln!(
        std::io::stderr(),
        "skipped: {test}: the part that needs {needs} (set {VAR} to the directory holding urdf-corpus/ and mjcf-corpus/ to run it)"
    );
}

#[cfg(test)]
mod tests {
    // The variable is process-wide, so these tests only read it: whichever way CI or a user
    // set it, `file` must agree with it.
    use super::*;

    #[test]
    fn a_path_is_under_the_named_directory_when_set() {
        match std::env::var_os(VAR).filter(|v| !v.is_empty()) {
            Some(dir) => {
                let p = file("urdf-corpus/unitree_a1.urdf").expect("set, so not skipped");
                assert_eq!(p, PathBuf::from(dir).join("urdf-corpus/unitree_a1.urdf"));
            }
            None if std::env::var_os(REQUIRE_VAR).is_none() => {
                assert_eq!(file("urdf-corpus/unitree_a1.urdf"), None);
            }
            None => {}
        }
    }
}
