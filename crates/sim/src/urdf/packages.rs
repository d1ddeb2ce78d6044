//! Where a `<mesh filename>` is on disk: `package://NAME/PATH` resolved the way ROS tools do,
//! `file://PATH`, and plain paths relative to the URDF file.
//!
//! A package `NAME` is looked for, in this order, and the first whose `PATH` exists wins:
//! 1. in each directory of [`LoadOptions::package_paths`](super::LoadOptions) (the config's
//!    `robot.package_paths`), then of `ROS_PACKAGE_PATH` (ROS 1's `rospack`): the directory
//!    itself if it is the package, its subdirectory `NAME` (Pinocchio's `package_dirs`), or a
//!    package found below it as `rospack` crawls (a directory whose `package.xml` names
//!    `NAME`; not below another package, nor where `CATKIN_IGNORE`, `COLCON_IGNORE` or
//!    `AMENT_IGNORE` says so);
//! 2. `share/NAME` in each prefix of `AMENT_PREFIX_PATH` (ROS 2's ament index);
//! 3. the directories above the URDF file, nearest first: one that is the package (named
//!    `NAME`, or its `package.xml` says so), or that holds `NAME` (a description package
//!    next to the one the URDF is in).

use std::collections::BTreeMap;
use std::ffi::OsStr;
use std::path::{Path, PathBuf};

/// How deep below a search directory the crawl for a `package.xml` goes.
const CRAWL_DEPTH: usize = 6;

/// Where packages are looked for, with the crawls already made.
pub(crate) struct PackageSearch {
    /// The URDF file's directory: relative mesh paths start here.
    urdf_dir: PathBuf,
    /// `package_paths`, then `ROS_PACKAGE_PATH`'s entries.
    search_dirs: Vec<PathBuf>,
    /// `AMENT_PREFIX_PATH`'s entries.
    ament_prefixes: Vec<PathBuf>,
    /// Packages found by crawling each search directory: name -> directories, in crawl order.
    crawled: BTreeMap<usize, BTreeMap<String, Vec<PathBuf>>>,
}

/// Why a mesh file was not found.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct NotFound(pub String);

impl PackageSearch {
    /// A search for the URDF at `file`, with the process environment's ROS variables.
    pub(crate) fn from_env(file: &Path, package_paths: &[PathBuf]) -> Self {
        Self::new(
            file,
            package_paths,
            std::env::var_os("ROS_PACKAGE_PATH").as_deref(),
            std::env::var_os("AMENT_PREFIX_PATH").as_deref(),
        )
    }

    /// A search for the URDF at `file` with the given `ROS_PACKAGE_PATH` and
    /// `AMENT_PREFIX_PATH` values (`:`-separated lists, as the environment holds them).
    pub(crate) fn new(
        file: &Path,
        package_paths: &[PathBuf],
        ros_package_path: Option<&OsStr>,
        ament_prefix_path: Option<&OsStr>,
    ) -> Self {
        let split = |v: Option<&OsStr>| -> Vec<PathBuf> {
            v.map(|v| std::env::split_paths(v).filter(|p| !p.as_os_str().is_empty()))
                .into_iter()
                .flatten()
                .collect()
        };
        let mut search_dirs = package_paths.to_vec();
        search_dirs.extend(split(ros_package_path));
        PackageSearch {
            urdf_dir: file.parent().map(Path::to_path_buf).unwrap_or_default(),
            search_dirs,
            ament_prefixes: split(ament_prefix_path),
            crawled: BTreeMap::new(),
        }
    }

    /// The file a `<mesh filename>` names, if it exists.
    pub(crate) fn resolve(&mut self, filename: &str) -> Result<PathBuf, NotFound> {
        if let Some(rest) = filename.strip_prefix("package://") {
            return self.in_package(rest);
        }
        let path = filename.strip_prefix("file://").unwrap_or(filename);
        if let Some((scheme, _)) = path.split_once("://") {
            return Err(NotFound(format!(
                "the scheme \"{scheme}://\" is not read (package://, file:// and paths are)"
            )));
        }
        let path = self.urdf_dir.join(path);
        if path.is_file() {
            Ok(path)
        } else {
            Err(NotFound(format!("no file {}", path.display())))
        }
    }

    /// `NAME/PATH` of a `package://` URI.
    fn in_package(&mut self, rest: &str) -> Result<PathBuf, NotFound> {
        let (name, path) = rest.split_once('/').unwrap_or((rest, ""));
        let candidates = self.package_dirs(name);
        if let Some(file) = candidates
            .iter()
            .map(|d| d.join(path))
            .find(|f| f.is_file())
        {
            return Ok(file);
        }
        let looked = if candidates.is_empty() {
            format!(
                "no package \"{name}\" in robot.package_paths, ROS_PACKAGE_PATH, AMENT_PREFIX_PATH or the directories above the URDF"
            )
        } else {
            let dirs: Vec<String> = candidates.iter().map(|d| d.display().to_string()).collect();
            format!("no \"{path}\" in package \"{name}\" at {}", dirs.join(", "))
        };
        Err(NotFound(looked))
    }

    /// Every directory that is package `name`, in the order they are tried.
    fn package_dirs(&mut self, name: &str) -> Vec<PathBuf> {
        let mut out = Vec::new();
        for i in 0..self.search_dirs.len() {
            let dir = self.search_dirs[i].clone();
            if is_package(&dir, name) {
                out.push(dir.clone());
            }
            if dir.join(name).is_dir() {
                out.push(dir.join(name));
            }
            let crawled = self.crawled.entry(i).or_insert_with(|| crawl(&dir));
            out.extend(crawled.get(name).into_iter().flatten().cloned());
        }
        for prefix in &self.ament_prefixes {
            let dir = prefix.join("share").join(name);
            if dir.is_dir() {
                out.push(dir);
            }
        }
        // The URDF's own directory as an absolute path, so that a relative one has ancestors.
        let urdf_dir = std::fs::canonicalize(&self.urdf_dir).unwrap_or(self.urdf_dir.clone());
        for dir in urdf_dir.ancestors() {
            if is_package(dir, name) {
                out.push(dir.to_path_buf());
            }
            if dir.join(name).is_dir() {
                out.push(dir.join(name));
            }
        }
        out.dedup();
        out
    }
}

/// Whether `dir` is package `name`: named so, or its `package.xml` says so.
fn is_package(dir: &Path, name: &str) -> bool {
    dir.file_name().is_some_and(|n| n == name) || manifest_name(dir).is_some_and(|n| n == name)
}

/// The `<name>` a directory's `package.xml` gives, if it has one that parses.
fn manifest_name(dir: &Path) -> Option<String> {
    let text = std::fs::read_to_string(dir.join("package.xml")).ok()?;
    let doc = roxmltree::Document::parse(&text).ok()?;
    let name = doc
        .root_element()
        .children()
        .find(|n| n.has_tag_name("name"))?;
    Some(name.text()?.trim().to_owned())
}

/// The packages below `root` as `rospack` finds them: name -> directories, in sorted
/// directory order.
fn crawl(root: &Path) -> BTreeMap<String, Vec<PathBuf>> {
    let mut found: BTreeMap<String, Vec<PathBuf>> = BTreeMap::new();
    let mut stack = vec![(root.to_path_buf(), 0)];
    while let Some((dir, depth)) = stack.pop() {
        if let Some(name) = manifest_name(&dir) {
            found.entry(name).or_default().push(dir);
            continue;
        }
        let ignored = ["CATKIN_IGNORE", "COLCON_IGNORE", "AMENT_IGNORE"];
        if depth >= CRAWL_DEPTH || ignored.iter().any(|f| dir.join(f).exists()) {
            continue;
        }
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        let mut subdirs: Vec<PathBuf> = entries
            .filter_map(Result::ok)
            .filter(|e| !e.file_name().to_string_lossy().starts_with('.'))
            .map(|e| e.path())
            .filter(|p| p.is_dir())
            .collect();
        // Reversed onto the stack, so that they are visited in sorted order.
        subdirs.sort();
        stack.extend(subdirs.into_iter().rev().map(|d| (d, depth + 1)));
    }
    found
}

#[cfg(test)]
mod tests {
    use super::*;

    fn touch(path: &Path, text: &str) {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, text).unwrap();
    }

    fn manifest(name: &str) -> String {
        format!("<?xml version=\"1.0\"?><package format=\"2\"><name>{name}</name></package>")
    }

    #[test]
    fn a_package_uri_resolves_through_ros_package_path_by_its_manifest_name() {
        // The package's directory is not named as the package: only a crawl that reads
        // package.xml finds it, as rospack does.
        let ws = tempfile::tempdir().unwrap();
        let src = ws.path().join("src");
        touch(
            &src.join("robots/dog_desc_v2/package.xml"),
            &manifest("dog_description"),
        );
        touch(
            &src.join("robots/dog_desc_v2/meshes/leg.stl"),
            "solid x\nendsolid x\n",
        );
        let urdf = tempfile::tempdir().unwrap();
        let file = urdf.path().join("dog.urdf");
        let mut search = PackageSearch::new(&file, &[], Some(src.as_os_str()), None);
        let got = search.resolve("package://dog_description/meshes/leg.stl");
        assert_eq!(got, Ok(src.join("robots/dog_desc_v2/meshes/leg.stl")));
    }

    #[test]
    fn configured_package_paths_come_before_ros_package_path() {
        let a = tempfile::tempdir().unwrap();
        let b = tempfile::tempdir().unwrap();
        touch(&a.path().join("dog/meshes/leg.stl"), "a");
        touch(&b.path().join("dog/meshes/leg.stl"), "b");
        let file = Path::new("robot.urdf");
        let mut search = PackageSearch::new(
            file,
            &[a.path().to_path_buf()],
            Some(b.path().as_os_str()),
            None,
        );
        assert_eq!(
            search.resolve("package://dog/meshes/leg.stl"),
            Ok(a.path().join("dog/meshes/leg.stl"))
        );
    }

    #[test]
    fn a_package_uri_resolves_from_the_directories_above_the_urdf() {
        // The usual layout of a downloaded description: dog_description/urdf/dog.urdf and
        // dog_description/meshes/, with no ROS environment at all.
        let dir = tempfile::tempdir().unwrap();
        let pkg = dir.path().join("dog_description");
        touch(&pkg.join("meshes/trunk.stl"), "x");
        let file = pkg.join("urdf/dog.urdf");
        touch(&file, "<robot/>");
        let mut search = PackageSearch::new(&file, &[], None, None);
        assert_eq!(
            search.resolve("package://dog_description/meshes/trunk.stl"),
            Ok(pkg.join("meshes/trunk.stl"))
        );
        // A sibling package next to the URDF's.
        touch(&dir.path().join("dog_meshes/feet/foot.stl"), "x");
        assert_eq!(
            search.resolve("package://dog_meshes/feet/foot.stl"),
            Ok(dir.path().join("dog_meshes/feet/foot.stl"))
        );
    }

    #[test]
    fn ament_prefixes_hold_packages_under_share() {
        let prefix = tempfile::tempdir().unwrap();
        touch(&prefix.path().join("share/dog/meshes/leg.obj"), "x");
        let mut search = PackageSearch::new(
            Path::new("r.urdf"),
            &[],
            None,
            Some(prefix.path().as_os_str()),
        );
        assert_eq!(
            search.resolve("package://dog/meshes/leg.obj"),
            Ok(prefix.path().join("share/dog/meshes/leg.obj"))
        );
    }

    #[test]
    fn plain_and_file_paths_are_relative_to_the_urdf_and_misses_say_where_they_looked() {
        let dir = tempfile::tempdir().unwrap();
        touch(&dir.path().join("meshes/a.stl"), "x");
        let file = dir.path().join("r.urdf");
        let mut search = PackageSearch::new(&file, &[], None, None);
        assert_eq!(
            search.resolve("meshes/a.stl"),
            Ok(dir.path().join("meshes/a.stl"))
        );
        let absolute = format!("file://{}", dir.path().join("meshes/a.stl").display());
        assert_eq!(
            search.resolve(&absolute),
            Ok(dir.path().join("meshes/a.stl"))
        );
        let NotFound(why) = search.resolve("package://nowhere/a.stl").unwrap_err();
        assert!(why.contains("no package \"nowhere\""), "{why}");
        let NotFound(why) = search.resolve("model://dog/a.stl").unwrap_err();
        assert!(why.contains("model://"), "{why}");
    }

    #[test]
    fn the_crawl_skips_ignored_trees_and_does_not_enter_packages() {
        let root = tempfile::tempdir().unwrap();
        touch(&root.path().join("ignored/CATKIN_IGNORE"), "");
        touch(
            &root.path().join("ignored/dog/package.xml"),
            &manifest("dog"),
        );
        touch(&root.path().join("outer/package.xml"), &manifest("outer"));
        touch(
            &root.path().join("outer/inner/package.xml"),
            &manifest("dog"),
        );
        let found = crawl(root.path());
        assert_eq!(found.keys().collect::<Vec<_>>(), ["outer"]);
    }
}
