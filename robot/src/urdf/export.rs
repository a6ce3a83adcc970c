//! Robot model → URDF, for Pinocchio, RViz, Rerun's URDF loader.
//!
//! In the reference configuration of docs/method.md §1 every link frame is parallel to the
//! inertial frame, so the URDF is written with world-aligned frames: each
//! joint's `<origin>` is the pure translation `rho_ii`, its `<axis>` is `e_i`,
//! and each link's `<inertial>` has origin `rho_i` (no rotation) and the
//! components of `J_i` as they are. Numbers are written in Rust's shortest
//! round-trip form, so reading them back gives the same `f64` bit for bit.
//!
//! - A revolute joint without position limits is written as `continuous`.
//!   Limits that are not set are left out of `<limit>` (the importer reads back
//!   exactly what is written), except `velocity` and `effort`, which URDF 1.0
//!   requires: those get `0`, the usual "not given" placeholder, which the
//!   importer reads as "no limit". Other tools read a missing `lower`/`upper`
//!   as `0`, so a one-sided limit, or a prismatic joint without position limits,
//!   looks locked to them; URDF cannot say "unlimited" there.
//! - Armature is written with Drake's transmission extension
//!   (`<drake:rotor_inertia>` with `<drake:gear_ratio value="1"/>`), which the
//!   importer reads back; other tools ignore it.
//! - Gravity is written as `<rodilc:gravity xyz="..."/>` (namespace
//!   `urn:rodilc:urdf`), which the importer reads back; URDF has no gravity and
//!   other tools assume `z` up.
//! - A frustum link gets a `<visual>` and a `<collision>` cylinder along its
//!   direction (visual: the mean radius; collision: the larger radius, so it
//!   encloses the frustum).

use super::geometry::{matrix_to_rpy, rotation_z_to, scale};
use super::import::RODILC_NAMESPACE;
use crate::model::{JointKind, JointLimits, Link, Robot, Shape};
use std::fmt::Write;

/// Shortest round-trip decimal form of `x`.
fn num(x: f64) -> String {
    let x = if x == 0.0 { 0.0 } else { x }; // no "-0"
    format!("{x:?}")
}

fn vec3(v: [f64; 3]) -> String {
    format!("{} {} {}", num(v[0]), num(v[1]), num(v[2]))
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Name of the fixed base link: `base_link`, unless a robot link already uses it.
pub fn base_link_name(robot: &Robot) -> String {
    let mut name = "base_link".to_string();
    while robot.links.iter().any(|l| l.name == name) {
        name.insert(0, '_');
    }
    name
}

/// Name of joint `i`'s URDF joint: the link's name with `_joint`.
pub fn joint_name(robot: &Robot, i: usize) -> String {
    format!("{}_joint", robot.links[i].name)
}

/// The robot as URDF text.
pub fn robot_to_urdf(robot: &Robot) -> String {
    let mut out = String::new();
    let base = base_link_name(robot);
    write_header(&mut out, robot, &base);
    let mut parent = base;
    for (i, link) in robot.links.iter().enumerate() {
        write_link(&mut out, link);
        write_joint(&mut out, robot, i, &parent);
        parent = link.name.clone();
    }
    for (i, link) in robot.links.iter().enumerate() {
        if link.armature != 0.0 {
            write_transmission(&mut out, robot, i);
        }
    }
    out.push_str("</robot>\n");
    out
}

/// The XML declaration, the provenance comment, the opening `<robot>` with its
/// namespaces, the gravity extension and the fixed base link `base`.
fn write_header(out: &mut String, robot: &Robot, base: &str) {
    let has_armature = robot.links.iter().any(|l| l.armature != 0.0);
    let _ = writeln!(out, "<?xml version=\"1.0\"?>");
    let _ = writeln!(
        out,
        "<!-- {} exported by rodilc export-urdf from {}: reference configuration (q = 0), every frame parallel to the base frame, gravity {} -->",
        escape(&robot.name),
        escape(&robot.source.display().to_string()),
        vec3(robot.gravity)
    );
    let drake = if has_armature {
        " xmlns:drake=\"http://drake.mit.edu\""
    } else {
        ""
    };
    let _ = writeln!(
        out,
        "<robot name=\"{}\" xmlns:rodilc=\"{RODILC_NAMESPACE}\"{drake}>",
        escape(&robot.name)
    );
    let _ = writeln!(
        out,
        "  <!-- URDF has no gravity: rodilc's extension carries it (base axes, m/s^2) -->"
    );
    let _ = writeln!(out, "  <rodilc:gravity xyz=\"{}\"/>", vec3(robot.gravity));
    let _ = writeln!(out, "  <link name=\"{}\"/>", escape(base));
}

/// The `<link>` element: its `<inertial>` and, for a frustum, its geometry.
fn write_link(out: &mut String, link: &Link) {
    let b = &link.body;
    let j = &b.inertia;
    let _ = writeln!(out, "  <link name=\"{}\">", escape(&link.name));
    let _ = writeln!(out, "    <inertial>");
    let _ = writeln!(out, "      <origin xyz=\"{}\" rpy=\"0 0 0\"/>", vec3(b.com));
    let _ = writeln!(out, "      <mass value=\"{}\"/>", num(b.mass));
    let _ = writeln!(
        out,
        "      <inertia ixx=\"{}\" ixy=\"{}\" ixz=\"{}\" iyy=\"{}\" iyz=\"{}\" izz=\"{}\"/>",
        num(j[0][0]),
        num(j[0][1]),
        num(j[0][2]),
        num(j[1][1]),
        num(j[1][2]),
        num(j[2][2])
    );
    let _ = writeln!(out, "    </inertial>");
    if let Some(shape) = &link.shape {
        write_shape(out, shape);
    }
    let _ = writeln!(out, "  </link>");
}

/// The `<visual>` and `<collision>` of a link's shape: for a frustum, cylinders
/// along its direction.
fn write_shape(out: &mut String, shape: &Shape) {
    let Shape::Frustum {
        direction,
        length,
        base_radius,
        tip_radius,
    } = shape;
    let rpy = matrix_to_rpy(&rotation_z_to(*direction));
    let centre = scale(0.5 * length, *direction);
    for (tag, radius) in [
        ("visual", 0.5 * (base_radius + tip_radius)),
        ("collision", base_radius.max(*tip_radius)),
    ] {
        let _ = writeln!(out, "    <{tag}>");
        let _ = writeln!(
            out,
            "      <origin xyz=\"{}\" rpy=\"{}\"/>",
            vec3(centre),
            vec3(rpy)
        );
        let _ = writeln!(
            out,
            "      <geometry><cylinder radius=\"{}\" length=\"{}\"/></geometry>",
            num(radius),
            num(*length)
        );
        let _ = writeln!(out, "    </{tag}>");
    }
}

/// The `<joint>` that moves link `i`, a child of the link named `parent`.
fn write_joint(out: &mut String, robot: &Robot, i: usize, parent: &str) {
    let link = &robot.links[i];
    let joint = &link.joint;
    let limits = &joint.limits;
    let has_position_limits = limits.lower.is_some() || limits.upper.is_some();
    let kind = match joint.kind {
        JointKind::Prismatic => "prismatic",
        JointKind::Revolute if has_position_limits => "revolute",
        JointKind::Revolute => "continuous",
    };
    let _ = writeln!(
        out,
        "  <joint name=\"{}\" type=\"{kind}\">",
        escape(&joint_name(robot, i))
    );
    let _ = writeln!(
        out,
        "    <origin xyz=\"{}\" rpy=\"0 0 0\"/>",
        vec3(joint.origin)
    );
    let _ = writeln!(out, "    <parent link=\"{}\"/>", escape(parent));
    let _ = writeln!(out, "    <child link=\"{}\"/>", escape(&link.name));
    let _ = writeln!(out, "    <axis xyz=\"{}\"/>", vec3(joint.axis));
    write_limit(out, limits, kind);
    let _ = writeln!(out, "  </joint>");
}

/// The `<limit>` of a joint of URDF type `kind`, if there is one to write: the
/// position limits that are set (none for `continuous`), then the `effort` and
/// `velocity` URDF requires.
fn write_limit(out: &mut String, limits: &JointLimits, kind: &str) {
    let mut attributes = Vec::new();
    if kind != "continuous" {
        if let Some(lower) = limits.lower {
            attributes.push(format!("lower=\"{}\"", num(lower)));
        }
        if let Some(upper) = limits.upper {
            attributes.push(format!("upper=\"{}\"", num(upper)));
        }
    }
    let written = !attributes.is_empty() || limits.velocity.is_some() || limits.effort.is_some();
    if written || kind != "continuous" {
        // URDF 1.0 requires effort and velocity on <limit>; 0 means "not given".
        attributes.push(format!("effort=\"{}\"", num(limits.effort.unwrap_or(0.0))));
        attributes.push(format!(
            "velocity=\"{}\"",
            num(limits.velocity.unwrap_or(0.0))
        ));
        let _ = writeln!(out, "    <limit {}/>", attributes.join(" "));
    }
}

/// The `<transmission>` carrying link `i`'s armature as Drake's rotor inertia.
fn write_transmission(out: &mut String, robot: &Robot, i: usize) {
    let joint = escape(&joint_name(robot, i));
    let _ = writeln!(out, "  <transmission name=\"{joint}_transmission\">");
    let _ = writeln!(
        out,
        "    <type>transmission_interface/SimpleTransmission</type>"
    );
    let _ = writeln!(out, "    <joint name=\"{joint}\">");
    let _ = writeln!(
        out,
        "      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>"
    );
    let _ = writeln!(out, "    </joint>");
    let _ = writeln!(out, "    <actuator name=\"{joint}_motor\">");
    let _ = writeln!(
        out,
        "      <!-- armature (reflected rotor inertia) = rotor_inertia * gear_ratio^2 -->"
    );
    let _ = writeln!(
        out,
        "      <drake:rotor_inertia value=\"{}\"/>",
        num(robot.links[i].armature)
    );
    let _ = writeln!(out, "      <drake:gear_ratio value=\"1\"/>");
    let _ = writeln!(out, "      <mechanicalReduction>1</mechanicalReduction>");
    let _ = writeln!(out, "    </actuator>");
    let _ = writeln!(out, "  </transmission>");
}
