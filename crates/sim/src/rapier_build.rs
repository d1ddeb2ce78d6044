//! Which rapier3d this build links: crates.io's, or the repository's `vendor/rapier3d` with
//! kestrel's multibody patch.
//!
//! The two give the same results to the bit; the patched one takes about half the
//! instructions per quadruped step. A workspace that depends on kestrel's crates from outside
//! this repository gets crates.io's rapier3d unless it applies the patch itself, so a binary
//! says which it was built with (`kestrel inspect`).
//!
//! The answer is read from the linked rapier3d itself (`rapier3d::VERSION`, its
//! `CARGO_PKG_VERSION`), not from any setting of kestrel's: the vendored manifest's version
//! carries the build metadata [`PATCH_BUILD_METADATA`], which no rapier3d from crates.io can
//! carry (crates.io refuses a version that differs from a published one only in its build
//! metadata). So the report cannot say "patched" for an unpatched rapier, and it compiles
//! against any rapier3d 0.36.

use std::fmt;

use serde::Serialize;

/// The build metadata (after `+`) of the vendored rapier3d's version, `0.36.1+` this.
pub const PATCH_BUILD_METADATA: &str = "kestrel-multibody-patch";

/// The rapier3d a binary was built with.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct RapierBuild {
    /// Its version as its manifest spells it, build metadata included
    /// (`0.36.1+kestrel-multibody-patch` for the vendored one, `0.36.1` from crates.io).
    pub version: String,
    /// Whether it carries kestrel's multibody patch (`vendor/rapier3d/PATCHES.md`).
    pub multibody_patch: bool,
}

impl RapierBuild {
    /// The rapier3d this crate was compiled against.
    pub fn linked() -> Self {
        Self::from_version(rapier3d::VERSION)
    }

    /// What a rapier3d of package version `version` is.
    pub fn from_version(version: &str) -> Self {
        let metadata = version.split_once('+').map(|(_, metadata)| metadata);
        Self {
            version: version.to_owned(),
            multibody_patch: metadata == Some(PATCH_BUILD_METADATA),
        }
    }

    /// The version without its build metadata (`0.36.1`).
    pub fn release(&self) -> &str {
        self.version
            .split_once('+')
            .map_or(&self.version, |(release, _)| release)
    }
}

/// "rapier3d 0.36.1 with kestrel's multibody patch", or "rapier3d 0.36.1 without kestrel's
/// multibody patch" (crates.io's, or another build whose version says otherwise, shown whole).
impl fmt::Display for RapierBuild {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.multibody_patch {
            write!(
                f,
                "rapier3d {} with kestrel's multibody patch",
                self.release()
            )
        } else {
            write!(
                f,
                "rapier3d {} without kestrel's multibody patch",
                self.version
            )
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_the_vendored_build_metadata_means_the_patch() {
        let vendored = RapierBuild::from_version("0.36.1+kestrel-multibody-patch");
        assert!(vendored.multibody_patch);
        assert_eq!(vendored.release(), "0.36.1");
        assert_eq!(
            vendored.to_string(),
            "rapier3d 0.36.1 with kestrel's multibody patch"
        );

        let upstream = RapierBuild::from_version("0.36.1");
        assert!(!upstream.multibody_patch);
        assert_eq!(
            upstream.to_string(),
            "rapier3d 0.36.1 without kestrel's multibody patch"
        );

        // Some other build's metadata is shown, and is not taken for kestrel's patch.
        let other = RapierBuild::from_version("0.36.1+kestrel-multibody-patch-v2");
        assert!(!other.multibody_patch);
        assert_eq!(
            other.to_string(),
            "rapier3d 0.36.1+kestrel-multibody-patch-v2 without kestrel's multibody patch"
        );
    }
}
