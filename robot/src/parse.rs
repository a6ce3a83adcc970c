//! Robot files: the YAML tree (read by [`crate::yaml`]) → raw robot document with
//! source positions (the format is documented in `robots/README.md`).
//!
//! [`parse_robot`] reads the tree into [`RawRobot`]: it checks every mapping for
//! unknown, duplicate and missing fields, every value for its type, and records each
//! problem in [`Diagnostics`] without stopping, so that all problems of a file are
//! reported at once. Fields it could not read are `None` in the raw document.
//!
//! Semantic checks (positive masses, positive definite inertia, names, ...) belong to
//! [`crate::validate`].

use crate::diagnostic::{Diagnostics, SourcePos};
use crate::model::JointKind;
use crate::yaml::{
    describe, field, parse_yaml, short, suggest, FieldSpec, Fields, Node, NodeKind, Scalar,
    ScalarValue,
};

// ---------------------------------------------------------------------------------
// Raw robot document
// ---------------------------------------------------------------------------------

/// A value read from the file with where it was and the field path that leads to it.
#[derive(Clone, Debug, PartialEq)]
pub struct Spanned<T> {
    /// The value read.
    pub value: T,
    /// Where it was written.
    pub pos: SourcePos,
    /// The field path leading to it, e.g. `links[1].body.mass`.
    pub path: String,
}

/// Three numbers `[x, y, z]`, each with its own position.
pub type RawVec3 = Spanned<[Spanned<f64>; 3]>;

/// The robot document as written. `None` fields were absent or could not be read (in
/// the latter case a diagnostic has been recorded).
#[derive(Clone, Debug, PartialEq)]
pub struct RawRobot {
    /// Where the document starts.
    pub pos: SourcePos,
    /// `name:`, the robot's snake_case name.
    pub name: Option<Spanned<String>>,
    /// `gravity:` in m/s^2.
    pub gravity: Option<RawVec3>,
    /// `links:`, base first.
    pub links: Option<Spanned<Vec<RawLink>>>,
    /// Absent means [`crate::canonical::DEFAULT_SNAP_TOLERANCE`].
    pub snap_tolerance: Option<Spanned<f64>>,
}

#[derive(Clone, Debug, PartialEq)]
/// One entry of `links:` as written.
pub struct RawLink {
    /// Where the entry starts.
    pub pos: SourcePos,
    /// Its field path, e.g. `links[1]`.
    pub path: String,
    /// `name:`
    pub name: Option<Spanned<String>>,
    /// `joint:`
    pub joint: Option<RawJoint>,
    /// `armature:` in kg m^2 (kg for a prismatic joint).
    pub armature: Option<Spanned<f64>>,
    /// `body:` (explicit inertial parameters).
    pub body: Option<RawBody>,
    /// `frustum:` (a shape the body is computed from).
    pub frustum: Option<RawFrustum>,
}

#[derive(Clone, Debug, PartialEq)]
/// A link's `joint:` mapping as written.
pub struct RawJoint {
    /// Where the mapping starts.
    pub pos: SourcePos,
    /// Its field path, e.g. `links[1].joint`.
    pub path: String,
    /// `type:`, revolute or prismatic.
    pub kind: Option<Spanned<JointKind>>,
    /// `axis:`, normalised by validation.
    pub axis: Option<RawVec3>,
    /// Absent means `[0, 0, 0]`.
    pub origin: Option<RawVec3>,
    /// `limits:`
    pub limits: Option<RawLimits>,
}

#[derive(Clone, Debug, PartialEq)]
/// A joint's `limits:` mapping as written.
pub struct RawLimits {
    /// Where the mapping starts.
    pub pos: SourcePos,
    /// Its field path, e.g. `links[1].joint.limits`.
    pub path: String,
    /// `lower:` in rad (m for prismatic).
    pub lower: Option<Spanned<f64>>,
    /// `upper:` in rad (m for prismatic).
    pub upper: Option<Spanned<f64>>,
    /// `velocity:` in rad/s (m/s).
    pub velocity: Option<Spanned<f64>>,
    /// `effort:` in N m (N).
    pub effort: Option<Spanned<f64>>,
}

#[derive(Clone, Debug, PartialEq)]
/// A link's `body:` mapping as written.
pub struct RawBody {
    /// Where the mapping starts.
    pub pos: SourcePos,
    /// Its field path, e.g. `links[1].body`.
    pub path: String,
    /// `mass:` in kg.
    pub mass: Option<Spanned<f64>>,
    /// `com:` relative to the joint point, in m.
    pub com: Option<RawVec3>,
    /// `inertia:`, central, in kg m^2.
    pub inertia: Option<RawInertia>,
}

#[derive(Clone, Debug, PartialEq)]
/// A body's `inertia:` as written.
pub struct RawInertia {
    /// Where the value starts.
    pub pos: SourcePos,
    /// Its field path, e.g. `links[1].body.inertia`.
    pub path: String,
    /// Components or a full matrix.
    pub form: InertiaForm,
}

#[derive(Clone, Debug, PartialEq)]
/// The two ways to write an inertia tensor.
pub enum InertiaForm {
    /// `{xx, yy, zz, xy, xz, yz}`; the products default to zero when absent.
    Components {
        /// `J_xx` in kg m^2.
        xx: Option<Spanned<f64>>,
        /// `J_yy` in kg m^2.
        yy: Option<Spanned<f64>>,
        /// `J_zz` in kg m^2.
        zz: Option<Spanned<f64>>,
        /// `J_xy = -∫xy dm` in kg m^2.
        xy: Option<Spanned<f64>>,
        /// `J_xz = -∫xz dm` in kg m^2.
        xz: Option<Spanned<f64>>,
        /// `J_yz = -∫yz dm` in kg m^2.
        yz: Option<Spanned<f64>>,
    },
    /// A full 3x3 matrix, row by row (must be symmetric).
    Matrix([[Spanned<f64>; 3]; 3]),
}

#[derive(Clone, Debug, PartialEq)]
/// A link's `frustum:` mapping as written.
pub struct RawFrustum {
    /// Where the mapping starts.
    pub pos: SourcePos,
    /// Its field path, e.g. `links[1].frustum`.
    pub path: String,
    /// `direction:` from the joint point towards the tip.
    pub direction: Option<RawVec3>,
    /// `length:` in m.
    pub length: Option<Spanned<f64>>,
    /// `base_radius:` at the joint end, in m.
    pub base_radius: Option<Spanned<f64>>,
    /// `tip_radius:` at the far end, in m.
    pub tip_radius: Option<Spanned<f64>>,
    /// Exactly one of `mass` and `density` is given (checked here).
    pub mass: Option<Spanned<f64>>,
    /// `density:` in kg/m^3.
    pub density: Option<Spanned<f64>>,
}

// ---------------------------------------------------------------------------------
// Field specifications (also the text of "missing field" and "unknown field" help)
// ---------------------------------------------------------------------------------
/// The fields of a robot file's top-level mapping.
pub const ROBOT_FIELDS: &[FieldSpec] = &[
    field(
        "name",
        "the robot's snake_case name, e.g. `name: paper_arm`",
    ),
    field(
        "gravity",
        "the gravity vector in m/s^2, e.g. `gravity: [0.0, 0.0, -9.81]`",
    ),
    field("links", "the list of links, base first"),
    field(
        "snap_tolerance",
        "relative tolerance below which geometry is set to exact zeros (docs/method.md §1.16), default 1e-9, 0 turns it off",
    ),
];
/// The fields of an entry of `links:`.
pub const LINK_FIELDS: &[FieldSpec] = &[
    field("name", "the link's name, e.g. `name: link1`"),
    field("joint", "the joint that moves this link, e.g. `joint: { type: revolute, axis: [0, 0, 1], origin: [0, 0, 0] }`"),
    field("armature", "reflected rotor inertia in kg m^2 (or kg for a prismatic joint), default 0"),
    field("body", "explicit inertial parameters `{ mass, com, inertia }`"),
    field("frustum", "a truncated-cone shape `{ direction, length, base_radius, tip_radius, mass }`"),
];
/// The fields of a link's `joint:`.
pub const JOINT_FIELDS: &[FieldSpec] = &[
    field("type", "`revolute` or `prismatic`"),
    field(
        "axis",
        "the joint axis in reference axes, e.g. `axis: [0, 0, 1]`",
    ),
    field(
        "origin",
        "the joint point relative to the previous joint's point in m, default [0, 0, 0]",
    ),
    field("limits", "optional `{ lower, upper, velocity, effort }`"),
];
/// The fields of a joint's `limits:`.
pub const LIMIT_FIELDS: &[FieldSpec] = &[
    field("lower", "lower position limit in rad (m for prismatic)"),
    field("upper", "upper position limit in rad (m for prismatic)"),
    field("velocity", "velocity limit in rad/s (m/s), positive"),
    field("effort", "effort limit in N m (N), positive"),
];
/// The fields of a link's `body:`.
pub const BODY_FIELDS: &[FieldSpec] = &[
    field("mass", "the link's mass in kg, positive"),
    field(
        "com",
        "the centre of mass relative to the joint point in m, e.g. `com: [0.1, 0.0, 0.0]`",
    ),
    field(
        "inertia",
        "the central inertia tensor in kg m^2, `{ xx, yy, zz, xy, xz, yz }` or a 3x3 matrix",
    ),
];
/// The fields of an `inertia:` written as components.
pub const INERTIA_FIELDS: &[FieldSpec] = &[
    field("xx", "tensor entry J_xx in kg m^2"),
    field("yy", "tensor entry J_yy in kg m^2"),
    field("zz", "tensor entry J_zz in kg m^2"),
    field("xy", "tensor entry J_xy in kg m^2 (= -∫xy dm), default 0"),
    field("xz", "tensor entry J_xz in kg m^2 (= -∫xz dm), default 0"),
    field("yz", "tensor entry J_yz in kg m^2 (= -∫yz dm), default 0"),
];
/// The fields of a link's `frustum:`.
pub const FRUSTUM_FIELDS: &[FieldSpec] = &[
    field(
        "direction",
        "unit vector from the joint point towards the tip, e.g. `direction: [1, 0, 0]`",
    ),
    field("length", "length in m, positive"),
    field("base_radius", "radius at the joint end in m, positive"),
    field("tip_radius", "radius at the far end in m, positive"),
    field("mass", "mass in kg (or give `density`)"),
    field("density", "density in kg/m^3 (or give `mass`)"),
];

fn read_number(node: &Node, path: &str, diags: &mut Diagnostics) -> Option<Spanned<f64>> {
    match &node.kind {
        NodeKind::Scalar(Scalar {
            value: ScalarValue::Number(x),
            text,
        }) if x.is_infinite() && !text.to_ascii_lowercase().contains("inf") => {
            diags.error_help(
                node.pos,
                path,
                format!("number {} is out of range (beyond ±1.8e308)", short(text)),
                "robot values are finite; check the exponent",
            );
            None
        }
        NodeKind::Scalar(Scalar {
            value: ScalarValue::Number(x),
            ..
        }) => Some(Spanned {
            value: *x,
            pos: node.pos,
            path: path.to_owned(),
        }),
        _ => {
            diags.error_help(
                node.pos,
                path,
                format!("expected a number, found {}", describe(node)),
                "write the value as a plain number, e.g. `0.5` (without quotes)",
            );
            None
        }
    }
}

fn read_string(node: &Node, path: &str, diags: &mut Diagnostics) -> Option<Spanned<String>> {
    match &node.kind {
        NodeKind::Scalar(Scalar {
            text,
            value: ScalarValue::String,
        }) => Some(Spanned {
            value: text.clone(),
            pos: node.pos,
            path: path.to_owned(),
        }),
        _ => {
            diags.error_help(
                node.pos,
                path,
                format!("expected a name (a string), found {}", describe(node)),
                "write a name such as `link1`; quote it if it looks like a number or a boolean",
            );
            None
        }
    }
}

fn read_vec3(node: &Node, path: &str, diags: &mut Diagnostics) -> Option<RawVec3> {
    let NodeKind::Seq(items) = &node.kind else {
        diags.error_help(
            node.pos,
            path,
            format!(
                "expected a list of 3 numbers [x, y, z], found {}",
                describe(node)
            ),
            "write the vector as `[x, y, z]`, e.g. `[0.0, 0.0, 1.0]`",
        );
        return None;
    };
    if items.len() != 3 {
        diags.error_help(
            node.pos,
            path,
            format!("expected 3 numbers [x, y, z], found {}", items.len()),
            "write the vector as `[x, y, z]`, e.g. `[0.0, 0.0, 1.0]`",
        );
        return None;
    }
    let x = read_number(&items[0], &format!("{path}[0]"), diags);
    let y = read_number(&items[1], &format!("{path}[1]"), diags);
    let z = read_number(&items[2], &format!("{path}[2]"), diags);
    Some(Spanned {
        value: [x?, y?, z?],
        pos: node.pos,
        path: path.to_owned(),
    })
}

fn read_matrix3(
    node: &Node,
    path: &str,
    diags: &mut Diagnostics,
) -> Option<[[Spanned<f64>; 3]; 3]> {
    let help = "write the matrix row by row: `[[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]`";
    let NodeKind::Seq(rows) = &node.kind else {
        return None;
    };
    if rows.len() != 3 {
        diags.error_help(
            node.pos,
            path,
            format!("expected a 3x3 matrix (3 rows), found {} rows", rows.len()),
            help,
        );
        return None;
    }
    let mut out: Vec<[Spanned<f64>; 3]> = Vec::with_capacity(3);
    let mut ok = true;
    for (r, row) in rows.iter().enumerate() {
        let row_path = format!("{path}[{r}]");
        let cells = match &row.kind {
            NodeKind::Seq(cells) if cells.len() == 3 => cells,
            _ => {
                let found = match &row.kind {
                    NodeKind::Seq(cells) => format!("a row of {} numbers", cells.len()),
                    _ => describe(row),
                };
                diags.error_help(
                    row.pos,
                    &row_path,
                    format!("expected a row of 3 numbers, found {found}"),
                    help,
                );
                ok = false;
                continue;
            }
        };
        let a = read_number(&cells[0], &format!("{row_path}[0]"), diags);
        let b = read_number(&cells[1], &format!("{row_path}[1]"), diags);
        let c = read_number(&cells[2], &format!("{row_path}[2]"), diags);
        match (a, b, c) {
            (Some(a), Some(b), Some(c)) => out.push([a, b, c]),
            _ => ok = false,
        }
    }
    if !ok {
        return None;
    }
    let mut it = out.into_iter();
    Some([it.next()?, it.next()?, it.next()?])
}

/// Reads robot text into the raw document, recording every problem in `diags`.
/// Returns `None` only when the text is not a YAML mapping at all.
pub fn parse_robot(text: &str, diags: &mut Diagnostics) -> Option<RawRobot> {
    let documents = match parse_yaml(text) {
        Ok(docs) => docs,
        Err(problem) => {
            let d =
                crate::diagnostic::Diagnostic::at(diags.file(), problem.pos, "", problem.message);
            diags.push(match problem.help {
                Some(h) => d.with_help(h),
                None => d,
            });
            return None;
        }
    };
    let Some(root) = documents.first() else {
        diags.error_help(
            SourcePos::new(1, 1),
            "",
            "file holds no robot (it is empty)",
            "a robot file is a mapping with `name`, `gravity` and `links`; see robots/README.md",
        );
        return None;
    };
    if let Some(second) = documents.get(1) {
        diags.error_help(
            second.pos,
            "",
            format!(
                "file holds {} yaml documents, a robot file holds one",
                documents.len()
            ),
            "put each robot in its own file and remove the `---` separators",
        );
    }
    if matches!(
        &root.kind,
        NodeKind::Scalar(Scalar {
            value: ScalarValue::Null,
            ..
        })
    ) {
        diags.error_help(
            root.pos,
            "",
            "file holds no robot (it is empty)",
            "a robot file is a mapping with `name`, `gravity` and `links`; see robots/README.md",
        );
        return None;
    }
    let mut fields = Fields::open(root, "", "a robot", ROBOT_FIELDS, diags)?;
    let name = fields
        .required("name", diags)
        .and_then(|n| read_string(n, "name", diags));
    let gravity = fields
        .required("gravity", diags)
        .and_then(|n| read_vec3(n, "gravity", diags));
    let links = fields
        .required("links", diags)
        .and_then(|n| read_links(n, diags));
    let snap_tolerance = fields
        .optional("snap_tolerance")
        .and_then(|n| read_number(n, "snap_tolerance", diags));
    fields.finish(diags);
    Some(RawRobot {
        pos: root.pos,
        name,
        gravity,
        links,
        snap_tolerance,
    })
}

fn read_links(node: &Node, diags: &mut Diagnostics) -> Option<Spanned<Vec<RawLink>>> {
    let NodeKind::Seq(items) = &node.kind else {
        diags.error_help(
            node.pos,
            "links",
            format!("expected a list of links, found {}", describe(node)),
            "write each link as a list item starting with `- name: ...`",
        );
        return None;
    };
    let links = items
        .iter()
        .enumerate()
        .filter_map(|(i, item)| read_link(item, &format!("links[{i}]"), diags))
        .collect();
    Some(Spanned {
        value: links,
        pos: node.pos,
        path: "links".into(),
    })
}

fn read_link(node: &Node, path: &str, diags: &mut Diagnostics) -> Option<RawLink> {
    let mut f = Fields::open(node, path, "a link", LINK_FIELDS, diags)?;
    let name = f
        .required("name", diags)
        .and_then(|n| read_string(n, &f.path_of("name"), diags));
    let joint = f
        .required("joint", diags)
        .and_then(|n| read_joint(n, &f.path_of("joint"), diags));
    let armature = f
        .optional("armature")
        .and_then(|n| read_number(n, &f.path_of("armature"), diags));
    let body_entry = f.get("body");
    let frustum_entry = f.get("frustum");
    let (body, frustum) = match (body_entry, frustum_entry) {
        (Some(b), Some(fr)) => {
            let later = if fr.key_pos > b.key_pos { fr } else { b };
            diags.error_help(
                later.key_pos,
                path,
                "link has both `body` and `frustum`",
                "give the inertial parameters either explicitly (`body`) or as a shape (`frustum`), not both",
            );
            (None, None)
        }
        (None, None) => {
            diags.error_help(
                node.pos,
                path,
                "link has neither `body` nor `frustum`",
                "add `body: { mass, com, inertia }` or `frustum: { direction, length, base_radius, tip_radius, mass }`",
            );
            (None, None)
        }
        (Some(b), None) => (read_body(&b.value, &f.path_of("body"), diags), None),
        (None, Some(fr)) => (None, read_frustum(&fr.value, &f.path_of("frustum"), diags)),
    };
    f.finish(diags);
    Some(RawLink {
        pos: node.pos,
        path: path.to_owned(),
        name,
        joint,
        armature,
        body,
        frustum,
    })
}

fn read_joint(node: &Node, path: &str, diags: &mut Diagnostics) -> Option<RawJoint> {
    let mut f = Fields::open(node, path, "a joint", JOINT_FIELDS, diags)?;
    let kind = f
        .required("type", diags)
        .and_then(|n| read_joint_kind(n, &f.path_of("type"), diags));
    let axis = f
        .required("axis", diags)
        .and_then(|n| read_vec3(n, &f.path_of("axis"), diags));
    let origin = f
        .optional("origin")
        .and_then(|n| read_vec3(n, &f.path_of("origin"), diags));
    let limits = f
        .optional("limits")
        .and_then(|n| read_limits(n, &f.path_of("limits"), diags));
    f.finish(diags);
    Some(RawJoint {
        pos: node.pos,
        path: path.to_owned(),
        kind,
        axis,
        origin,
        limits,
    })
}

const JOINT_KINDS: [JointKind; 2] = [JointKind::Revolute, JointKind::Prismatic];

fn read_joint_kind(node: &Node, path: &str, diags: &mut Diagnostics) -> Option<Spanned<JointKind>> {
    let valid = "valid joint types: revolute, prismatic";
    let NodeKind::Scalar(Scalar {
        text,
        value: ScalarValue::String,
    }) = &node.kind
    else {
        diags.error_help(
            node.pos,
            path,
            format!("expected a joint type, found {}", describe(node)),
            valid,
        );
        return None;
    };
    if let Some(kind) = JOINT_KINDS.into_iter().find(|k| k.as_str() == text) {
        return Some(Spanned {
            value: kind,
            pos: node.pos,
            path: path.to_owned(),
        });
    }
    let help = match suggest(text, JOINT_KINDS.iter().map(|k| k.as_str())) {
        Some(s) => format!("did you mean `{s}`? {valid}"),
        None => valid.to_owned(),
    };
    diags.error_help(
        node.pos,
        path,
        format!("unknown joint type `{}`", short(text)),
        help,
    );
    None
}

fn read_limits(node: &Node, path: &str, diags: &mut Diagnostics) -> Option<RawLimits> {
    let mut f = Fields::open(node, path, "joint limits", LIMIT_FIELDS, diags)?;
    let num = |f: &mut Fields<'_>, name: &str, diags: &mut Diagnostics| {
        f.optional(name)
            .and_then(|n| read_number(n, &f.path_of(name), diags))
    };
    let lower = num(&mut f, "lower", diags);
    let upper = num(&mut f, "upper", diags);
    let velocity = num(&mut f, "velocity", diags);
    let effort = num(&mut f, "effort", diags);
    f.finish(diags);
    Some(RawLimits {
        pos: node.pos,
        path: path.to_owned(),
        lower,
        upper,
        velocity,
        effort,
    })
}

fn read_body(node: &Node, path: &str, diags: &mut Diagnostics) -> Option<RawBody> {
    let mut f = Fields::open(node, path, "a body", BODY_FIELDS, diags)?;
    let mass = f
        .required("mass", diags)
        .and_then(|n| read_number(n, &f.path_of("mass"), diags));
    let com = f
        .required("com", diags)
        .and_then(|n| read_vec3(n, &f.path_of("com"), diags));
    let inertia = f
        .required("inertia", diags)
        .and_then(|n| read_inertia(n, &f.path_of("inertia"), diags));
    f.finish(diags);
    Some(RawBody {
        pos: node.pos,
        path: path.to_owned(),
        mass,
        com,
        inertia,
    })
}

fn read_inertia(node: &Node, path: &str, diags: &mut Diagnostics) -> Option<RawInertia> {
    let form = match &node.kind {
        NodeKind::Seq(_) => InertiaForm::Matrix(read_matrix3(node, path, diags)?),
        NodeKind::Map(_) => {
            let mut f = Fields::open(node, path, "an inertia tensor", INERTIA_FIELDS, diags)?;
            let req = |f: &mut Fields<'_>, name: &str, diags: &mut Diagnostics| {
                f.required(name, diags)
                    .and_then(|n| read_number(n, &f.path_of(name), diags))
            };
            let xx = req(&mut f, "xx", diags);
            let yy = req(&mut f, "yy", diags);
            let zz = req(&mut f, "zz", diags);
            let opt = |f: &mut Fields<'_>, name: &str, diags: &mut Diagnostics| {
                f.optional(name)
                    .and_then(|n| read_number(n, &f.path_of(name), diags))
            };
            let xy = opt(&mut f, "xy", diags);
            let xz = opt(&mut f, "xz", diags);
            let yz = opt(&mut f, "yz", diags);
            f.finish(diags);
            InertiaForm::Components {
                xx,
                yy,
                zz,
                xy,
                xz,
                yz,
            }
        }
        NodeKind::Scalar(_) => {
            diags.error_help(
                node.pos,
                path,
                format!("expected an inertia tensor, found {}", describe(node)),
                "write `{ xx: .., yy: .., zz: .., xy: .., xz: .., yz: .. }` or a 3x3 matrix `[[..], [..], [..]]`",
            );
            return None;
        }
    };
    Some(RawInertia {
        pos: node.pos,
        path: path.to_owned(),
        form,
    })
}

fn read_frustum(node: &Node, path: &str, diags: &mut Diagnostics) -> Option<RawFrustum> {
    let mut f = Fields::open(node, path, "a frustum", FRUSTUM_FIELDS, diags)?;
    let direction = f
        .required("direction", diags)
        .and_then(|n| read_vec3(n, &f.path_of("direction"), diags));
    let req = |f: &mut Fields<'_>, name: &str, diags: &mut Diagnostics| {
        f.required(name, diags)
            .and_then(|n| read_number(n, &f.path_of(name), diags))
    };
    let length = req(&mut f, "length", diags);
    let base_radius = req(&mut f, "base_radius", diags);
    let tip_radius = req(&mut f, "tip_radius", diags);
    let mass_entry = f.get("mass");
    let density_entry = f.get("density");
    let (mass, density) = match (mass_entry, density_entry) {
        (Some(m), Some(d)) => {
            let later = if d.key_pos > m.key_pos { d } else { m };
            diags.error_help(
                later.key_pos,
                &f.path_of(&later.key),
                "frustum has both `mass` and `density`",
                "give either the mass (kg) or the density (kg/m^3), not both",
            );
            (None, None)
        }
        (None, None) => {
            diags.error_help(
                node.pos,
                path,
                "missing field `mass` or `density`",
                "add `mass:` in kg or `density:` in kg/m^3",
            );
            (None, None)
        }
        (Some(m), None) => (read_number(&m.value, &f.path_of("mass"), diags), None),
        (None, Some(d)) => (None, read_number(&d.value, &f.path_of("density"), diags)),
    };
    f.finish(diags);
    Some(RawFrustum {
        pos: node.pos,
        path: path.to_owned(),
        direction,
        length,
        base_radius,
        tip_radius,
        mass,
        density,
    })
}
