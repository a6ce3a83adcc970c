//! The chain inside the URDF tree: loops, the base link and the tip link (given or
//! found), the links below a joint, and the moving joints between base and tip.

use super::super::error::problem;
use super::{all_ok, is_moving, Converter};
use crate::diagnostic::Diagnostic;

/// The chain to import.
pub(super) struct Chain {
    pub(super) base: usize,
    pub(super) tip: usize,
    /// Links of the subtree under the base (including it), depth first, document order.
    pub(super) below_base: Vec<usize>,
    /// The moving joints from the base to the tip, in chain order.
    pub(super) moving: Vec<usize>,
    /// Joints below the base but off the chain that could not be on it (floating,
    /// planar, spherical): they are held at q = 0 like every joint off the chain.
    pub(super) notes: Vec<String>,
}

impl Converter<'_> {
    /// The chain to import: the base and the tip, given or found, every joint on
    /// the path between them one we can model, and at least one moving joint. Joints
    /// off the path are held at q = 0, whatever their type.
    pub(super) fn chain(&self) -> Result<Chain, Vec<Diagnostic>> {
        let base = self.choose_base()?;
        let tip = self.choose_tip(base)?;
        let below_base = self.subtree(base);
        let path = self.path_joints(base, tip);
        self.check_joints_supported(&path)?;
        let notes = self.off_chain_notes(&below_base, &path, base, tip);
        let moving = self.moving_joints(&path, base, tip)?;
        Ok(Chain {
            base,
            tip,
            below_base,
            moving,
            notes,
        })
    }

    /// Every joint on the path from `base` down to `tip`, in chain order.
    fn path_joints(&self, base: usize, tip: usize) -> Vec<usize> {
        let mut path_joints = Vec::new();
        let mut link = tip;
        while link != base {
            let j = self.parent_joint[link].expect("links below the base have parents");
            path_joints.push(j);
            link = self.link_index[self.urdf.joints[j].parent.link.as_str()];
        }
        path_joints.reverse();
        path_joints
    }

    /// Notes on the joints below the base and off `path` that the chain could not
    /// hold (floating, planar or spherical): they are merged at q = 0.
    fn off_chain_notes(
        &self,
        below_base: &[usize],
        path: &[usize],
        base: usize,
        tip: usize,
    ) -> Vec<String> {
        let mut notes = Vec::new();
        for &l in below_base {
            for &j in &self.child_joints[l] {
                if path.contains(&j) {
                    continue;
                }
                let joint = &self.urdf.joints[j];
                // a mimic joint moves: its note comes with the other moving joints held
                // at q = 0, naming the body it is merged into
                let kind = match joint.joint_type {
                    urdf_rs::JointType::Floating => "floating",
                    urdf_rs::JointType::Planar => "planar",
                    urdf_rs::JointType::Spherical => "spherical",
                    _ => continue,
                };
                notes.push(format!(
                    "the {kind} joint `{}` is off the chain from `{}` to `{}`: it is held at its zero position and its child merged",
                    joint.name,
                    self.link_name(base),
                    self.link_name(tip)
                ));
            }
        }
        notes
    }

    /// The moving joints of `path`, in chain order; an error if there are none.
    fn moving_joints(
        &self,
        path: &[usize],
        base: usize,
        tip: usize,
    ) -> Result<Vec<usize>, Vec<Diagnostic>> {
        let path_joints = path;
        let moving: Vec<usize> = path_joints
            .iter()
            .copied()
            .filter(|&j| is_moving(&self.urdf.joints[j].joint_type))
            .collect();
        if moving.is_empty() {
            return Err(vec![problem(
                self.doc.links[tip].at,
                format!("link `{}`", self.link_name(tip)),
                format!(
                    "no revolute, continuous or prismatic joint between the base `{}` and the tip; candidate tips are {}",
                    self.link_name(base),
                    self.tip_list(base)
                ),
            )]);
        }
        Ok(moving)
    }

    /// With at most one parent per link, a cycle is a set of links that no root reaches.
    pub(super) fn check_loops(&self) -> Result<(), Vec<Diagnostic>> {
        let n = self.urdf.links.len();
        let mut reached = vec![false; n];
        let roots: Vec<usize> = (0..n).filter(|&l| self.parent_joint[l].is_none()).collect();
        let mut stack = roots.clone();
        while let Some(l) = stack.pop() {
            reached[l] = true;
            for &j in &self.child_joints[l] {
                stack.push(self.link_index[self.urdf.joints[j].child.link.as_str()]);
            }
        }
        let mut problems = Vec::new();
        let mut reported = vec![false; n];
        for start in 0..n {
            if reached[start] || reported[start] {
                continue;
            }
            // Walk up the parents until a link repeats: that is the loop. A walk
            // that runs into an already reported loop is not reported again.
            let mut path = Vec::new();
            let mut link = start;
            while !path.contains(&link) && !reported[link] {
                path.push(link);
                let j = self.parent_joint[link].expect("unreached links have parents");
                link = self.link_index[self.urdf.joints[j].parent.link.as_str()];
            }
            for &l in &path {
                reported[l] = true;
            }
            let Some(cycle_start) = path.iter().position(|&l| l == link) else {
                continue;
            };
            let cycle = &path[cycle_start..];
            let joint_of = |l: usize| self.parent_joint[l].expect("links in a loop have parents");
            let joints: Vec<String> = cycle
                .iter()
                .rev()
                .map(|&l| format!("`{}`", self.urdf.joints[joint_of(l)].name))
                .collect();
            let first = joint_of(*cycle.last().expect("a loop has links"));
            problems.push(problem(
                self.doc.joints[first].at,
                self.joint_element(first),
                format!(
                    "joints {} form a closed loop through links {}; only open chains (trees) are supported",
                    joints.join(" -> "),
                    cycle
                        .iter()
                        .rev()
                        .map(|&l| format!("`{}`", self.urdf.joints[joint_of(l)].parent.link))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ));
        }
        all_ok(problems)
    }

    pub(super) fn child_of(&self, j: usize) -> usize {
        self.link_index[self.urdf.joints[j].child.link.as_str()]
    }

    #[allow(clippy::result_large_err)] // one diagnostic, on the rare error path
    pub(super) fn find_link(&self, role: &str, name: &str) -> Result<usize, Diagnostic> {
        self.link_index.get(name).copied().ok_or_else(|| {
            let mut names: Vec<&str> = self.urdf.links.iter().map(|l| l.name.as_str()).collect();
            names.sort_unstable();
            problem(
                None,
                format!("--{role} `{name}`"),
                format!("no such link; the links are {}", names.join(", ")),
            )
        })
    }

    /// Links of the subtree under `link` (including it), depth first, document order.
    pub(super) fn subtree(&self, link: usize) -> Vec<usize> {
        let mut out = Vec::new();
        let mut stack = vec![link];
        while let Some(l) = stack.pop() {
            out.push(l);
            for &j in self.child_joints[l].iter().rev() {
                stack.push(self.child_of(j));
            }
        }
        out
    }

    pub(super) fn choose_base(&self) -> Result<usize, Vec<Diagnostic>> {
        if let Some(name) = &self.options.base {
            return self.find_link("base", name).map_err(|p| vec![p]);
        }
        let roots: Vec<usize> = (0..self.urdf.links.len())
            .filter(|&l| self.parent_joint[l].is_none())
            .collect();
        match roots.as_slice() {
            [root] => Ok(*root),
            [] => Err(vec![problem(None, "robot", "the file defines no links")]),
            _ => Err(vec![problem(
                self.doc.links[roots[1]].at,
                format!("link `{}`", self.link_name(roots[1])),
                format!(
                    "the URDF has {} root links ({}), it is not one tree; choose the base with --base",
                    roots.len(),
                    roots.iter().map(|&l| format!("`{}`", self.link_name(l))).collect::<Vec<_>>().join(", ")
                ),
            )]),
        }
    }

    /// The ends of the moving chains under `base`: child links of moving joints
    /// with no moving joint below them.
    pub(super) fn candidate_tips(&self, base: usize) -> Vec<usize> {
        let below = self.subtree(base);
        below
            .into_iter()
            .filter(|&l| {
                l != base
                    && self.parent_joint[l]
                        .is_some_and(|j| is_moving(&self.urdf.joints[j].joint_type))
                    && self.subtree(l).iter().all(|&d| {
                        d == l
                            || self.parent_joint[d]
                                .is_none_or(|j| !is_moving(&self.urdf.joints[j].joint_type))
                    })
            })
            .collect()
    }

    pub(super) fn choose_tip(&self, base: usize) -> Result<usize, Vec<Diagnostic>> {
        if let Some(name) = &self.options.tip {
            let tip = self.find_link("tip", name).map_err(|p| vec![p])?;
            if tip == base || !self.subtree(base).contains(&tip) {
                return Err(vec![problem(
                    self.doc.links[tip].at,
                    format!("--tip `{name}`"),
                    format!(
                        "the tip must be a link below the base `{}`; candidate tips are {}",
                        self.link_name(base),
                        self.tip_list(base)
                    ),
                )]);
            }
            return Ok(tip);
        }
        let candidates = self.candidate_tips(base);
        match candidates.as_slice() {
            [tip] => Ok(*tip),
            [] => Err(vec![problem(
                self.doc.links[base].at,
                format!("link `{}`", self.link_name(base)),
                "no revolute, continuous or prismatic joint below the base; there is nothing to move",
            )]),
            _ => Err(vec![problem(
                None,
                "robot",
                format!(
                    "the kinematic tree branches at `{}`, so the chain is ambiguous; choose it with --tip, candidate tips are {}",
                    self.link_name(self.branch_point(base, &candidates)),
                    self.tip_list(base)
                ),
            )]),
        }
    }

    /// The links from `base` down to `link`, base first (`link` lies below `base`).
    fn path_from(&self, base: usize, link: usize) -> Vec<usize> {
        let mut path = vec![link];
        let mut at = link;
        while at != base {
            let Some(j) = self.parent_joint[at] else {
                break;
            };
            at = self.link_index[self.urdf.joints[j].parent.link.as_str()];
            path.push(at);
        }
        path.reverse();
        path
    }

    /// Where the chains to `tips` part: the deepest link on the path to every tip.
    pub(super) fn branch_point(&self, base: usize, tips: &[usize]) -> usize {
        let paths: Vec<Vec<usize>> = tips.iter().map(|&t| self.path_from(base, t)).collect();
        let Some(first) = paths.first() else {
            return base;
        };
        let common = (0..first.len())
            .take_while(|&i| paths.iter().all(|p| p.get(i) == Some(&first[i])))
            .count();
        first[common.saturating_sub(1)]
    }

    pub(super) fn tip_list(&self, base: usize) -> String {
        let tips: Vec<String> = self
            .candidate_tips(base)
            .iter()
            .map(|&l| format!("`{}`", self.link_name(l)))
            .collect();
        if tips.is_empty() {
            "none".to_string()
        } else {
            tips.join(", ")
        }
    }
}
