//! The kinematic tree: link names, each link's parent joint, the root, and no loops.

use std::collections::HashMap;

use rapier3d_urdf::urdf_rs;

use super::super::UrdfError;
use super::super::model::Joint;
use super::Ctx;

/// Attaches joints to the tree one by one, refusing what would not make a tree.
pub(super) struct Attach<'r> {
    robot: &'r urdf_rs::Robot,
    index: HashMap<&'r str, usize>,
    /// The joint (by index in file order) whose child each link is.
    parent_of: Vec<Option<usize>>,
    attached: usize,
}

impl<'r> Attach<'r> {
    /// Index the links by name; names must be unique.
    pub(super) fn new(ctx: &Ctx, robot: &'r urdf_rs::Robot) -> Result<Self, UrdfError> {
        let mut index = HashMap::new();
        for (i, l) in robot.links.iter().enumerate() {
            if index.insert(l.name.as_str(), i).is_some() {
                return Err(ctx.invalid(
                    format!("link \"{}\"", l.name),
                    "duplicate link name; expected unique names",
                ));
            }
        }
        Ok(Attach {
            robot,
            index,
            parent_of: vec![None; robot.links.len()],
            attached: 0,
        })
    }

    /// The next joint's parent and child links, which must exist, differ, and the child
    /// must have no parent yet.
    pub(super) fn joint(
        &mut self,
        ctx: &Ctx,
        j: &urdf_rs::Joint,
    ) -> Result<(usize, usize), UrdfError> {
        let el = format!("joint \"{}\"", j.name);
        let parent = self.lookup(ctx, &el, &j.parent.link, "parent")?;
        let child = self.lookup(ctx, &el, &j.child.link, "child")?;
        if parent == child {
            return Err(ctx.invalid(el, "parent and child are the same link"));
        }
        if let Some(prev) = self.parent_of[child] {
            return Err(ctx.invalid(
                el,
                format!(
                    "link \"{}\" already has parent joint \"{}\"; a URDF must be a tree",
                    j.child.link, self.robot.joints[prev].name
                ),
            ));
        }
        self.parent_of[child] = Some(self.attached);
        self.attached += 1;
        Ok((parent, child))
    }

    fn lookup(&self, ctx: &Ctx, el: &str, name: &str, role: &str) -> Result<usize, UrdfError> {
        self.index.get(name).copied().ok_or_else(|| {
            ctx.invalid(
                format!("{el} > {role}"),
                format!("link \"{name}\" does not exist"),
            )
        })
    }
}

/// The one root link, once every link is known to have at most one parent joint.
pub(super) fn root(
    ctx: &Ctx,
    robot: &urdf_rs::Robot,
    joints: &[Joint],
) -> Result<usize, UrdfError> {
    let mut parent_of = vec![None; robot.links.len()];
    for (i, j) in joints.iter().enumerate() {
        parent_of[j.child] = Some(i);
    }
    let roots: Vec<usize> = (0..robot.links.len())
        .filter(|i| parent_of[*i].is_none())
        .collect();
    let root = match roots.as_slice() {
        [r] => *r,
        [] => {
            return Err(ctx.invalid(
                "robot",
                "every link has a parent: the joints form a loop; expected a tree",
            ));
        }
        many => {
            let names: Vec<&str> = many.iter().map(|i| robot.links[*i].name.as_str()).collect();
            return Err(ctx.invalid(
                "robot",
                format!("several root links {names:?}; expected one tree"),
            ));
        }
    };
    refuse_loops(ctx, robot, joints, &parent_of)?;
    Ok(root)
}

/// With one parent per link and one root, a link is in the tree iff walking up reaches the
/// root; anything else sits on a loop.
fn refuse_loops(
    ctx: &Ctx,
    robot: &urdf_rs::Robot,
    joints: &[Joint],
    parent_of: &[Option<usize>],
) -> Result<(), UrdfError> {
    for start in 0..robot.links.len() {
        let (mut l, mut steps) = (start, 0);
        while let Some(j) = parent_of[l] {
            l = joints[j].parent;
            steps += 1;
            if steps > robot.links.len() {
                return Err(ctx.invalid(
                    format!("link \"{}\"", robot.links[start].name),
                    "lies on a kinematic loop; expected a tree",
                ));
            }
        }
    }
    Ok(())
}
