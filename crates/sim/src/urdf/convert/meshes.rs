//! `<mesh>` collision geometry: the file found ([`PackageSearch`]), read through
//! rapier3d-meshloader (STL, Wavefront OBJ, COLLADA `.dae` by mesh-loader) and made convex.
//!
//! Each mesh in a file becomes its convex hull, as MuJoCo does with every collision mesh and
//! PyBullet with a URDF's by default: contact with a hull is as cheap as with a primitive and
//! stable under the quadruped's few solver iterations, and the hull keeps the part's extent
//! and mass distribution to within its concavities. A robot part's collision mesh is nearly
//! convex already (a trunk, a thigh shell, a foot); a convex decomposition (V-HACD) would cost
//! seconds per part at every load for concavities the simulation does not touch (only the
//! base and the feet are in the contact model). A COLLADA file's `<unit>` and node transforms
//! are applied; its `up_axis` is not (mesh-loader ignores it, as RViz does).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use rapier3d::geometry::MeshConverter;
use rapier3d::math::{Real, Vector};
use rapier3d::parry::shape::{ConvexPolyhedron, Shape};
use rapier3d_meshloader::load_from_raw_mesh;
use rapier3d_meshloader::mesh_loader::{Loader, Mesh};

use super::super::packages::{NotFound, PackageSearch};

/// A mesh file's convex hulls, one per mesh in it, or why it gives none.
type Hulls = Result<Vec<Arc<ConvexPolyhedron>>, MeshProblem>;

/// The mesh files of one URDF: where they are, and each read once.
pub(super) struct MeshFiles {
    search: PackageSearch,
    /// (file, scale bits) -> its hulls.
    read: BTreeMap<(PathBuf, [u32; 3]), Hulls>,
}

/// Why a mesh adds no collision shape.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum MeshProblem {
    /// The file is not there (as in most published descriptions, shipped without meshes):
    /// skipped with a warning.
    Missing(String),
    /// The file is there but is no mesh kestrel reads, or has no volume: skipped with a
    /// warning.
    Unusable(String),
    /// The file is there but does not parse: an error (a warning under repair).
    Corrupt(String),
}

/// The file extensions mesh-loader reads, lower case.
const READ_FORMATS: [&str; 3] = ["stl", "obj", "dae"];

impl MeshFiles {
    pub(super) fn new(search: PackageSearch) -> Self {
        MeshFiles {
            search,
            read: BTreeMap::new(),
        }
    }

    /// The convex hulls of the meshes in the file `filename` names, scaled by `scale`.
    pub(super) fn hulls(&mut self, filename: &str, scale: [f64; 3]) -> Hulls {
        let path = self
            .search
            .resolve(filename)
            .map_err(|NotFound(why)| MeshProblem::Missing(why))?;
        let scale = Vector::new(scale[0] as Real, scale[1] as Real, scale[2] as Real);
        let key = (path, scale.to_array().map(Real::to_bits));
        self.read
            .entry(key)
            .or_insert_with_key(|(path, _)| read_hulls(path, scale))
            .clone()
    }
}

/// Read the file at `path` and take each of its meshes' convex hull.
fn read_hulls(path: &Path, scale: Vector) -> Hulls {
    let shown = path.display();
    let extension = path
        .extension()
        .map(|e| e.to_string_lossy().to_lowercase())
        .unwrap_or_default();
    if !READ_FORMATS.contains(&extension.as_str()) {
        return Err(MeshProblem::Unusable(format!(
            "{shown}: the format \".{extension}\" is not read (STL, OBJ and COLLADA .dae are)"
        )));
    }
    // mesh-loader and parry's hull are run behind catch_unwind: a file that trips a bug in
    // either is refused as unreadable, never a panic.
    let scene = std::panic::catch_unwind(|| Loader::default().load(path))
        .unwrap_or_else(|_| Err(std::io::Error::other("the mesh parser failed on this file")))
        .map_err(|e| MeshProblem::Corrupt(format!("{shown}: {e}")))?;
    let finite = |m: &Mesh| {
        m.vertices
            .iter()
            .flatten()
            .all(|v| v.is_finite() && v.abs() < 1e6)
    };
    if !scene.meshes.iter().all(finite) {
        return Err(MeshProblem::Corrupt(format!(
            "{shown}: a vertex is not finite or beyond 1e6"
        )));
    }
    let hulls: Vec<Arc<ConvexPolyhedron>> = scene
        .meshes
        .iter()
        .filter_map(|m| {
            std::panic::catch_unwind(|| {
                load_from_raw_mesh(m, &MeshConverter::ConvexHull, scale).ok()
            })
            .ok()
            .flatten()
        })
        .filter_map(|(shape, _)| shape.as_convex_polyhedron().cloned())
        .filter(|hull| hull.mass_properties(1.0).mass() > 0.0)
        .map(Arc::new)
        .collect();
    if hulls.is_empty() {
        return Err(MeshProblem::Unusable(format!(
            "{shown}: no mesh in it has a volume (empty, flat, or a scale of 0)"
        )));
    }
    Ok(hulls)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An ASCII STL of a tetrahedron with three edges of `edge` along the axes.
    fn tetrahedron(edge: f32) -> String {
        let v = [
            [0.0, 0.0, 0.0],
            [edge, 0.0, 0.0],
            [0.0, edge, 0.0],
            [0.0, 0.0, edge],
        ];
        let faces = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
        let mut s = String::from("solid t\n");
        for f in faces {
            s.push_str("facet normal 0 0 0\nouter loop\n");
            for i in f {
                let p = v[i];
                s.push_str(&format!("vertex {} {} {}\n", p[0], p[1], p[2]));
            }
            s.push_str("endloop\nendfacet\n");
        }
        s + "endsolid t\n"
    }

    fn files_in(dir: &Path) -> MeshFiles {
        MeshFiles::new(PackageSearch::new(&dir.join("r.urdf"), &[], None, None))
    }

    #[test]
    fn a_scaled_mirrored_mesh_becomes_its_hull_and_is_read_once() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("t.stl"), tetrahedron(1.0)).unwrap();
        let mut files = files_in(dir.path());
        // A mirroring scale (the left leg's mesh reused on the right) is a hull all the same.
        let hulls = files.hulls("t.stl", [0.1, -0.2, 0.3]).unwrap();
        assert_eq!(hulls.len(), 1);
        let mut ys: Vec<Real> = hulls[0].points().iter().map(|p| p.y).collect();
        ys.sort_by(Real::total_cmp);
        assert!((ys[0] + 0.2).abs() < 1e-6 && ys[3].abs() < 1e-6, "{ys:?}");
        let again = files.hulls("t.stl", [0.1, -0.2, 0.3]).unwrap();
        assert!(Arc::ptr_eq(&hulls[0], &again[0]));
    }

    #[test]
    fn missing_flat_foreign_and_corrupt_meshes_are_told_apart() {
        let dir = tempfile::tempdir().unwrap();
        let mut files = files_in(dir.path());
        assert!(matches!(
            files.hulls("gone.stl", [1.0; 3]),
            Err(MeshProblem::Missing(_))
        ));
        std::fs::write(dir.path().join("t.stl"), tetrahedron(1.0)).unwrap();
        assert!(matches!(
            files.hulls("t.stl", [1.0, 1.0, 0.0]),
            Err(MeshProblem::Unusable(_))
        ));
        std::fs::write(dir.path().join("part.ply"), "ply\n").unwrap();
        assert!(matches!(
            files.hulls("part.ply", [1.0; 3]),
            Err(MeshProblem::Unusable(why)) if why.contains(".ply")
        ));
        std::fs::write(dir.path().join("bad.obj"), "v 0 0 zero\nf 1 2 3\n").unwrap();
        assert!(matches!(
            files.hulls("bad.obj", [1.0; 3]),
            Err(MeshProblem::Corrupt(_))
        ));
    }
}
