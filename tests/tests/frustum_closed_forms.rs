//! Frustum centre of mass and central inertia (docs/method.md §1.15, frustum links,
//! `robot::shapes`) against numerical integration of the defining integrals, and
//! against the textbook cylinder and cone limits.
//!
//! The integration is independent of the closed forms' derivation (slicing into disks,
//! axial and transverse moments): it integrates `1`, `x` and `x x^T` over the solid in
//! cylindrical coordinates about an arbitrary direction `d`, with
//! `x = s d + rho (cos phi u + sin phi v)` and volume element `rho ds drho dphi`, and
//! then forms the tensor `J = int (|x - c|^2 1 - (x - c)(x - c)^T) dm` in reference
//! axes. Gauss–Legendre in `s` (8 points) and in `t = rho / rho(s)` (8 points) and the
//! trapezoidal rule in `phi` (16 points) are exact for these integrands (polynomials of
//! degree at most 7 in `s` and 3 in `t`, trigonometric of degree at most 2 in `phi`),
//! so the two agree to round-off: tolerance 1e-12 relative (measured 1.4e-13, from the
//! cancellation in `int x x^T - V c c^T` for long thin links).

use nalgebra::{Matrix3, Vector3};
use rand::Rng;
use robot::shapes::Frustum;
use rodilc_tests::compare::Checker;
use rodilc_tests::random::{random_axis, rng};
use std::f64::consts::PI;

const TOLERANCE: f64 = 1e-12;

/// Gauss–Legendre nodes and weights on [0, 1] (Newton's method on P_n).
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    (1..=n)
        .map(|i| {
            let mut x = (PI * (i as f64 - 0.25) / (n as f64 + 0.5)).cos();
            let mut derivative = 0.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let pk = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                    p0 = p1;
                    p1 = pk;
                }
                derivative = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let step = p1 / derivative;
                x -= step;
                if step.abs() < 1e-16 {
                    break;
                }
            }
            let w = 2.0 / ((1.0 - x * x) * derivative * derivative);
            (0.5 * (x + 1.0), 0.5 * w)
        })
        .collect()
}

/// Mass, centre of mass and central inertia of a homogeneous frustum of total mass
/// `mass`, by quadrature.
fn integrate(
    direction: [f64; 3],
    length: f64,
    base: f64,
    tip: f64,
    mass: f64,
) -> (f64, Vector3<f64>, Matrix3<f64>) {
    let d = Vector3::from(direction).normalize();
    let helper = if d.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let u = d.cross(&helper).normalize();
    let v = d.cross(&u);
    let nodes = gauss_legendre(8);
    let phis = 16;
    let (mut volume, mut first, mut second) = (0.0, Vector3::zeros(), Matrix3::zeros());
    for &(ss, ws) in &nodes {
        let s = ss * length;
        let radius = base + (tip - base) * ss;
        for &(t, wt) in &nodes {
            let rho = t * radius;
            for k in 0..phis {
                let phi = 2.0 * PI * k as f64 / phis as f64;
                let x = s * d + rho * (phi.cos() * u + phi.sin() * v);
                // ds = length dss, drho = radius dt, dphi = 2 pi / phis, Jacobian rho.
                let w = ws * length * wt * radius * (2.0 * PI / phis as f64) * rho;
                volume += w;
                first += w * x;
                second += w * x * x.transpose();
            }
        }
    }
    let density = mass / volume;
    let com = first / volume;
    // int (x - c)(x - c)^T dV = second - V c c^T
    let central_second = density * (second - volume * com * com.transpose());
    let inertia = Matrix3::identity() * central_second.trace() - central_second;
    (volume, com, inertia)
}

fn rows(m: &[[f64; 3]; 3]) -> Vec<f64> {
    m.iter().flatten().copied().collect()
}

fn mrows(m: &Matrix3<f64>) -> Vec<f64> {
    (0..3)
        .flat_map(|r| (0..3).map(move |c| m[(r, c)]))
        .collect()
}

#[test]
fn frustum_matches_numerical_integration() {
    let mut r = rng(31);
    let mut ch = Checker::new();
    for sample in 0..200 {
        let direction = random_axis(&mut r);
        let length = r.random_range(0.05..2.0);
        let base = r.random_range(0.005..0.3);
        // Tapering, widening, cylinder and cone cases.
        let tip = match sample % 4 {
            0 => base,
            1 => 0.0,
            _ => r.random_range(0.0..0.3),
        };
        let mass = r.random_range(0.1..20.0);
        let f = Frustum {
            direction,
            length,
            base_radius: base,
            tip_radius: tip,
        };
        let (volume, com, inertia) = integrate(direction, length, base, tip, mass);
        let ctx = format!("direction {direction:?}, L {length}, R {base}, r {tip}, m {mass}");
        ch.check(
            "frustum volume",
            &ctx,
            &[f.volume()],
            &[volume],
            TOLERANCE,
            0.0,
        );
        ch.check(
            "frustum mass from density",
            &ctx,
            &[f.mass_from_density(mass / volume)],
            &[mass],
            TOLERANCE,
            0.0,
        );
        ch.check(
            "frustum com",
            &ctx,
            &f.com(),
            com.as_slice(),
            TOLERANCE,
            0.0,
        );
        ch.check(
            "frustum central inertia",
            &ctx,
            &rows(&f.central_inertia(mass)),
            &mrows(&inertia),
            TOLERANCE,
            0.0,
        );
        let body = f.body(mass);
        ch.check(
            "frustum body inertia",
            &ctx,
            &rows(&body.inertia),
            &mrows(&inertia),
            TOLERANCE,
            0.0,
        );
        ch.check(
            "frustum body com",
            &ctx,
            &body.com,
            com.as_slice(),
            TOLERANCE,
            0.0,
        );
        ch.require(body.mass == mass, || {
            format!("{ctx}: body mass {} != {mass}", body.mass)
        });
    }
    ch.finish("frustum vs numerical integration");
}

#[test]
fn frustum_has_the_cylinder_and_cone_limits() {
    let mut ch = Checker::new();
    let z = [0.0, 0.0, 1.0];
    for &(length, radius, mass) in &[(0.5, 0.05, 4.0), (1.0, 1.0, 1.0), (0.1, 0.4, 2.5)] {
        let ctx = format!("L {length}, R {radius}, m {mass}");
        let cylinder = Frustum {
            direction: z,
            length,
            base_radius: radius,
            tip_radius: radius,
        };
        let (lateral, axial) = (
            mass * (3.0 * radius * radius + length * length) / 12.0,
            mass * radius * radius / 2.0,
        );
        ch.check(
            "cylinder inertia",
            &ctx,
            &rows(&cylinder.central_inertia(mass)),
            &[lateral, 0.0, 0.0, 0.0, lateral, 0.0, 0.0, 0.0, axial],
            TOLERANCE,
            0.0,
        );
        ch.check(
            "cylinder com",
            &ctx,
            &cylinder.com(),
            &[0.0, 0.0, length / 2.0],
            TOLERANCE,
            0.0,
        );
        ch.check(
            "cylinder volume",
            &ctx,
            &[cylinder.volume()],
            &[PI * radius * radius * length],
            TOLERANCE,
            0.0,
        );
        let cone = Frustum {
            direction: z,
            length,
            base_radius: radius,
            tip_radius: 0.0,
        };
        let (lateral, axial) = (
            3.0 / 80.0 * mass * (4.0 * radius * radius + length * length),
            0.3 * mass * radius * radius,
        );
        ch.check(
            "cone inertia",
            &ctx,
            &rows(&cone.central_inertia(mass)),
            &[lateral, 0.0, 0.0, 0.0, lateral, 0.0, 0.0, 0.0, axial],
            TOLERANCE,
            0.0,
        );
        ch.check(
            "cone com",
            &ctx,
            &cone.com(),
            &[0.0, 0.0, length / 4.0],
            TOLERANCE,
            0.0,
        );
        ch.check(
            "cone volume",
            &ctx,
            &[cone.volume()],
            &[PI * radius * radius * length / 3.0],
            TOLERANCE,
            0.0,
        );
        // An inverted cone (point at the joint): centre of mass at 3/4 of the length.
        let inverted = Frustum {
            direction: z,
            length,
            base_radius: 0.0,
            tip_radius: radius,
        };
        ch.check(
            "inverted cone com",
            &ctx,
            &inverted.com(),
            &[0.0, 0.0, 0.75 * length],
            TOLERANCE,
            0.0,
        );
        ch.check(
            "inverted cone inertia",
            &ctx,
            &rows(&inverted.central_inertia(mass)),
            &rows(&cone.central_inertia(mass)),
            TOLERANCE,
            0.0,
        );
    }
    ch.finish("frustum limits");
}
