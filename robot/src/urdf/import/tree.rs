//! The URDF's link tree: the links by name and each link's parent and child
//! joints, with the problems that keep the joints from forming a tree (names
//! defined twice, undefined links, a joint from a link to itself, a link with
//! several parents).

use super::super::error::problem;
use super::super::scan::ScannedDocument;
use crate::diagnostic::{Diagnostic, SourcePos};
use std::collections::HashMap;

/// How the joints connect the links, per link, joints in document order.
pub(super) struct Connections {
    /// Joint index whose child is the link (the last one, if there are several).
    pub(super) parent_joint: Vec<Option<usize>>,
    /// Joint indices whose child is the link.
    pub(super) parents_of: Vec<Vec<usize>>,
    /// Joint indices whose parent is the link.
    pub(super) child_joints: Vec<Vec<usize>>,
}

/// Link index by name (the first definition); reports names defined twice.
pub(super) fn index_links<'a>(
    doc: &ScannedDocument,
    urdf: &'a urdf_rs::Robot,
    problems: &mut Vec<Diagnostic>,
) -> HashMap<&'a str, usize> {
    let mut link_index: HashMap<&str, usize> = HashMap::new();
    for (i, link) in urdf.links.iter().enumerate() {
        if let Some(&first) = link_index.get(link.name.as_str()) {
            problems.push(problem(
                doc.links[i].at,
                format!("link `{}`", link.name),
                format!(
                    "defined twice (first at line {}); link names must be unique",
                    doc.links[first].at.map_or(0, |a| a.line)
                ),
            ));
        } else {
            link_index.insert(link.name.as_str(), i);
        }
    }
    link_index
}

/// Connects the links through the joints; reports joint names defined twice,
/// undefined parent and child links, and joints from a link to itself (left out).
pub(super) fn connect_links(
    doc: &ScannedDocument,
    urdf: &urdf_rs::Robot,
    link_index: &HashMap<&str, usize>,
    problems: &mut Vec<Diagnostic>,
) -> Connections {
    let mut seen_joints: HashMap<&str, usize> = HashMap::new();
    let mut parent_joint = vec![None; urdf.links.len()];
    let mut parents_of: Vec<Vec<usize>> = vec![Vec::new(); urdf.links.len()];
    let mut child_joints = vec![Vec::new(); urdf.links.len()];
    for (j, joint) in urdf.joints.iter().enumerate() {
        let at = doc.joints[j].at;
        let element = format!("joint `{}`", joint.name);
        if let Some(&first) = seen_joints.get(joint.name.as_str()) {
            problems.push(problem(
                at,
                &element,
                format!(
                    "defined twice (first at line {}); joint names must be unique",
                    doc.joints[first].at.map_or(0, |a| a.line)
                ),
            ));
        } else {
            seen_joints.insert(joint.name.as_str(), j);
        }
        let (parent, child) = joint_ends(joint, at, &element, link_index, problems);
        if let (Some(p), Some(c)) = (parent, child) {
            if p == c {
                problems.push(problem(
                    at,
                    &element,
                    format!(
                        "connects link `{}` to itself: a closed loop, which is not supported",
                        joint.parent.link
                    ),
                ));
                continue;
            }
            parents_of[c].push(j);
            parent_joint[c] = Some(j);
            child_joints[p].push(j);
        }
    }
    Connections {
        parent_joint,
        parents_of,
        child_joints,
    }
}

/// The parent and child link indices of `joint`; reports the links that are not defined.
fn joint_ends(
    joint: &urdf_rs::Joint,
    at: Option<SourcePos>,
    element: &str,
    link_index: &HashMap<&str, usize>,
    problems: &mut Vec<Diagnostic>,
) -> (Option<usize>, Option<usize>) {
    let parent = link_index.get(joint.parent.link.as_str()).copied();
    let child = link_index.get(joint.child.link.as_str()).copied();
    for (role, name, found) in [
        ("parent", &joint.parent.link, parent),
        ("child", &joint.child.link, child),
    ] {
        if found.is_none() {
            problems.push(problem(
                at,
                element,
                format!("its {role} link `{name}` is not defined; add a <link name=\"{name}\"> or fix the name"),
            ));
        }
    }
    (parent, child)
}

/// Reports the links with more than one parent joint (`parents_of`, per link).
pub(super) fn check_single_parents(
    doc: &ScannedDocument,
    urdf: &urdf_rs::Robot,
    parents_of: &[Vec<usize>],
    problems: &mut Vec<Diagnostic>,
) {
    for (link, joints) in parents_of.iter().enumerate() {
        if joints.len() > 1 {
            let list: Vec<String> = joints
                .iter()
                .map(|&j| {
                    let at = doc.joints[j]
                        .at
                        .map_or(String::new(), |a| format!(" (line {})", a.line));
                    format!("`{}`{at}", urdf.joints[j].name)
                })
                .collect();
            problems.push(problem(
                doc.links[link].at,
                format!("link `{}`", urdf.links[link].name),
                format!(
                    "has {} parent joints ({}): closed loops and links with several parents are not supported; a URDF must be a tree",
                    joints.len(),
                    list.join(", ")
                ),
            ));
        }
    }
}
