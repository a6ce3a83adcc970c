//! Canonical geometry: values that are zero within a tolerance become exact zeros
//! (docs/method.md §1.16, eq. (1.43)).
//!
//! The derivation folds exact zeros away (a zero axis component, offset or product
//! of inertia is a *structural* zero), so `1e-12` of rounding noise, as a URDF's
//! `rpy="1.5707963268 0 0"` leaves in every rotated axis and offset, costs as much
//! generated code as a real value: the bullet3 KUKA iiwa's Christoffel kernel grows
//! about fourfold. [`snap_geometry`] sets such values to zero:
//!
//! - unit vectors (joint axes, frustum directions): components with `|x| <= tol`,
//!   then the vector is normalised again;
//! - lengths (joint origins, centres of mass): components with `|x| <= tol · L`,
//!   `L` the robot's length scale ([`length_scale`]);
//! - products of inertia: `|J_ab| <= tol · max(J_aa)` of the same link;
//! - gravity: components with `|g_k| <= tol · max |g|`.
//!
//! A frustum link's body is recomputed from its snapped direction (docs/method.md
//! §1.15), so that it is exactly the body its shape gives.
//!
//! Masses, diagonal inertia entries and armatures are never changed. Every change is
//! returned as a [`Snap`], which the loader reports as a warning and the URDF importer
//! as a note.

use crate::model::{Robot, Shape};
use crate::shapes::Frustum;
use crate::validate::normalise;

/// The relative tolerance used when the robot file gives no `snap_tolerance`: far
/// below any real dimension (a nanometre on a one-metre arm), far above rounding
/// noise (`1e-16` relative) and a rounded `π/2` (`5e-12`).
pub const DEFAULT_SNAP_TOLERANCE: f64 = 1e-9;

/// The largest `snap_tolerance` accepted: beyond it snapping would change real
/// geometry (a millimetre on a one-metre arm).
pub const MAX_SNAP_TOLERANCE: f64 = 1e-3;

/// Which value of the robot a [`Snap`] changed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SnapField {
    /// The gravity vector.
    Gravity,
    /// The joint axis of link `i`.
    Axis(usize),
    /// The joint origin of link `i`.
    Origin(usize),
    /// The centre of mass of link `i`.
    Com(usize),
    /// The products of inertia of link `i`.
    Inertia(usize),
    /// The frustum direction of link `i`.
    FrustumDirection(usize),
}

impl SnapField {
    /// The link the value belongs to (`None` for gravity).
    pub fn link(self) -> Option<usize> {
        match self {
            SnapField::Gravity => None,
            SnapField::Axis(i)
            | SnapField::Origin(i)
            | SnapField::Com(i)
            | SnapField::Inertia(i)
            | SnapField::FrustumDirection(i) => Some(i),
        }
    }

    /// What the value is, in words (`joint axis`, `centre of mass`, ...).
    pub fn describe(self) -> &'static str {
        match self {
            SnapField::Gravity => "gravity",
            SnapField::Axis(_) => "joint axis",
            SnapField::Origin(_) => "joint origin",
            SnapField::Com(_) => "centre of mass",
            SnapField::Inertia(_) => "products of inertia",
            SnapField::FrustumDirection(_) => "frustum direction",
        }
    }
}

/// One value whose near-zero components were set to zero.
#[derive(Clone, Debug, PartialEq)]
pub struct Snap {
    /// The value that was changed.
    pub field: SnapField,
    /// The components set to zero (`x`, `y`, `z`, or `xy`, `xz`, `yz`) with the values
    /// they had.
    pub components: Vec<(&'static str, f64)>,
    /// The bound that was applied (`tol`, `tol · L` or `tol · max(J_aa)`).
    pub bound: f64,
}

impl Snap {
    /// `set 2 components of the joint axis to 0 (y = 5.1e-12, z = -3e-13; each within
    /// 1.0e-9 of zero)`.
    pub fn message(&self) -> String {
        let values: Vec<String> = self
            .components
            .iter()
            .map(|(name, value)| format!("{name} = {value:e}"))
            .collect();
        let count = match self.components.len() {
            1 => "1 component".to_string(),
            n => format!("{n} components"),
        };
        format!(
            "set {count} of the {} to 0 ({}; each within {:.1e} of zero)",
            self.field.describe(),
            values.join(", "),
            self.bound
        )
    }
}

/// The robot's length scale `L`: the largest joint offset, centre-of-mass offset or
/// frustum length, or 1 m for a robot with none.
pub fn length_scale(robot: &Robot) -> f64 {
    let inf_norm = |v: &[f64; 3]| v.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let scale = robot.links.iter().fold(0.0_f64, |m, link| {
        let shape = match &link.shape {
            Some(Shape::Frustum { length, .. }) => *length,
            None => 0.0,
        };
        m.max(inf_norm(&link.joint.origin))
            .max(inf_norm(&link.body.com))
            .max(shape)
    });
    if scale > 0.0 {
        scale
    } else {
        1.0
    }
}

const XYZ: [&str; 3] = ["x", "y", "z"];

/// Sets to zero every component of `v` within `bound` of zero (and not already zero);
/// the names and former values of those it changed.
fn snap_components(v: &mut [f64], names: &[&'static str], bound: f64) -> Vec<(&'static str, f64)> {
    let mut changed = Vec::new();
    for (x, name) in v.iter_mut().zip(names) {
        if *x != 0.0 && x.abs() <= bound {
            changed.push((*name, *x));
            *x = 0.0;
        }
    }
    changed
}

fn snap_unit(v: &mut [f64; 3], tolerance: f64) -> Vec<(&'static str, f64)> {
    let changed = snap_components(v, &XYZ, tolerance);
    if !changed.is_empty() {
        *v = normalise(*v);
    }
    changed
}

/// Snaps `robot`'s geometry to exact zeros within its relative
/// [`Robot::snap_tolerance`] (see the module docs); a tolerance of 0 changes nothing.
/// Returns what was changed, in link order.
pub fn snap_geometry(robot: &mut Robot) -> Vec<Snap> {
    let tolerance = robot.snap_tolerance;
    let mut snaps = Vec::new();
    if tolerance <= 0.0 || !tolerance.is_finite() {
        return snaps;
    }
    let mut record = |field, components: Vec<(&'static str, f64)>, bound| {
        if !components.is_empty() {
            snaps.push(Snap {
                field,
                components,
                bound,
            });
        }
    };
    let g_scale = robot.gravity.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let g_bound = tolerance * g_scale;
    record(
        SnapField::Gravity,
        snap_components(&mut robot.gravity, &XYZ, g_bound),
        g_bound,
    );
    let length_bound = tolerance * length_scale(robot);
    for (i, link) in robot.links.iter_mut().enumerate() {
        if let Some(shape @ Shape::Frustum { .. }) = &mut link.shape {
            let Shape::Frustum { direction, .. } = shape;
            let changed = snap_unit(direction, tolerance);
            if !changed.is_empty() {
                // the body follows from the shape: recomputed, it is exact again
                link.body = Frustum::from_shape(shape).body(link.body.mass);
            }
            record(SnapField::FrustumDirection(i), changed, tolerance);
        }
        let axis = snap_unit(&mut link.joint.axis, tolerance);
        record(SnapField::Axis(i), axis, tolerance);
        let origin = snap_components(&mut link.joint.origin, &XYZ, length_bound);
        record(SnapField::Origin(i), origin, length_bound);
        let com = snap_components(&mut link.body.com, &XYZ, length_bound);
        record(SnapField::Com(i), com, length_bound);
        let j = &mut link.body.inertia;
        let inertia_bound = tolerance * j[0][0].max(j[1][1]).max(j[2][2]);
        let mut products = [j[0][1], j[0][2], j[1][2]];
        let changed = snap_components(&mut products, &["xy", "xz", "yz"], inertia_bound);
        [j[0][1], j[0][2], j[1][2]] = products;
        [j[1][0], j[2][0], j[2][1]] = products;
        record(SnapField::Inertia(i), changed, inertia_bound);
    }
    snaps
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Body, Joint, JointKind, JointLimits, Link};
    use std::path::PathBuf;

    fn link(axis: [f64; 3], origin: [f64; 3], com: [f64; 3], inertia: [[f64; 3]; 3]) -> Link {
        Link {
            name: "l".into(),
            joint: Joint {
                kind: JointKind::Revolute,
                axis,
                origin,
                limits: JointLimits::default(),
            },
            armature: 0.0,
            body: Body {
                mass: 1.0,
                com,
                inertia,
            },
            shape: None,
        }
    }

    fn robot(links: Vec<Link>) -> Robot {
        Robot {
            name: "r".into(),
            source: PathBuf::from("r.yaml"),
            gravity: [1e-15, 0.0, -9.81],
            links,
            snap_tolerance: DEFAULT_SNAP_TOLERANCE,
        }
    }

    const DIAG: [[f64; 3]; 3] = [[0.1, 0.0, 0.0], [0.0, 0.2, 0.0], [0.0, 0.0, 0.3]];

    #[test]
    fn noise_of_a_rounded_right_angle_becomes_exact_zeros() {
        // cos of pi/2 rounded to 11 digits (1.5707963268) = -5.1e-12: what a URDF's
        // rounded right angle leaves
        let rounded_right_angle = (std::f64::consts::FRAC_PI_2 * 1e10).round() / 1e10;
        let noise = rounded_right_angle.cos();
        let mut inertia = DIAG;
        inertia[0][1] = 0.1 * noise;
        inertia[1][0] = 0.1 * noise;
        let mut r = robot(vec![link(
            [noise, 1.0, 0.0],
            [0.4 * noise, 0.0, 0.4],
            [0.0, 0.1 * noise, 0.2],
            inertia,
        )]);
        let snaps = snap_geometry(&mut r);
        let l = &r.links[0];
        assert_eq!(l.joint.axis, [0.0, 1.0, 0.0]);
        assert_eq!(l.joint.origin, [0.0, 0.0, 0.4]);
        assert_eq!(l.body.com, [0.0, 0.0, 0.2]);
        assert_eq!(l.body.inertia, DIAG);
        assert_eq!(r.gravity, [0.0, 0.0, -9.81]);
        let fields: Vec<SnapField> = snaps.iter().map(|s| s.field).collect();
        assert_eq!(
            fields,
            [
                SnapField::Gravity,
                SnapField::Axis(0),
                SnapField::Origin(0),
                SnapField::Com(0),
                SnapField::Inertia(0)
            ]
        );
        assert_eq!(snaps[1].components, [("x", noise)]);
        assert_eq!(snaps[2].bound, 0.4 * DEFAULT_SNAP_TOLERANCE);
        assert_eq!(snaps[4].components, [("xy", 0.1 * noise)]);
        assert!(
            snaps[1]
                .message()
                .starts_with("set 1 component of the joint axis to 0 (x = -5.1"),
            "{}",
            snaps[1].message()
        );
    }

    #[test]
    fn real_values_and_exact_robots_are_left_alone() {
        let axis = normalise([1e-6, 1.0, 0.0]);
        let mut inertia = DIAG;
        inertia[0][2] = 1e-6;
        inertia[2][0] = 1e-6;
        let original = robot(vec![link(axis, [1e-6, 0.0, 0.5], [0.0, 0.0, 0.1], inertia)]);
        let mut r = original.clone();
        r.gravity = [0.0, 0.0, -9.81];
        let before = r.clone();
        assert!(snap_geometry(&mut r).is_empty());
        assert_eq!(r, before);
        // a coarse tolerance snaps the micrometre too; zero turns snapping off
        let mut coarse = before.clone();
        coarse.snap_tolerance = 1e-5;
        let snaps = snap_geometry(&mut coarse);
        assert_eq!(coarse.links[0].joint.origin, [0.0, 0.0, 0.5]);
        assert_eq!(coarse.links[0].joint.axis, [0.0, 1.0, 0.0]);
        assert_eq!(snaps.len(), 3, "{snaps:?}");
        let mut off = original.clone();
        off.snap_tolerance = 0.0;
        let unchanged = off.clone();
        assert!(snap_geometry(&mut off).is_empty());
        assert_eq!(off, unchanged);
    }

    #[test]
    fn a_frustum_with_a_noisy_direction_gets_the_body_of_the_exact_one() {
        let exact = Frustum {
            direction: [1.0, 0.0, 0.0],
            length: 0.4,
            base_radius: 0.04,
            tip_radius: 0.03,
        };
        let noisy = Frustum {
            direction: normalise([1.0, 3e-12, -2e-12]),
            ..exact
        };
        let mut l = link([0.0, 1.0, 0.0], [0.0, 0.0, 0.5], [0.0; 3], DIAG);
        l.body = noisy.body(3.0);
        l.shape = Some(noisy.shape());
        let mut r = robot(vec![l]);
        let snaps = snap_geometry(&mut r);
        assert_eq!(r.links[0].shape, Some(exact.shape()));
        assert_eq!(r.links[0].body, exact.body(3.0));
        let fields: Vec<SnapField> = snaps.iter().map(|s| s.field).collect();
        assert_eq!(fields, [SnapField::Gravity, SnapField::FrustumDirection(0)]);
    }

    #[test]
    fn the_length_scale_is_the_largest_offset() {
        let r = robot(vec![
            link([0.0, 0.0, 1.0], [0.0, 0.0, 0.3], [0.0, 0.0, 0.1], DIAG),
            link([0.0, 1.0, 0.0], [-0.7, 0.0, 0.0], [0.2, 0.0, 0.0], DIAG),
        ]);
        assert_eq!(length_scale(&r), 0.7);
        let point = robot(vec![link([0.0, 0.0, 1.0], [0.0; 3], [0.0; 3], DIAG)]);
        assert_eq!(length_scale(&point), 1.0);
    }
}
