//! Validate stage: raw robot document → [`Robot`] (docs/method.md §1 for the
//! meaning of every quantity, docs/method.md §1.15 for frustums).
//!
//! Every check records its problem in [`Diagnostics`] with the position and field
//! path of the offending value and carries on, so that one run reports all problems of
//! a file. A [`Robot`] is returned only when the whole document is valid; then every
//! number in it is finite, axes and frustum directions are unit vectors, masses are
//! positive, inertia tensors are symmetric positive definite and satisfy the triangle
//! inequality, armatures are non-negative and joint limits are ordered. Its geometry is
//! then canonicalised ([`crate::canonical`], docs/method.md §1.16): each value snapped
//! to zero is reported as a warning at its position.

use std::path::Path;

use crate::canonical::{snap_geometry, SnapField, DEFAULT_SNAP_TOLERANCE, MAX_SNAP_TOLERANCE};
use crate::diagnostic::{Diagnostics, SourcePos};
use crate::model::{Body, Joint, JointLimits, Link, Robot, Shape};
use crate::parse::{
    InertiaForm, RawBody, RawFrustum, RawInertia, RawJoint, RawLimits, RawLink, RawRobot, RawVec3,
    Spanned,
};
use crate::shapes::Frustum;
use crate::yaml::fmt_number;

/// Rust keywords (strict, reserved and edition-dependent): a robot's name becomes a
/// module-level identifier in the generated crate.
pub const RUST_KEYWORDS: &[&str] = &[
    "as", "break", "const", "continue", "crate", "else", "enum", "extern", "false", "fn", "for",
    "if", "impl", "in", "let", "loop", "match", "mod", "move", "mut", "pub", "ref", "return",
    "self", "static", "struct", "super", "trait", "true", "type", "unsafe", "use", "where",
    "while", "async", "await", "dyn", "abstract", "become", "box", "do", "final", "macro",
    "override", "priv", "typeof", "unsized", "virtual", "yield", "try", "gen",
];

/// An item at the root of the `generated` crate, besides the robots' own types.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GeneratedItem {
    /// The item's name, e.g. `RobotModel`.
    pub name: &'static str,
    /// Whether the generated robot code names it unqualified: the emitted
    /// `use crate::{…}` lists exactly these.
    pub imported: bool,
}

const fn item(name: &'static str, imported: bool) -> GeneratedItem {
    GeneratedItem { name, imported }
}

/// Every item at the root of the `generated` crate besides the robots' own types: the
/// one list that both the emitted `use crate::{…}` and the robot-name check come from.
/// A robot's CamelCase type name must be none of them (a test compares this list with
/// the items the crate really defines).
pub const GENERATED_CRATE_ITEMS: &[GeneratedItem] = &[
    item("Dyn", false),
    item("DynRobot", false),
    item("RobotInfo", false),
    item("RobotVisitor", false),
    item("info", false),
    item("ROBOTS", false),
    item("visit_robot", false),
    item("Scalar", true),
    item("JointKind", true),
    item("JointTrig", true),
    item("LinkParams", true),
    item("Params", true),
    item("Pose", true),
    item("LinkShape", true),
    item("JointInfo", true),
    item("RobotModel", true),
    item("InverseDynamicsDerivatives", true),
    item("KernelOps", true),
    item("ForwardDynamicsDerivatives", false),
    item("DynDerivatives", false),
];

/// `paper_arm` → `PaperArm`, `planar_2link` → `Planar2link`: the name of the robot's
/// unit struct in the generated crate.
pub fn camel_case(name: &str) -> String {
    let mut out = String::with_capacity(name.len());
    let mut upper = true;
    for c in name.chars() {
        if c == '_' {
            upper = true;
        } else if upper {
            out.extend(c.to_uppercase());
            upper = false;
        } else {
            out.push(c);
        }
    }
    out
}

/// `Some(problem)` when `name` cannot be a robot name.
pub fn robot_name_problem(name: &str) -> Option<(String, String)> {
    let snake = name.split('_').all(|part| {
        !part.is_empty()
            && part
                .chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit())
    }) && name.starts_with(|c: char| c.is_ascii_lowercase());
    if !snake {
        return Some((
            format!("robot name `{name}` is not a snake_case identifier"),
            format!(
                "use lowercase ascii letters, digits and single underscores, starting with a letter, e.g. `{}`",
                snake_suggestion(name)
            ),
        ));
    }
    if RUST_KEYWORDS.contains(&name) {
        return Some((
            format!("robot name `{name}` is a rust keyword"),
            format!("choose another name, e.g. `{name}_arm`"),
        ));
    }
    let camel = camel_case(name);
    if GENERATED_CRATE_ITEMS.iter().any(|i| i.name == camel) {
        return Some((
            format!("robot name `{name}` would clash with `generated::{camel}`"),
            format!("choose another name, e.g. `{name}_arm`"),
        ));
    }
    None
}

fn snake_suggestion(name: &str) -> String {
    let mut out = String::new();
    let mut prev_lower = false;
    for c in name.chars() {
        if c.is_ascii_alphanumeric() {
            if c.is_ascii_uppercase() && prev_lower {
                out.push('_');
            }
            out.push(c.to_ascii_lowercase());
            prev_lower = c.is_ascii_lowercase() || c.is_ascii_digit();
        } else {
            if !out.ends_with('_') && !out.is_empty() {
                out.push('_');
            }
            prev_lower = false;
        }
    }
    let out = out.trim_matches('_').to_owned();
    match out.chars().next() {
        None => "my_robot".to_owned(),
        Some(c) if !c.is_ascii_lowercase() => format!("robot_{out}"),
        Some(_) => out,
    }
}

/// Validates a raw document. `None` when any problem was found (in this stage or
/// before it: a robot is only built from a document without diagnostics).
pub fn validate(raw: &RawRobot, source: &Path, diags: &mut Diagnostics) -> Option<Robot> {
    let name = raw.name.as_ref().and_then(|n| {
        if let Some((message, help)) = robot_name_problem(&n.value) {
            diags.error_help(n.pos, &n.path, message, help);
            None
        } else {
            Some(n.value.clone())
        }
    });

    let gravity = raw.gravity.as_ref().and_then(|g| finite_vec3(g, diags));

    let mut links = Vec::new();
    let mut links_ok = true;
    if let Some(raw_links) = &raw.links {
        if raw_links.value.len() > MAX_JOINTS {
            diags.error_help(
                raw_links.pos,
                &raw_links.path,
                format!(
                    "robot has {} joints, more than the {MAX_JOINTS} the generator supports",
                    raw_links.value.len()
                ),
                format!(
                    "the generated dynamics grow quickly with the joints (a {MAX_JOINTS}-joint chain takes about 40 s and 0.9 GB to compile); split the robot or lock joints"
                ),
            );
            links_ok = false;
        }
        if raw_links.value.is_empty() {
            diags.error_help(
                raw_links.pos,
                &raw_links.path,
                "robot has no links (the chain is empty)",
                "add at least one link with `name`, `joint` and `body` or `frustum`",
            );
            links_ok = false;
        }
        let mut seen: Vec<&Spanned<String>> = Vec::new();
        for link in &raw_links.value {
            if let Some(name) = &link.name {
                if name.value.trim().is_empty() {
                    diags.error_help(
                        name.pos,
                        &name.path,
                        "link name is empty",
                        "give every link a name, e.g. `name: link1`",
                    );
                } else if name.value.chars().any(char::is_control) {
                    diags.error_help(
                        name.pos,
                        &name.path,
                        "link name holds a control character (a line break, a tab, a NUL, ...)",
                        "link names go into comments, URDF and the viewer; use letters, digits, `_`, `-` or `.`",
                    );
                } else if let Some(first) = seen.iter().find(|s| s.value == name.value) {
                    diags.error_help(
                        name.pos,
                        &name.path,
                        format!(
                            "duplicate link name `{}` (also used at line {})",
                            name.value, first.pos.line
                        ),
                        "give every link a distinct name",
                    );
                } else {
                    seen.push(name);
                }
            }
            match validate_link(link, diags) {
                Some(l) => links.push(l),
                None => links_ok = false,
            }
        }
    }

    let tolerance = snap_tolerance(raw, diags);
    if !diags.is_empty() || !links_ok {
        return None;
    }
    let mut robot = Robot {
        name: name?,
        source: source.to_path_buf(),
        gravity: gravity?,
        links,
        snap_tolerance: tolerance?,
    };
    for snap in snap_geometry(&mut robot) {
        let (pos, path) = snap_location(raw, snap.field);
        let warning = diags.diagnostic(pos, &path, snap.message()).with_help(
            "write exact zeros in the file to silence this, or set `snap_tolerance` (0 turns snapping off; docs/method.md §1.16)",
        );
        diags.push(warning.as_warning());
    }
    Some(robot)
}

/// The file's `snap_tolerance`, or the default; `None` (with a diagnostic) when it is
/// out of range.
fn snap_tolerance(raw: &RawRobot, diags: &mut Diagnostics) -> Option<f64> {
    let Some(t) = &raw.snap_tolerance else {
        return Some(DEFAULT_SNAP_TOLERANCE);
    };
    if (0.0..=MAX_SNAP_TOLERANCE).contains(&t.value) {
        return Some(t.value);
    }
    diags.error_help(
        t.pos,
        &t.path,
        format!(
            "snap tolerance must be between 0 and {MAX_SNAP_TOLERANCE:e}, found {}",
            fmt_number(t.value)
        ),
        format!("leave it out for the default {DEFAULT_SNAP_TOLERANCE:e}, or give 0 to turn snapping off"),
    );
    None
}

/// Where the value a snap changed is written: the field itself, or the frustum that
/// a link's centre of mass and inertia are computed from.
fn snap_location(raw: &RawRobot, field: SnapField) -> (SourcePos, String) {
    let whole = || (raw.pos, String::new());
    let Some(link) = field.link().and_then(|i| raw.links.as_ref()?.value.get(i)) else {
        return match (&raw.gravity, field) {
            (Some(g), SnapField::Gravity) => (g.pos, g.path.clone()),
            _ => whole(),
        };
    };
    let at_vec = |v: &Option<RawVec3>| v.as_ref().map(|v| (v.pos, v.path.clone()));
    let frustum = link.frustum.as_ref().map(|f| (f.pos, f.path.clone()));
    let joint = link.joint.as_ref();
    let body = link.body.as_ref();
    let found = match field {
        SnapField::Gravity => None,
        SnapField::Axis(_) => joint.and_then(|j| at_vec(&j.axis)),
        SnapField::Origin(_) => joint.and_then(|j| at_vec(&j.origin)),
        SnapField::Com(_) => body.and_then(|b| at_vec(&b.com)).or(frustum),
        SnapField::Inertia(_) => body
            .and_then(|b| b.inertia.as_ref().map(|j| (j.pos, j.path.clone())))
            .or(frustum),
        SnapField::FrustumDirection(_) => link
            .frustum
            .as_ref()
            .and_then(|f| at_vec(&f.direction))
            .or(frustum),
    };
    found.unwrap_or((link.pos, link.path.clone()))
}

fn validate_link(raw: &RawLink, diags: &mut Diagnostics) -> Option<Link> {
    let joint = raw.joint.as_ref().and_then(|j| validate_joint(j, diags));
    let armature = match &raw.armature {
        None => Some(0.0),
        Some(a) => finite(a, diags).and_then(|v| {
            if v < 0.0 {
                diags.error_help(
                    a.pos,
                    &a.path,
                    format!("armature must not be negative, found {}", fmt_number(v)),
                    "give the reflected rotor inertia (rotor inertia × gear ratio²) in kg m^2, or leave it out for 0",
                );
                None
            } else {
                Some(v)
            }
        }),
    };
    let (body, shape) = if let Some(b) = &raw.body {
        (validate_body(b, diags), None)
    } else if let Some(f) = &raw.frustum {
        match validate_frustum(f, diags) {
            Some((body, shape)) => (Some(body), Some(shape)),
            None => (None, None),
        }
    } else {
        (None, None)
    };
    Some(Link {
        name: raw.name.as_ref()?.value.clone(),
        joint: joint?,
        armature: armature?,
        body: body?,
        shape,
    })
}

/// Most joints of a robot: a 20-joint chain's generated crate compiles in 35–45 s and
/// 0.9 GB (its giant kernels in parts; 2-core machine, loaded); the code grows much
/// faster than the joint count beyond (its Christoffel symbols as `n³`).
pub const MAX_JOINTS: usize = 20;

/// Largest magnitude of any number in a robot file, in its SI unit (m, kg, kg m²,
/// kg/m³, rad, m/s², N m): a million of each is beyond any arm, and keeps every
/// quantity the derivation folds (products of a few lengths) far from overflow.
pub const MAX_MAGNITUDE: f64 = 1e6;

fn finite(x: &Spanned<f64>, diags: &mut Diagnostics) -> Option<f64> {
    if !x.value.is_finite() {
        diags.error_help(
            x.pos,
            &x.path,
            format!("expected a finite number, found {}", fmt_number(x.value)),
            "nan and infinity are not allowed in robot files",
        );
        None
    } else if x.value.abs() > MAX_MAGNITUDE {
        diags.error_help(
            x.pos,
            &x.path,
            format!(
                "{} is beyond ±{MAX_MAGNITUDE:e}, the range of a robot file's numbers",
                fmt_number(x.value)
            ),
            "robot files are in SI units (m, kg, kg m^2, rad); check the exponent",
        );
        None
    } else {
        Some(x.value)
    }
}

fn finite_vec3(v: &RawVec3, diags: &mut Diagnostics) -> Option<[f64; 3]> {
    let x = finite(&v.value[0], diags);
    let y = finite(&v.value[1], diags);
    let z = finite(&v.value[2], diags);
    Some([x?, y?, z?])
}

fn positive(x: &Spanned<f64>, what: &str, help: &str, diags: &mut Diagnostics) -> Option<f64> {
    let v = finite(x, diags)?;
    if v > 0.0 {
        Some(v)
    } else {
        diags.error_help(
            x.pos,
            &x.path,
            format!("{what} must be positive, found {}", fmt_number(v)),
            help,
        );
        None
    }
}

/// Shortest accepted axis / direction length (before normalisation).
pub const MIN_AXIS_LENGTH: f64 = 1e-9;

/// `v / |v|`, leaving vectors that are already unit to the last few bits unchanged, so
/// that normalising twice gives the same bits (the robot writer relies on it).
pub fn normalise(v: [f64; 3]) -> [f64; 3] {
    let n2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    if (n2 - 1.0).abs() <= 8.0 * f64::EPSILON {
        return v;
    }
    let n = n2.sqrt();
    [v[0] / n, v[1] / n, v[2] / n]
}

/// The unit vector along `v` (finite), or `Err(length)` when `v` is shorter than
/// [`MIN_AXIS_LENGTH`]. A vector that is already unit to the last few bits is returned
/// unchanged, so `unit_direction(unit_direction(v)) == unit_direction(v)` to the bit.
pub fn unit_direction(v: [f64; 3]) -> Result<[f64; 3], f64> {
    let n2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    if (n2 - 1.0).abs() <= 8.0 * f64::EPSILON {
        return Ok(v);
    }
    // Scale first so that the length neither overflows nor underflows.
    let scale = v.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    if scale == 0.0 {
        return Err(0.0);
    }
    let s = v.map(|x| x / scale);
    let length = scale * (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt();
    if length < MIN_AXIS_LENGTH || !length.is_finite() {
        return Err(length);
    }
    Ok(normalise(s))
}

fn unit_vector(
    v: &RawVec3,
    what: &str,
    example: &str,
    diags: &mut Diagnostics,
) -> Option<[f64; 3]> {
    let v3 = finite_vec3(v, diags)?;
    match unit_direction(v3) {
        Ok(unit) => Some(unit),
        Err(length) => {
            let message = if length == 0.0 {
                format!("{what} is the zero vector")
            } else {
                format!(
                    "{what} is too short to give a direction (length {})",
                    fmt_number(length)
                )
            };
            diags.error_help(
                v.pos,
                &v.path,
                message,
                format!(
                    "give a non-zero direction, e.g. {example}; it is normalised to unit length"
                ),
            );
            None
        }
    }
}

fn validate_joint(raw: &RawJoint, diags: &mut Diagnostics) -> Option<Joint> {
    let axis = raw
        .axis
        .as_ref()
        .and_then(|a| unit_vector(a, "joint axis", "`axis: [0, 0, 1]`", diags));
    let origin = match &raw.origin {
        None => Some([0.0; 3]),
        Some(o) => finite_vec3(o, diags),
    };
    let limits = match &raw.limits {
        None => Some(JointLimits::default()),
        Some(l) => validate_limits(l, diags),
    };
    Some(Joint {
        kind: raw.kind.as_ref()?.value,
        axis: axis?,
        origin: origin?,
        limits: limits?,
    })
}

fn validate_limits(raw: &RawLimits, diags: &mut Diagnostics) -> Option<JointLimits> {
    let mut ok = true;
    let mut opt_finite = |x: &Option<Spanned<f64>>, diags: &mut Diagnostics| match x {
        None => None,
        Some(s) => {
            let v = finite(s, diags);
            ok &= v.is_some();
            v
        }
    };
    let lower = opt_finite(&raw.lower, diags);
    let upper = opt_finite(&raw.upper, diags);
    let velocity = opt_finite(&raw.velocity, diags);
    let effort = opt_finite(&raw.effort, diags);
    if let (Some(lo), Some(hi), Some(u)) = (lower, upper, &raw.upper) {
        if lo > hi {
            diags.error_help(
                u.pos,
                &u.path,
                format!(
                    "upper limit {} is below lower limit {}",
                    fmt_number(hi),
                    fmt_number(lo)
                ),
                "joint limits need `lower <= upper`",
            );
            ok = false;
        }
    }
    for (value, raw_value, what) in [
        (velocity, &raw.velocity, "velocity limit"),
        (effort, &raw.effort, "effort limit"),
    ] {
        if let (Some(v), Some(s)) = (value, raw_value) {
            if v <= 0.0 {
                diags.error_help(
                    s.pos,
                    &s.path,
                    format!("{what} must be positive, found {}", fmt_number(v)),
                    "leave the limit out if the joint has none",
                );
                ok = false;
            }
        }
    }
    ok.then_some(JointLimits {
        lower,
        upper,
        velocity,
        effort,
    })
}

fn validate_body(raw: &RawBody, diags: &mut Diagnostics) -> Option<Body> {
    let mass = raw.mass.as_ref().and_then(|m| {
        positive(
            m,
            "mass",
            "give the link's mass in kg, e.g. `mass: 2.0`",
            diags,
        )
    });
    let com = raw.com.as_ref().and_then(|c| finite_vec3(c, diags));
    let inertia = raw
        .inertia
        .as_ref()
        .and_then(|i| validate_inertia(i, diags));
    Some(Body {
        mass: mass?,
        com: com?,
        inertia: inertia?,
    })
}

/// Relative tolerance for symmetry of a matrix given in full and for the triangle
/// inequality of the principal moments (rounding in exported data).
pub const INERTIA_TOLERANCE: f64 = 1e-9;

fn validate_inertia(raw: &RawInertia, diags: &mut Diagnostics) -> Option<[[f64; 3]; 3]> {
    let j = match &raw.form {
        InertiaForm::Components {
            xx,
            yy,
            zz,
            xy,
            xz,
            yz,
        } => {
            let mut get = |x: &Option<Spanned<f64>>, default: Option<f64>| match x {
                Some(s) => finite(s, diags),
                None => default,
            };
            let xx = get(xx, None);
            let yy = get(yy, None);
            let zz = get(zz, None);
            let xy = get(xy, Some(0.0));
            let xz = get(xz, Some(0.0));
            let yz = get(yz, Some(0.0));
            let (xx, yy, zz, xy, xz, yz) = (xx?, yy?, zz?, xy?, xz?, yz?);
            [[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]
        }
        InertiaForm::Matrix(m) => {
            let mut v = [[0.0; 3]; 3];
            let mut ok = true;
            for r in 0..3 {
                for c in 0..3 {
                    match finite(&m[r][c], diags) {
                        Some(x) => v[r][c] = x,
                        None => ok = false,
                    }
                }
            }
            if !ok {
                return None;
            }
            let scale = v.iter().flatten().fold(0.0_f64, |a, x| a.max(x.abs()));
            for (r, c) in [(0, 1), (0, 2), (1, 2)] {
                if (v[r][c] - v[c][r]).abs() > INERTIA_TOLERANCE * scale {
                    let s = &m[c][r];
                    diags.error_help(
                        s.pos,
                        &s.path,
                        format!(
                            "inertia matrix is not symmetric: entry [{c}][{r}] = {} differs from [{r}][{c}] = {}",
                            fmt_number(v[c][r]),
                            fmt_number(v[r][c])
                        ),
                        "an inertia tensor is symmetric; write the same value at [r][c] and [c][r]",
                    );
                    ok = false;
                }
            }
            if !ok {
                return None;
            }
            for (r, c) in [(0, 1), (0, 2), (1, 2)] {
                let mean = 0.5 * (v[r][c] + v[c][r]);
                v[r][c] = mean;
                v[c][r] = mean;
            }
            v
        }
    };
    check_inertia(&j, raw.pos, &raw.path, diags).then_some(j)
}

/// Checks that a symmetric tensor is positive definite and that its principal moments
/// satisfy the triangle inequality; records a diagnostic otherwise.
fn check_inertia(j: &[[f64; 3]; 3], pos: SourcePos, path: &str, diags: &mut Diagnostics) -> bool {
    let scale = j.iter().flatten().fold(0.0_f64, |a, x| a.max(x.abs()));
    let sign_help = "the products xy, xz, yz are tensor entries (J_xy = -∫xy dm, as in URDF); check their signs and size";
    if scale == 0.0 {
        diags.error_help(
            pos,
            path,
            "inertia is zero, not positive definite",
            "give the central inertia tensor in kg m^2; a real link has positive moments",
        );
        return false;
    }
    let s = j.map(|row| row.map(|x| x / scale));
    let moments = symmetric_eigenvalues(s).map(|x| x * scale);
    let minor1 = s[0][0];
    let minor2 = s[0][0] * s[1][1] - s[0][1] * s[0][1];
    let minor3 = det3(&s);
    if !(minor1 > 0.0 && minor2 > 0.0 && minor3 > 0.0) || moments[0] <= 0.0 {
        diags.error_help(
            pos,
            path,
            format!(
                "inertia is not positive definite (principal moments {}, {}, {})",
                fmt_g(moments[0]),
                fmt_g(moments[1]),
                fmt_g(moments[2])
            ),
            format!("a central inertia tensor has positive principal moments; {sign_help}"),
        );
        return false;
    }
    let [a, b, c] = moments;
    if a + b < c * (1.0 - INERTIA_TOLERANCE) {
        diags.error_help(
            pos,
            path,
            format!(
                "inertia breaks the triangle inequality: principal moments {} + {} < {}",
                fmt_g(a),
                fmt_g(b),
                fmt_g(c)
            ),
            "no rigid body has these moments: each principal moment is at most the sum of the other two",
        );
        return false;
    }
    true
}

/// Short form of a derived number for messages: 6 significant digits, plain decimal
/// for magnitudes in [1e-4, 1e6), scientific otherwise (`0.0652494`, `1.5e-7`).
fn fmt_g(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return fmt_number(x);
    }
    let magnitude = x.abs().log10().floor();
    let text = if (-4.0..6.0).contains(&magnitude) {
        let decimals = (5.0 - magnitude).max(0.0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.5e}")
    };
    let (mantissa, exponent) = match text.split_once('e') {
        Some((m, e)) => (m.to_owned(), format!("e{e}")),
        None => (text, String::new()),
    };
    let mantissa = if mantissa.contains('.') {
        mantissa
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_owned()
    } else {
        mantissa
    };
    format!("{mantissa}{exponent}")
}

fn det3(m: &[[f64; 3]; 3]) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

/// Eigenvalues of a symmetric 3x3 matrix, ascending (cyclic Jacobi rotations).
pub fn symmetric_eigenvalues(m: [[f64; 3]; 3]) -> [f64; 3] {
    let mut a = m;
    for _sweep in 0..32 {
        let off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
        let diag = a[0][0] * a[0][0] + a[1][1] * a[1][1] + a[2][2] * a[2][2];
        if off <= f64::EPSILON * f64::EPSILON * diag * 1e-4 || off == 0.0 {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q] == 0.0 {
                continue;
            }
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = if theta.abs() > 1e150 {
                0.5 / theta
            } else {
                theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt())
            };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            // a <- P^T a P with P the rotation in the (p, q) plane.
            let mut rot = [[0.0; 3]; 3];
            for (i, row) in rot.iter_mut().enumerate() {
                row[i] = 1.0;
            }
            rot[p][p] = c;
            rot[q][q] = c;
            rot[p][q] = s;
            rot[q][p] = -s;
            let mut ap = [[0.0; 3]; 3];
            for i in 0..3 {
                for j in 0..3 {
                    ap[i][j] = (0..3).map(|k| a[i][k] * rot[k][j]).sum();
                }
            }
            for i in 0..3 {
                for j in 0..3 {
                    a[i][j] = (0..3).map(|k| rot[k][i] * ap[k][j]).sum();
                }
            }
            a[p][q] = 0.0;
            a[q][p] = 0.0;
        }
    }
    let mut ev = [a[0][0], a[1][1], a[2][2]];
    ev.sort_by(f64::total_cmp);
    ev
}

fn validate_frustum(raw: &RawFrustum, diags: &mut Diagnostics) -> Option<(Body, Shape)> {
    let direction = raw
        .direction
        .as_ref()
        .and_then(|d| unit_vector(d, "frustum direction", "`direction: [1, 0, 0]`", diags));
    let size = |x: &Option<Spanned<f64>>, what: &str, diags: &mut Diagnostics| {
        x.as_ref().and_then(|s| {
            positive(
                s,
                what,
                "frustum sizes are in m and positive (the tip radius may equal the base radius)",
                diags,
            )
        })
    };
    let length = size(&raw.length, "length", diags);
    let base_radius = size(&raw.base_radius, "base radius", diags);
    let tip_radius = size(&raw.tip_radius, "tip radius", diags);
    let mass = raw.mass.as_ref().and_then(|m| {
        positive(
            m,
            "mass",
            "give the link's mass in kg, e.g. `mass: 2.0`",
            diags,
        )
    });
    let density = raw.density.as_ref().and_then(|d| {
        positive(
            d,
            "density",
            "give the density in kg/m^3, e.g. `density: 2700.0` for aluminium",
            diags,
        )
    });
    let frustum = Frustum {
        direction: direction?,
        length: length?,
        base_radius: base_radius?,
        tip_radius: tip_radius?,
    };
    let mass = match (mass, density) {
        (Some(m), None) => m,
        (None, Some(rho)) => {
            let m = frustum.mass_from_density(rho);
            if !(m.is_finite() && m > 0.0) {
                let d = raw.density.as_ref()?;
                diags.error_help(
                    d.pos,
                    &d.path,
                    format!("density gives a mass of {} kg", fmt_number(m)),
                    "check the density and the frustum's size; the mass must be positive and finite",
                );
                return None;
            }
            m
        }
        _ => return None,
    };
    let body = frustum.body(mass);
    let body_ok = body.com.iter().all(|x| x.is_finite())
        && body.inertia.iter().flatten().all(|x| x.is_finite())
        && check_inertia(&body.inertia, raw.pos, &raw.path, diags);
    if !body_ok {
        return None;
    }
    Some((body, frustum.shape()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rot(axis: [f64; 3], angle: f64) -> [[f64; 3]; 3] {
        let n = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
        let [x, y, z] = axis.map(|a| a / n);
        let (s, c) = angle.sin_cos();
        let t = 1.0 - c;
        [
            [t * x * x + c, t * x * y - s * z, t * x * z + s * y],
            [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
            [t * x * z - s * y, t * y * z + s * x, t * z * z + c],
        ]
    }

    #[test]
    fn jacobi_recovers_eigenvalues_of_rotated_diagonal() {
        let r = rot([0.3, -1.0, 0.7], 0.9);
        let d = [0.2, 0.05, 0.13];
        let mut m = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                m[i][j] = (0..3).map(|k| r[i][k] * d[k] * r[j][k]).sum();
            }
        }
        let ev = symmetric_eigenvalues(m);
        for (got, want) in ev.iter().zip([0.05, 0.13, 0.2]) {
            assert!((got - want).abs() < 1e-15, "{ev:?}");
        }
        // Indefinite and degenerate cases.
        let ev = symmetric_eigenvalues([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 2.0]]);
        assert_eq!(ev.map(|x| (x * 1e12).round() / 1e12), [-1.0, 1.0, 2.0]);
    }

    #[test]
    fn normalise_is_idempotent_to_the_bit() {
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for _ in 0..100_000 {
            let v = [next(), next(), next()];
            if v.iter().all(|x| *x == 0.0) {
                continue;
            }
            let once = normalise(v);
            let twice = normalise(once);
            assert_eq!(once.map(f64::to_bits), twice.map(f64::to_bits), "{v:?}");
            // The loader's path (with its rescaling) must be idempotent as well, also for
            // vectors far from unit length.
            for scale in [1.0, 1e-6, 3.7, 1e200] {
                let w = v.map(|x| x * scale);
                let once = unit_direction(w).unwrap();
                let twice = unit_direction(once).unwrap();
                assert_eq!(once.map(f64::to_bits), twice.map(f64::to_bits), "{w:?}");
            }
            let n = (once[0] * once[0] + once[1] * once[1] + once[2] * once[2]).sqrt();
            assert!((n - 1.0).abs() < 4.0 * f64::EPSILON);
        }
    }

    #[test]
    fn unit_direction_regression_from_fuzzing() {
        let once = unit_direction([0.014284256782850146, 0.99989797479951, 0.0]).unwrap();
        assert_eq!(once, [0.014284256782850146, 0.99989797479951, 0.0]);
        assert_eq!(unit_direction([0.0; 3]), Err(0.0));
        assert!(unit_direction([1e-12, 0.0, 0.0]).is_err());
    }

    #[test]
    fn robot_names() {
        for ok in ["paper_arm", "puma560", "planar_2link", "a", "scara_rrp"] {
            assert!(robot_name_problem(ok).is_none(), "{ok}");
        }
        for bad in [
            "PaperArm",
            "paper-arm",
            "_arm",
            "arm_",
            "a__b",
            "2link",
            "",
            "arm x",
            "ärm",
        ] {
            assert!(robot_name_problem(bad).is_some(), "{bad}");
        }
        assert!(robot_name_problem("type").unwrap().0.contains("keyword"));
        assert!(robot_name_problem("scalar")
            .unwrap()
            .0
            .contains("generated::Scalar"));
        assert_eq!(snake_suggestion("PaperArm"), "paper_arm");
        assert_eq!(snake_suggestion("2link arm"), "robot_2link_arm");
        assert_eq!(camel_case("planar_2link"), "Planar2link");
    }

    #[test]
    fn derived_numbers_print_short() {
        assert_eq!(fmt_g(-0.01), "-0.01");
        assert_eq!(fmt_g(0.065249378), "0.0652494");
        assert_eq!(fmt_g(1.5e-7), "1.5e-7");
        assert_eq!(fmt_g(123456789.0), "1.23457e8");
        assert_eq!(fmt_g(2.0), "2");
    }
}
