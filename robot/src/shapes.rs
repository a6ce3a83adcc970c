//! Link shapes with closed-form inertial parameters (docs/method.md §1.15, frustum
//! links).
//!
//! A [`Frustum`] is a homogeneous solid truncated cone laid from the joint point
//! along the unit vector `d`: the base disk (radius `R`) is centred on the joint point,
//! the tip disk (radius `r`) at distance `L` along `d`. With `S2 = R² + Rr + r²` and
//! `S4 = R⁴ + R³r + R²r² + Rr³ + r⁴` (both free of `R - r` denominators, so the
//! cylinder `r = R` needs no special case):
//!
//! | quantity | closed form |
//! | --- | --- |
//! | volume | `V = π L S2 / 3` |
//! | centre of mass, from the base along `d` | `s_c = L (R² + 2Rr + 3r²) / (4 S2)` |
//! | axial moment (about `d` through the COM) | `I_a = 3 m S4 / (10 S2)` |
//! | transverse moment (about any line ⟂ `d` through the COM) | `I_t = 3 m S4 / (20 S2) + 3 m L² (R⁴ + 4R³r + 10R²r² + 4Rr³ + r⁴) / (80 S2²)` |
//!
//! They follow from slicing the solid into disks of radius `ρ(s) = R + (r - R) s / L`
//! (`dm = δ π ρ² ds`, a disk contributes `ρ²/2 dm` axially and `ρ²/4 dm` transversally,
//! plus `(s - s_c)² dm` by the parallel-axis theorem). Limits: cylinder `I_a = m R²/2`,
//! `I_t = m (3R² + L²)/12`; cone (`r = 0`) `s_c = L/4`, `I_a = 3/10 m R²`,
//! `I_t = 3/80 m (4R² + L²)`.
//!
//! In reference axes the central tensor is `J = I_t (1 - d dᵀ) + I_a d dᵀ`, computed
//! entry by entry so it is symmetric to the bit; the centre of mass is `rho = s_c d`.
//! All inertial values are computed from the mass (a density is first turned into a
//! mass, `m = δ V`), so a frustum written back with `mass: m` reproduces its body
//! exactly.

use crate::model::{Body, Shape};

/// A homogeneous solid truncated cone. Valid when `length > 0`, `base_radius > 0`,
/// `tip_radius >= 0` and `direction` is a unit vector (validation guarantees it; the
/// formulas also hold for a cone, `tip_radius = 0`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frustum {
    /// Unit vector from the joint point (base centre) to the tip centre.
    pub direction: [f64; 3],
    /// `L` in m.
    pub length: f64,
    /// `R` in m, at the joint point.
    pub base_radius: f64,
    /// `r` in m, at the far end.
    pub tip_radius: f64,
}

impl Frustum {
    /// The frustum of a link's shape.
    pub fn from_shape(shape: &Shape) -> Frustum {
        match *shape {
            Shape::Frustum {
                direction,
                length,
                base_radius,
                tip_radius,
            } => Frustum {
                direction,
                length,
                base_radius,
                tip_radius,
            },
        }
    }

    /// The model's shape record of this frustum.
    pub fn shape(&self) -> Shape {
        Shape::Frustum {
            direction: self.direction,
            length: self.length,
            base_radius: self.base_radius,
            tip_radius: self.tip_radius,
        }
    }

    fn s2(&self) -> f64 {
        let (r0, r1) = (self.base_radius, self.tip_radius);
        r0 * r0 + r0 * r1 + r1 * r1
    }

    fn s4(&self) -> f64 {
        let (r0, r1) = (self.base_radius, self.tip_radius);
        let (a2, b2) = (r0 * r0, r1 * r1);
        a2 * a2 + a2 * r0 * r1 + a2 * b2 + r0 * r1 * b2 + b2 * b2
    }

    /// `V = π L (R² + Rr + r²) / 3` in m³.
    pub fn volume(&self) -> f64 {
        std::f64::consts::PI * self.length * self.s2() / 3.0
    }

    /// Mass of the frustum made of material of `density` kg/m³.
    pub fn mass_from_density(&self, density: f64) -> f64 {
        density * self.volume()
    }

    /// Distance of the centre of mass from the base centre along the direction.
    pub fn com_distance(&self) -> f64 {
        let (r0, r1) = (self.base_radius, self.tip_radius);
        self.length * (r0 * r0 + 2.0 * r0 * r1 + 3.0 * r1 * r1) / (4.0 * self.s2())
    }

    /// Moment of inertia about the symmetry axis.
    pub fn axial_inertia(&self, mass: f64) -> f64 {
        3.0 * mass * self.s4() / (10.0 * self.s2())
    }

    /// Moment of inertia about any axis perpendicular to the symmetry axis through the
    /// centre of mass.
    pub fn transverse_inertia(&self, mass: f64) -> f64 {
        let (r0, r1) = (self.base_radius, self.tip_radius);
        let (a2, b2) = (r0 * r0, r1 * r1);
        let s2 = self.s2();
        let p = a2 * a2 + 4.0 * a2 * r0 * r1 + 10.0 * a2 * b2 + 4.0 * r0 * r1 * b2 + b2 * b2;
        3.0 * mass * self.s4() / (20.0 * s2)
            + 3.0 * mass * self.length * self.length * p / (80.0 * s2 * s2)
    }

    /// Centre of mass relative to the joint point, in reference axes.
    pub fn com(&self) -> [f64; 3] {
        let s = self.com_distance();
        self.direction.map(|d| s * d)
    }

    /// Central inertia tensor in reference axes: `I_t (1 - d dᵀ) + I_a d dᵀ`.
    pub fn central_inertia(&self, mass: f64) -> [[f64; 3]; 3] {
        let ia = self.axial_inertia(mass);
        let it = self.transverse_inertia(mass);
        let d = self.direction;
        let mut j = [[0.0; 3]; 3];
        for (r, row) in j.iter_mut().enumerate() {
            for (c, entry) in row.iter_mut().enumerate() {
                let delta = if r == c { it } else { 0.0 };
                *entry = delta + (ia - it) * (d[r] * d[c]);
            }
        }
        j
    }

    /// The link body of this frustum with the given mass.
    pub fn body(&self, mass: f64) -> Body {
        Body {
            mass,
            com: self.com(),
            inertia: self.central_inertia(mass),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn along_z(length: f64, base_radius: f64, tip_radius: f64) -> Frustum {
        Frustum {
            direction: [0.0, 0.0, 1.0],
            length,
            base_radius,
            tip_radius,
        }
    }

    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * a.abs().max(b.abs()).max(1e-300)
    }

    /// Composite Simpson rule on [a, b] with `n` (even) intervals.
    fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
        let h = (b - a) / n as f64;
        let mut sum = f(a) + f(b);
        for i in 1..n {
            let w = if i % 2 == 1 { 4.0 } else { 2.0 };
            sum += w * f(a + i as f64 * h);
        }
        sum * h / 3.0
    }

    /// Reference by slicing into thin disks: (mass, com distance, I_axial, I_transverse).
    fn sliced(f: &Frustum, density: f64) -> (f64, f64, f64, f64) {
        let (l, r0, r1) = (f.length, f.base_radius, f.tip_radius);
        let rho = |s: f64| r0 + (r1 - r0) * s / l;
        let dm = |s: f64| density * PI * rho(s).powi(2);
        let n = 2000;
        let m = simpson(dm, 0.0, l, n);
        let sc = simpson(|s| s * dm(s), 0.0, l, n) / m;
        let ia = simpson(|s| 0.5 * rho(s).powi(2) * dm(s), 0.0, l, n);
        let it = simpson(
            |s| (0.25 * rho(s).powi(2) + (s - sc).powi(2)) * dm(s),
            0.0,
            l,
            n,
        );
        (m, sc, ia, it)
    }

    #[test]
    fn closed_forms_match_disk_slicing() {
        for (l, r0, r1) in [
            (0.5, 0.05, 0.04),
            (0.3, 0.03, 0.02),
            (1.0, 0.1, 0.3),
            (0.02, 0.2, 0.05),
            (2.0, 0.01, 0.01),
        ] {
            let f = along_z(l, r0, r1);
            let density = 2700.0;
            let (m, sc, ia, it) = sliced(&f, density);
            assert!(
                close(f.mass_from_density(density), m, 1e-12),
                "mass {l} {r0} {r1}"
            );
            assert!(close(f.com_distance(), sc, 1e-12), "com {l} {r0} {r1}");
            assert!(close(f.axial_inertia(m), ia, 1e-11), "axial {l} {r0} {r1}");
            assert!(
                close(f.transverse_inertia(m), it, 1e-11),
                "transverse {l} {r0} {r1}"
            );
        }
    }

    #[test]
    fn tensor_matches_volume_integration_for_oblique_direction() {
        // Integrate the second-moment tensor of the solid over (s, radius, angle) in an
        // orthonormal frame (u, v, d) built independently of the closed form.
        let d = {
            let v = [0.3_f64, -0.5, 0.8];
            let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            v.map(|x| x / n)
        };
        let f = Frustum {
            direction: d,
            length: 0.4,
            base_radius: 0.06,
            tip_radius: 0.025,
        };
        let u = {
            let a = [1.0, 0.0, 0.0];
            let dot = a[0] * d[0];
            let w = [a[0] - dot * d[0], a[1] - dot * d[1], a[2] - dot * d[2]];
            let n = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
            w.map(|x| x / n)
        };
        let v = [
            d[1] * u[2] - d[2] * u[1],
            d[2] * u[0] - d[0] * u[2],
            d[0] * u[1] - d[1] * u[0],
        ];
        let density = 1000.0;
        let (ns, nr, na) = (200, 40, 64);
        let mut mass = 0.0;
        let mut first = [0.0; 3];
        let mut second = [[0.0; 3]; 3];
        let rho = |s: f64| f.base_radius + (f.tip_radius - f.base_radius) * s / f.length;
        let hs = f.length / ns as f64;
        for is in 0..=ns {
            let ws = if is == 0 || is == ns {
                1.0
            } else if is % 2 == 1 {
                4.0
            } else {
                2.0
            } * hs
                / 3.0;
            let s = is as f64 * hs;
            let big_r = rho(s);
            let hr = big_r / nr as f64;
            for ir in 0..=nr {
                let wr = if ir == 0 || ir == nr {
                    1.0
                } else if ir % 2 == 1 {
                    4.0
                } else {
                    2.0
                } * hr
                    / 3.0;
                let r = ir as f64 * hr;
                for ia in 0..na {
                    let wa = 2.0 * PI / na as f64;
                    let phi = ia as f64 * wa;
                    let dm = density * ws * wr * wa * r;
                    let (sp, cp) = phi.sin_cos();
                    let p = [0, 1, 2].map(|k| s * d[k] + r * cp * u[k] + r * sp * v[k]);
                    mass += dm;
                    for a in 0..3 {
                        first[a] += dm * p[a];
                        for b in 0..3 {
                            second[a][b] += dm * p[a] * p[b];
                        }
                    }
                }
            }
        }
        let com = first.map(|x| x / mass);
        assert!(close(mass, f.mass_from_density(density), 1e-9));
        let want_com = f.com();
        for k in 0..3 {
            assert!(
                (com[k] - want_com[k]).abs() < 1e-12,
                "com {com:?} vs {want_com:?}"
            );
        }
        let j = f.central_inertia(mass);
        // Central second moments, then J = tr(S) 1 - S.
        let mut s = [[0.0; 3]; 3];
        for a in 0..3 {
            for b in 0..3 {
                s[a][b] = second[a][b] - mass * com[a] * com[b];
            }
        }
        let tr = s[0][0] + s[1][1] + s[2][2];
        for a in 0..3 {
            for b in 0..3 {
                let want = if a == b { tr } else { 0.0 } - s[a][b];
                assert!(
                    (j[a][b] - want).abs() < 1e-9 * j[0][0].abs(),
                    "J[{a}][{b}] = {} vs integrated {want}",
                    j[a][b]
                );
            }
        }
    }

    #[test]
    fn cylinder_limit() {
        let (l, r, m) = (0.7, 0.05, 3.0);
        let f = along_z(l, r, r);
        assert!(close(f.volume(), PI * r * r * l, 1e-15));
        assert!(close(f.com_distance(), l / 2.0, 1e-15));
        assert!(close(f.axial_inertia(m), m * r * r / 2.0, 1e-15));
        assert!(close(
            f.transverse_inertia(m),
            m * (3.0 * r * r + l * l) / 12.0,
            1e-14
        ));
        // Nearly equal radii: no cancellation, continuous with the cylinder.
        let g = along_z(l, r, r * (1.0 + 1e-12));
        assert!(close(g.axial_inertia(m), f.axial_inertia(m), 1e-11));
        assert!(close(
            g.transverse_inertia(m),
            f.transverse_inertia(m),
            1e-11
        ));
    }

    #[test]
    fn cone_limit() {
        let (l, r, m) = (0.6, 0.08, 2.0);
        let f = along_z(l, r, 0.0);
        assert!(close(f.volume(), PI * r * r * l / 3.0, 1e-15));
        assert!(close(f.com_distance(), l / 4.0, 1e-15));
        assert!(close(f.axial_inertia(m), 0.3 * m * r * r, 1e-15));
        assert!(close(
            f.transverse_inertia(m),
            3.0 / 80.0 * m * (4.0 * r * r + l * l),
            1e-14
        ));
        // And approaching it continuously.
        let g = along_z(l, r, 1e-9);
        assert!(close(g.com_distance(), l / 4.0, 1e-7));
        assert!(close(g.axial_inertia(m), 0.3 * m * r * r, 1e-7));
    }

    #[test]
    fn tensor_is_symmetric_and_rotates_the_principal_moments() {
        let n = (1.0_f64 + 4.0 + 9.0).sqrt();
        let f = Frustum {
            direction: [1.0 / n, -2.0 / n, 3.0 / n],
            length: 0.45,
            base_radius: 0.05,
            tip_radius: 0.03,
        };
        let m = 2.5;
        let j = f.central_inertia(m);
        for a in 0..3 {
            for b in 0..3 {
                assert_eq!(j[a][b].to_bits(), j[b][a].to_bits());
            }
        }
        let d = f.direction;
        let jd: Vec<f64> = (0..3)
            .map(|a| (0..3).map(|b| j[a][b] * d[b]).sum())
            .collect();
        for a in 0..3 {
            assert!((jd[a] - f.axial_inertia(m) * d[a]).abs() < 1e-15);
        }
        let p = [2.0 / n, 1.0 / n, 0.0]; // perpendicular to d, |p| = sqrt(5)/n
        let jp: Vec<f64> = (0..3)
            .map(|a| (0..3).map(|b| j[a][b] * p[b]).sum())
            .collect();
        for a in 0..3 {
            assert!((jp[a] - f.transverse_inertia(m) * p[a]).abs() < 1e-15);
        }
        let com = f.com();
        for a in 0..3 {
            assert!((com[a] - f.com_distance() * d[a]).abs() < 1e-16);
        }
    }

    #[test]
    fn paper_link_one_by_hand() {
        // docs/method.md §2 link 1: L = 0.5, R = 0.05, r = 0.04, m = 4.
        let f = along_z(0.5, 0.05, 0.04);
        let s2 = 0.05_f64.powi(2) + 0.05 * 0.04 + 0.04_f64.powi(2); // 0.0061
        let sc = 0.5 * (0.0025 + 2.0 * 0.002 + 3.0 * 0.0016) / (4.0 * s2);
        assert!(close(f.com_distance(), sc, 1e-15));
        assert!(close(f.com_distance(), 0.23155737704918034, 1e-12));
    }
}
