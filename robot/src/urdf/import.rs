//! URDF → robot model (docs/method.md §1 reference-configuration convention).
//!
//! The importer takes the serial chain from a base link to a tip link and
//! re-expresses it at `q = 0` in the base link's axes, which become the inertial
//! frame `Oxyz`:
//!
//! - every link's pose at `q = 0` is composed from the joint origins
//!   (`xyz` and `rpy`) from the base down;
//! - joint `i`'s point `O_i` is the origin of its child link's frame; `rho_ii` is
//!   `O_i - O_{i-1}` in base axes (`O_0` is the base link's origin, so fixed
//!   links between the base and the first moving joint shift it);
//! - `e_i` is the joint's `<axis>` (given in the joint frame) rotated into base
//!   axes and normalised;
//! - each link's `<inertial>` (origin `xyz`/`rpy`, mass, tensor) is rotated
//!   into base axes: `J = R_link R_rpy I R_rpy^T R_link^T`;
//! - links rigidly attached to a moving link (through fixed joints, and subtrees
//!   that branch off the chain, whose joints are held at `q = 0`) are merged into
//!   its body exactly: total mass, mass-weighted centre of mass, and every
//!   tensor moved to the common centre of mass by the parallel-axis theorem;
//! - links before the first moving joint, and everything hanging from them, are
//!   the fixed base and are dropped.
//!
//! A link without `<inertial>` is massless. That is fine for links of the fixed
//! base and for links merged into a body with mass (frames such as `tool0`); a
//! moving body whose merged mass is zero is an error.
//!
//! Joints: `revolute` and `continuous` become revolute, `prismatic` stays
//! prismatic, `fixed` is merged; on the chain, `floating`, `planar`, `spherical`,
//! `mimic` and anything else are refused, off it they are held at q = 0 like every
//! joint off the chain (with a note). Limits written in `<limit>` are kept (a
//! continuous joint has no position limits; velocity or effort `0`, the usual
//! placeholder, means "not given"). Armature (reflected rotor inertia) is read
//! from Drake's transmission extension: `rotor_inertia * gear_ratio^2` of the
//! `<actuator>` of a `<transmission>` that names the joint. Gravity is
//! `(0, 0, -9.81)` (URDF is `z` up) unless the file carries rodilc's
//! `<rodilc:gravity xyz="..."/>` or the caller gives one.

use super::error::{problem, UrdfError};
use super::geometry::{
    add, mat_add, mat_vec, norm, point_mass_inertia, rotate_tensor, scale, sub, Mat3, Transform,
    Vec3,
};
use super::scan::{self, ScannedDocument};

mod chain;
mod extensions;
mod tree;
use crate::canonical::{snap_geometry, Snap, DEFAULT_SNAP_TOLERANCE, MAX_SNAP_TOLERANCE};
use crate::diagnostic::Diagnostic;
use crate::model::{Body, Joint, JointKind, JointLimits, Link, Robot};
use crate::validate::{normalise, robot_name_problem, MIN_AXIS_LENGTH};
use chain::Chain;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Gravity of an imported robot: URDF's convention is `z` up.
pub const URDF_GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];

/// XML namespace of rodilc's URDF extension elements (`<rodilc:gravity xyz="..."/>`,
/// a child of `<robot>`: URDF itself has no gravity).
pub const RODILC_NAMESPACE: &str = "urn:rodilc:urdf";

/// What to import from a URDF file.
#[derive(Clone, Debug, Default)]
pub struct ImportOptions {
    /// The fixed base link (default: the root of the tree).
    pub base: Option<String>,
    /// The last link of the chain (default: the only end of the moving chain).
    pub tip: Option<String>,
    /// Registry name of the robot (default: the URDF's robot name in snake_case).
    pub name: Option<String>,
    /// Gravity in base axes (default: the file's `<rodilc:gravity>`, else
    /// [`URDF_GRAVITY`]).
    pub gravity: Option<[f64; 3]>,
    /// Relative tolerance of the snap to exact zeros (docs/method.md §1.16; default
    /// [`DEFAULT_SNAP_TOLERANCE`], `0` turns it off, at most [`MAX_SNAP_TOLERANCE`]).
    pub snap_tolerance: Option<f64>,
}

/// An imported robot, with remarks about what the conversion did.
#[derive(Clone, Debug)]
pub struct ImportedRobot {
    /// The robot, validated and snapped.
    pub robot: Robot,
    /// URDF joint name of each link's joint, in chain order.
    pub joint_names: Vec<String>,
    /// The URDF link the chain starts from (the fixed base).
    pub base: String,
    /// The URDF link the chain ends at.
    pub tip: String,
    /// Things the user should know (locked branches, ignored values), lowercase.
    pub notes: Vec<String>,
    /// The geometry the import snapped to exact zeros (docs/method.md §1.16).
    pub snapped: Vec<Snap>,
}

impl ImportedRobot {
    /// The robot file: a header saying where it came from, then the robot YAML.
    pub fn to_yaml(&self) -> String {
        // names come from the URDF (`&#10;` is a line break): nothing may end the comment
        let one_line = |s: &str| {
            s.replace(
                |c: char| c.is_control() || c == '\u{2028}' || c == '\u{2029}',
                " ",
            )
        };
        let mut out = format!(
            "# imported by `rodilc import-urdf` from {}: the chain from link `{}` to link `{}`,\n\
             # in the reference configuration of docs/method.md §1 (q = 0, the base link's axes, z up)\n",
            one_line(&self.robot.source.display().to_string()),
            one_line(&self.base),
            one_line(&self.tip)
        );
        let pairs: Vec<String> = self
            .robot
            .links
            .iter()
            .zip(&self.joint_names)
            .map(|(l, j)| format!("{} <- joint `{}`", one_line(&l.name), one_line(j)))
            .collect();
        out.push_str(&format!(
            "# links and their URDF joints: {}\n",
            pairs.join(", ")
        ));
        for note in &self.notes {
            out.push_str(&format!("# note: {}\n", one_line(note)));
        }
        for line in self.snapped_lines() {
            out.push_str(&format!("# snapped: {}\n", one_line(&line)));
        }
        out.push_str(&crate::write::robot_to_yaml(&self.robot));
        out
    }
}

impl ImportedRobot {
    /// One line per value snapped to zero, naming the link and its URDF joint.
    pub fn snapped_lines(&self) -> Vec<String> {
        self.snapped
            .iter()
            .map(|snap| {
                let whose = match snap.field.link() {
                    Some(i) => format!(
                        "link `{}` (joint `{}`)",
                        self.robot.links[i].name, self.joint_names[i]
                    ),
                    None => "robot".to_string(),
                };
                format!("{whose}: {}", snap.message())
            })
            .collect()
    }

    /// What was snapped, in one sentence (`None` when nothing was).
    pub fn snapped_summary(&self) -> Option<String> {
        if self.snapped.is_empty() {
            return None;
        }
        let values: Vec<f64> = self
            .snapped
            .iter()
            .flat_map(|s| s.components.iter().map(|(_, v)| v.abs()))
            .collect();
        let largest = values.iter().fold(0.0_f64, |m, v| m.max(*v));
        let mut links: Vec<usize> = self.snapped.iter().filter_map(|s| s.field.link()).collect();
        links.dedup();
        Some(format!(
            "set {} near-zero values of {} fields in {} links to exact zeros (largest {largest:.1e}, relative tolerance {:e}; docs/method.md §1.16): rounding noise, e.g. of a rounded π/2, that would otherwise cost generated code",
            values.len(),
            self.snapped.len(),
            links.len(),
            self.robot.snap_tolerance
        ))
    }
}

/// Reads and imports a URDF file.
pub fn import_urdf_file(path: &Path, options: &ImportOptions) -> Result<ImportedRobot, UrdfError> {
    let text = crate::input::read_text(path).map_err(|source| UrdfError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    import_urdf_str(&text, path, options)
}

/// Imports URDF `text`; `path` is used in messages and as the robot's source.
pub fn import_urdf_str(
    text: &str,
    path: &Path,
    options: &ImportOptions,
) -> Result<ImportedRobot, UrdfError> {
    let invalid = |problems: Vec<Diagnostic>| UrdfError::invalid(path, problems);
    let doc = scan::scan(text).map_err(|p| invalid(vec![p]))?;
    check_document(&doc).map_err(invalid)?;
    let urdf = urdf_rs::read_from_string(text).map_err(|e| {
        invalid(vec![problem(
            None,
            "robot",
            format!("urdf-rs cannot read the file: {}", quoted_urdf_rs_error(&e)),
        )])
    })?;
    if urdf.links.len() != doc.links.len() || urdf.joints.len() != doc.joints.len() {
        return Err(invalid(vec![problem(
            None,
            "robot",
            format!(
                "urdf-rs read {} links and {} joints, the XML has {} and {}; <link> and <joint> must be direct children of <robot>",
                urdf.links.len(),
                urdf.joints.len(),
                doc.links.len(),
                doc.joints.len()
            ),
        )]));
    }
    let tolerance = options.snap_tolerance.unwrap_or(DEFAULT_SNAP_TOLERANCE);
    if !(0.0..=MAX_SNAP_TOLERANCE).contains(&tolerance) {
        return Err(invalid(vec![problem(
            None,
            "robot",
            format!(
                "snap tolerance must be between 0 and {MAX_SNAP_TOLERANCE:e}, found {tolerance}"
            ),
        )]));
    }
    let mut imported = Converter::new(&doc, &urdf, path, options)
        .and_then(|c| c.convert())
        .map_err(invalid)?;
    imported.snapped = snap_geometry(&mut imported.robot);
    // The robot file we would write must load: run it through the loader, which
    // checks what the conversion cannot (positive definite inertia, triangle
    // inequality, name rules) and gives the canonical robot.
    let yaml = crate::write::robot_to_yaml(&imported.robot);
    match crate::load::load_robot_str(&yaml, path) {
        Ok(robot) => imported.robot = robot,
        Err(e) => {
            let problems = e
                .diagnostics()
                .iter()
                .map(|d| loader_problem(&imported, &doc, d))
                .collect();
            return Err(invalid(problems));
        }
    }
    Ok(imported)
}

/// A loader diagnostic about the converted robot, named by the URDF elements it came from.
///
/// A problem of a link's body points at that link's `<inertial>` (or at the link when
/// it has none), so an inertia error names the file's line.
fn loader_problem(
    imported: &ImportedRobot,
    doc: &ScannedDocument,
    d: &crate::diagnostic::Diagnostic,
) -> Diagnostic {
    let field = d.field_path();
    let link = field
        .strip_prefix("links[")
        .and_then(|rest| rest.split(']').next())
        .and_then(|i| i.parse::<usize>().ok())
        .and_then(|i| Some((imported.robot.links.get(i)?, imported.joint_names.get(i)?)));
    let element = match link {
        Some((link, joint)) => format!("link `{}` (moved by joint `{joint}`)", link.name),
        None => "robot".to_string(),
    };
    let mut message = format!("the converted robot is invalid: {field}: {}", d.message());
    if let Some(help) = d.help() {
        message.push_str(&format!("; {help}"));
    }
    let at = link.and_then(|(link, _)| {
        let scanned = doc
            .links
            .iter()
            .find(|l| l.name.as_deref() == Some(link.name.as_str()))?;
        if field.contains(".body") {
            scanned.inertial.or(scanned.at)
        } else {
            scanned.at
        }
    });
    if field.contains(".body") {
        message.push_str("; check the <inertial> of this link and of the links fixed to it");
    }
    problem(at, element, message)
}

/// An error of urdf-rs (or of the XML reader under it) verbatim, on one line, in
/// backticks: it is the library's sentence, capitalised and often ending with a period
/// or with the offending character (`Unexpected token inside opening tag: .`).
fn quoted_urdf_rs_error(e: &urdf_rs::UrdfError) -> String {
    let text = e.to_string();
    let one_line: Vec<&str> = text.split_whitespace().collect();
    format!("`{}`", one_line.join(" "))
}

const JOINT_TYPES: [&str; 7] = [
    "revolute",
    "continuous",
    "prismatic",
    "fixed",
    "floating",
    "planar",
    "spherical",
];

/// Checks what urdf-rs would reject without a position, and what it silently accepts.
fn check_document(doc: &ScannedDocument) -> Result<(), Vec<Diagnostic>> {
    let mut problems = Vec::new();
    if let Some((element, at)) = &doc.xacro {
        problems.push(problem(
            *at,
            format!("<{element}>"),
            "this is an unexpanded xacro file; expand it first (`xacro robot.urdf.xacro > robot.urdf`)",
        ));
    }
    for (i, link) in doc.links.iter().enumerate() {
        if link.name.as_deref().is_none_or(str::is_empty) {
            problems.push(problem(
                link.at,
                format!("link #{}", i + 1),
                "<link> has no name attribute",
            ));
        }
    }
    for (i, joint) in doc.joints.iter().enumerate() {
        let element = match &joint.name {
            Some(name) if !name.is_empty() => format!("joint `{name}`"),
            _ => {
                problems.push(problem(
                    joint.at,
                    format!("joint #{}", i + 1),
                    "<joint> has no name attribute",
                ));
                format!("joint #{}", i + 1)
            }
        };
        match joint.kind.as_deref() {
            None => problems.push(problem(
                joint.at,
                &element,
                "<joint> has no type attribute; expected revolute, continuous, prismatic or fixed",
            )),
            Some(kind) if !JOINT_TYPES.contains(&kind) => problems.push(problem(
                joint.at,
                &element,
                format!("unknown joint type \"{kind}\"; expected revolute, continuous, prismatic or fixed"),
            )),
            Some(_) => {}
        }
        if joint.parent.is_none() {
            problems.push(problem(
                joint.at,
                &element,
                "missing <parent link=\"...\"/>",
            ));
        }
        if joint.child.is_none() {
            problems.push(problem(joint.at, &element, "missing <child link=\"...\"/>"));
        }
    }
    if problems.is_empty() {
        Ok(())
    } else {
        Err(problems)
    }
}

fn is_moving(kind: &urdf_rs::JointType) -> bool {
    matches!(
        kind,
        urdf_rs::JointType::Revolute
            | urdf_rs::JointType::Continuous
            | urdf_rs::JointType::Prismatic
    )
}

/// Mass properties of one link in base axes.
struct MassPart {
    mass: f64,
    com: Vec3,
    /// Central inertia in base axes.
    inertia: Mat3,
}

/// Where the links below the base are at `q = 0`.
struct Placement {
    /// Pose of each link in base axes.
    pose: HashMap<usize, Transform>,
    /// Body of each link: 0 for the fixed base, `k` for the body moved by joint `k`
    /// of the chain.
    segment: HashMap<usize, usize>,
}

struct Converter<'a> {
    doc: &'a ScannedDocument,
    urdf: &'a urdf_rs::Robot,
    path: &'a Path,
    options: &'a ImportOptions,
    link_index: HashMap<&'a str, usize>,
    /// Joint index whose child is the link, per link.
    parent_joint: Vec<Option<usize>>,
    /// Joint indices whose parent is the link, per link, in document order.
    child_joints: Vec<Vec<usize>>,
}

fn all_ok(problems: Vec<Diagnostic>) -> Result<(), Vec<Diagnostic>> {
    if problems.is_empty() {
        Ok(())
    } else {
        Err(problems)
    }
}

impl<'a> Converter<'a> {
    /// Indexes the links and joints; fails on names defined twice, undefined
    /// links, links with several parents and closed loops.
    fn new(
        doc: &'a ScannedDocument,
        urdf: &'a urdf_rs::Robot,
        path: &'a Path,
        options: &'a ImportOptions,
    ) -> Result<Self, Vec<Diagnostic>> {
        let mut problems = Vec::new();
        let link_index = tree::index_links(doc, urdf, &mut problems);
        let connections = tree::connect_links(doc, urdf, &link_index, &mut problems);
        tree::check_single_parents(doc, urdf, &connections.parents_of, &mut problems);
        all_ok(problems)?;
        let converter = Converter {
            doc,
            urdf,
            path,
            options,
            link_index,
            parent_joint: connections.parent_joint,
            child_joints: connections.child_joints,
        };
        converter.check_loops()?;
        Ok(converter)
    }

    fn link_name(&self, link: usize) -> &'a str {
        &self.urdf.links[link].name
    }

    fn joint_element(&self, j: usize) -> String {
        format!("joint `{}`", self.urdf.joints[j].name)
    }

    /// The robot of the chain from base to tip, with notes on what the conversion did.
    fn convert(&self) -> Result<ImportedRobot, Vec<Diagnostic>> {
        let chain = self.chain()?;
        let mut problems = Vec::new();
        let mut notes = chain.notes.clone();
        let placement = self.place_links(&chain, &mut problems, &mut notes);
        let parts = self.body_parts(&chain, &placement, &mut problems, &mut notes);
        let links = self.chain_links(&chain, &placement, &parts, &mut problems, &mut notes);
        let name = self.robot_name(&mut problems);
        let gravity = self.gravity(&mut problems);
        all_ok(problems)?;
        Ok(ImportedRobot {
            robot: Robot {
                name,
                source: PathBuf::from(self.path),
                gravity,
                links,
                snap_tolerance: self
                    .options
                    .snap_tolerance
                    .unwrap_or(DEFAULT_SNAP_TOLERANCE),
            },
            joint_names: chain
                .moving
                .iter()
                .map(|&j| self.urdf.joints[j].name.clone())
                .collect(),
            base: self.link_name(chain.base).to_string(),
            tip: self.link_name(chain.tip).to_string(),
            notes,
            snapped: Vec::new(),
        })
    }

    /// Poses at q = 0 in base axes, and the body (0 = fixed base, k = DOF k) of
    /// each link below the base; notes the moving joints off the chain, held at zero.
    fn place_links(
        &self,
        chain: &Chain,
        problems: &mut Vec<Diagnostic>,
        notes: &mut Vec<String>,
    ) -> Placement {
        let (base, moving) = (chain.base, &chain.moving);
        let mut pose: HashMap<usize, Transform> = HashMap::new();
        let mut segment: HashMap<usize, usize> = HashMap::new();
        pose.insert(base, Transform::IDENTITY);
        segment.insert(base, 0);
        for &l in &chain.below_base {
            for &j in &self.child_joints[l] {
                let joint = &self.urdf.joints[j];
                let origin = &joint.origin;
                self.check_finite(j, "<origin xyz>", &origin.xyz.0, problems);
                self.check_finite(j, "<origin rpy>", &origin.rpy.0, problems);
                let child = self.child_of(j);
                pose.insert(
                    child,
                    pose[&l].compose(&Transform::from_xyz_rpy(origin.xyz.0, origin.rpy.0)),
                );
                let seg = match moving.iter().position(|&m| m == j) {
                    Some(k) => k + 1,
                    None => {
                        notes.extend(self.held_joint_note(j, chain, segment[&l]));
                        segment[&l]
                    }
                };
                segment.insert(child, seg);
            }
        }
        Placement { pose, segment }
    }

    /// The note for moving joint `j`, off the chain and held at q = 0, whose parent
    /// link belongs to body `body` (0: the fixed base): one note per joint. Mimic
    /// joints are noted wherever they hang, like the floating, planar and spherical
    /// joints of [`Chain::notes`]; other moving joints only on a moving body.
    fn held_joint_note(&self, j: usize, chain: &Chain, body: usize) -> Option<String> {
        let joint = &self.urdf.joints[j];
        let mimic = self.doc.joints[j].mimic.is_some();
        if !is_moving(&joint.joint_type) || (body == 0 && !mimic) {
            return None;
        }
        let (base, tip) = (self.link_name(chain.base), self.link_name(chain.tip));
        let child = &joint.child.link;
        let held = match body {
            0 => format!("link `{child}` belongs to the fixed base"),
            k => format!(
                "link `{child}` is merged into the body of `{}`",
                self.link_name(self.child_of(chain.moving[k - 1]))
            ),
        };
        let joint_is_off = if mimic {
            format!("the mimic joint `{}` is off the chain", joint.name)
        } else {
            format!("joint `{}` is not on the chain", joint.name)
        };
        Some(format!(
            "{joint_is_off} from `{base}` to `{tip}`: it is held at its zero position and {held}"
        ))
    }

    /// Mass properties of the links of each body, indexed like
    /// [`Placement::segment`]; notes the links of the fixed base whose mass is dropped.
    fn body_parts(
        &self,
        chain: &Chain,
        placement: &Placement,
        problems: &mut Vec<Diagnostic>,
        notes: &mut Vec<String>,
    ) -> Vec<Vec<(usize, MassPart)>> {
        let n = chain.moving.len();
        let mut parts: Vec<Vec<(usize, MassPart)>> = (0..=n).map(|_| Vec::new()).collect();
        for &l in &chain.below_base {
            if let Some(part) = self.mass_part(l, &placement.pose[&l], problems) {
                parts[placement.segment[&l]].push((l, part));
            }
        }
        let dropped: Vec<String> = parts[0]
            .iter()
            .filter(|(_, p)| p.mass > 0.0)
            .map(|(l, _)| format!("`{}`", self.link_name(*l)))
            .collect();
        if !dropped.is_empty() {
            notes.push(format!(
                "links {} belong to the fixed base; their inertia does not enter the model",
                dropped.join(", ")
            ));
        }
        parts
    }

    /// The model's links, one per moving joint of the chain: joint point, axis,
    /// limits and armature, and the merged body relative to the joint point. A
    /// joint whose axis or body is reported as a problem gives no link.
    fn chain_links(
        &self,
        chain: &Chain,
        placement: &Placement,
        parts: &[Vec<(usize, MassPart)>],
        problems: &mut Vec<Diagnostic>,
        notes: &mut Vec<String>,
    ) -> Vec<Link> {
        let armature = self.armatures(problems);
        let mut links = Vec::with_capacity(chain.moving.len());
        let mut previous_point = [0.0; 3];
        for (k, &j) in chain.moving.iter().enumerate() {
            let joint = &self.urdf.joints[j];
            let child = self.child_of(j);
            let frame = placement.pose[&child];
            let point = frame.translation;
            let axis = self.axis(j, &frame, problems);
            let body = self.merge(k + 1, &parts[k + 1], j, problems);
            let kind = match joint.joint_type {
                urdf_rs::JointType::Prismatic => JointKind::Prismatic,
                _ => JointKind::Revolute,
            };
            let limits = self.limits(j, problems, notes);
            let (Some(axis), Some(body)) = (axis, body) else {
                previous_point = point;
                continue;
            };
            links.push(Link {
                name: self.link_name(child).to_string(),
                joint: Joint {
                    kind,
                    axis,
                    origin: sub(point, previous_point),
                    limits,
                },
                armature: armature.get(joint.name.as_str()).copied().unwrap_or(0.0),
                body: Body {
                    mass: body.mass,
                    com: sub(body.com, point),
                    inertia: body.inertia,
                },
                shape: None,
            });
            previous_point = point;
        }
        links
    }

    /// Checks that every joint of the chain is one we can model.
    fn check_joints_supported(&self, joints: &[usize]) -> Result<(), Vec<Diagnostic>> {
        let mut problems = Vec::new();
        for &j in joints {
            self.check_joint_supported(j, &mut problems);
        }
        all_ok(problems)
    }

    fn check_joint_supported(&self, j: usize, problems: &mut Vec<Diagnostic>) {
        let joint = &self.urdf.joints[j];
        let at = self.doc.joints[j].at;
        let element = self.joint_element(j);
        let kind = self.doc.joints[j].kind.as_deref().unwrap_or("");
        if matches!(
            joint.joint_type,
            urdf_rs::JointType::Floating
                | urdf_rs::JointType::Planar
                | urdf_rs::JointType::Spherical
        ) {
            problems.push(problem(
                at,
                &element,
                format!(
                    "{kind} joints are not supported: rodilc models a fixed-base chain of revolute and prismatic joints; remove the joint or choose a --base below it"
                ),
            ));
        }
        if let Some(mimic_at) = self.doc.joints[j].mimic {
            problems.push(problem(
                Some(mimic_at),
                format!("{element} <mimic>"),
                "mimic joints are not supported: every joint of the chain must be an independent coordinate",
            ));
        }
    }

    fn check_finite(&self, j: usize, what: &str, values: &[f64], problems: &mut Vec<Diagnostic>) {
        if values.iter().any(|v| !v.is_finite()) {
            problems.push(problem(
                self.doc.joints[j].at,
                format!("{} {what}", self.joint_element(j)),
                format!("values must be finite numbers, found {values:?}"),
            ));
        }
    }

    /// The joint axis in base axes, normalised.
    fn axis(
        &self,
        j: usize,
        frame: &Transform,
        problems: &mut Vec<Diagnostic>,
    ) -> Option<[f64; 3]> {
        let local = self.urdf.joints[j].axis.xyz.0;
        let at = self.doc.joints[j].axis.or(self.doc.joints[j].at);
        let length = norm(local);
        if !length.is_finite() || length < MIN_AXIS_LENGTH {
            problems.push(problem(
                at,
                format!("{} <axis>", self.joint_element(j)),
                format!(
                    "xyz=\"{} {} {}\" is not a direction (zero or not finite); give the axis as a nonzero vector such as \"0 0 1\"",
                    local[0], local[1], local[2]
                ),
            ));
            return None;
        }
        // The loader's normalisation keeps unit vectors to the bit, so an axis
        // written by the exporter comes back unchanged.
        let world = mat_vec(&frame.rotation, normalise(local));
        Some(normalise(world))
    }

    /// The link's mass properties in base axes; `None` if it has no `<inertial>` or no mass.
    fn mass_part(
        &self,
        l: usize,
        frame: &Transform,
        problems: &mut Vec<Diagnostic>,
    ) -> Option<MassPart> {
        let inertial_at = self.doc.links[l].inertial?;
        let inertial = &self.urdf.links[l].inertial;
        let element = format!("link `{}` <inertial>", self.link_name(l));
        let i = &inertial.inertia;
        let values = [
            inertial.mass.value,
            i.ixx,
            i.iyy,
            i.izz,
            i.ixy,
            i.ixz,
            i.iyz,
            inertial.origin.xyz[0],
            inertial.origin.xyz[1],
            inertial.origin.xyz[2],
            inertial.origin.rpy[0],
            inertial.origin.rpy[1],
            inertial.origin.rpy[2],
        ];
        if values.iter().any(|v| !v.is_finite()) {
            problems.push(problem(
                Some(inertial_at),
                element,
                "mass, inertia and origin must be finite numbers",
            ));
            return None;
        }
        let mass = inertial.mass.value;
        if mass < 0.0 {
            problems.push(problem(
                Some(inertial_at),
                element,
                format!("<mass value=\"{mass}\"> is negative; masses are positive (kg)"),
            ));
            return None;
        }
        if mass == 0.0 {
            return None;
        }
        let tensor = [
            [i.ixx, i.ixy, i.ixz],
            [i.ixy, i.iyy, i.iyz],
            [i.ixz, i.iyz, i.izz],
        ];
        let inertial_frame = frame.compose(&Transform::from_xyz_rpy(
            inertial.origin.xyz.0,
            inertial.origin.rpy.0,
        ));
        Some(MassPart {
            mass,
            com: inertial_frame.translation,
            inertia: rotate_tensor(&inertial_frame.rotation, &tensor),
        })
    }

    /// Merges the links of body `k` exactly (parallel-axis theorem).
    fn merge(
        &self,
        k: usize,
        parts: &[(usize, MassPart)],
        j: usize,
        problems: &mut Vec<Diagnostic>,
    ) -> Option<MassPart> {
        let mass: f64 = parts.iter().map(|(_, p)| p.mass).sum();
        let child = self.child_of(j);
        if mass <= 0.0 {
            let missing = if self.doc.links[child].inertial.is_none() {
                "has no <inertial>"
            } else {
                "has zero mass"
            };
            problems.push(problem(
                self.doc.links[child].at,
                format!("link `{}`", self.link_name(child)),
                format!(
                    "moved by joint `{}` (joint {k} of the chain), it {missing} and nothing with mass is fixed to it; add an <inertial> with positive mass",
                    self.urdf.joints[j].name
                ),
            ));
            return None;
        }
        let com = scale(
            1.0 / mass,
            parts
                .iter()
                .fold([0.0; 3], |acc, (_, p)| add(acc, scale(p.mass, p.com))),
        );
        let inertia = parts.iter().fold([[0.0; 3]; 3], |acc, (_, p)| {
            mat_add(
                &mat_add(&acc, &p.inertia),
                &point_mass_inertia(p.mass, sub(p.com, com)),
            )
        });
        Some(MassPart { mass, com, inertia })
    }

    fn limits(
        &self,
        j: usize,
        problems: &mut Vec<Diagnostic>,
        notes: &mut Vec<String>,
    ) -> JointLimits {
        let joint = &self.urdf.joints[j];
        let Some(written) = &self.doc.joints[j].limit else {
            return JointLimits::default();
        };
        let element = format!("{} <limit>", self.joint_element(j));
        let limit = &joint.limit;
        let finite = |present: bool, v: f64| (present && v.is_finite()).then_some(v);
        let mut out = JointLimits::default();
        if joint.joint_type != urdf_rs::JointType::Continuous {
            out.lower = finite(written.lower, limit.lower);
            out.upper = finite(written.upper, limit.upper);
            if let (Some(lower), Some(upper)) = (out.lower, out.upper) {
                if lower > upper {
                    problems.push(problem(
                        written.at,
                        &element,
                        format!("lower=\"{lower}\" is above upper=\"{upper}\"; swap them"),
                    ));
                }
            }
        }
        for (name, present, value, slot) in [
            (
                "velocity",
                written.velocity,
                limit.velocity,
                &mut out.velocity,
            ),
            ("effort", written.effort, limit.effort, &mut out.effort),
        ] {
            match finite(present, value) {
                Some(v) if v < 0.0 => problems.push(problem(
                    written.at,
                    &element,
                    format!("{name}=\"{v}\" is negative; limits are magnitudes"),
                )),
                Some(0.0) => notes.push(format!(
                    "joint `{}`: {name}=\"0\" is read as \"no {name} limit\"",
                    joint.name
                )),
                v => *slot = v,
            }
        }
        out
    }
}

/// The registry name for a URDF robot name: its snake_case form, with `_robot`
/// appended when that is a Rust keyword or a reserved type name.
pub fn registry_name(urdf_name: &str) -> String {
    let name = snake_case(urdf_name);
    if robot_name_problem(&name).is_some() {
        format!("{name}_robot")
    } else {
        name
    }
}

/// A robot name in snake_case: `KukaIiwa-14` → `kuka_iiwa_14`.
pub fn snake_case(name: &str) -> String {
    let mut out = String::new();
    let mut previous: Option<char> = None;
    for c in name.chars() {
        if c.is_ascii_alphanumeric() {
            if c.is_ascii_uppercase()
                && previous.is_some_and(|p| p.is_ascii_lowercase() || p.is_ascii_digit())
            {
                out.push('_');
            }
            out.push(c.to_ascii_lowercase());
        } else if !out.ends_with('_') && !out.is_empty() {
            out.push('_');
        }
        previous = Some(c);
    }
    let trimmed = out.trim_end_matches('_').to_string();
    match trimmed.chars().next() {
        None => "imported_robot".to_string(),
        Some(c) if c.is_ascii_digit() => format!("robot_{trimmed}"),
        Some(_) => trimmed,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn snake_case_names() {
        assert_eq!(snake_case("KukaIiwa-14"), "kuka_iiwa_14");
        assert_eq!(snake_case("ur5e"), "ur5e");
        assert_eq!(snake_case("  my robot!! "), "my_robot");
        assert_eq!(snake_case("6dof"), "robot_6dof");
        assert_eq!(snake_case(""), "imported_robot");
        assert_eq!(registry_name("Type"), "type_robot");
        for name in ["KukaIiwa-14", "a__b", "x--", "Type", "UR5e_"] {
            assert!(robot_name_problem(&registry_name(name)).is_none(), "{name}");
        }
    }

    #[test]
    fn an_error_of_urdf_rs_is_quoted_so_that_no_message_ends_with_a_period() {
        // quick-xml (the scanner) accepts this attribute list, the XML reader of
        // urdf-rs stops at the `.` of `.ame`
        let text = r#"<robot .ame="r"><link name="a"/></robot>"#;
        let e = import_urdf_str(text, Path::new("r.urdf"), &ImportOptions::default()).unwrap_err();
        let message = e.problems()[0].message();
        assert!(
            message.starts_with("urdf-rs cannot read the file: `") && message.ends_with('`'),
            "{message}"
        );
        assert!(!message.contains('\n'), "{message}");
    }
}
