//! Small 3-D helpers for the URDF conversion: vectors, rotation matrices, rigid
//! transforms and URDF's roll-pitch-yaw convention.
//!
//! URDF's `rpy = (r, p, y)` is the fixed-axis X-Y-Z rotation
//! `R = Rz(y) Ry(p) Rx(r)`.

pub type Vec3 = [f64; 3];
/// Row-major 3x3 matrix.
pub type Mat3 = [[f64; 3]; 3];

pub const IDENTITY: Mat3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

pub fn add(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

pub fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub fn scale(s: f64, a: Vec3) -> Vec3 {
    [s * a[0], s * a[1], s * a[2]]
}

pub fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub fn norm(a: Vec3) -> f64 {
    dot(a, a).sqrt()
}

pub fn mat_vec(m: &Mat3, v: Vec3) -> Vec3 {
    [dot(m[0], v), dot(m[1], v), dot(m[2], v)]
}

pub fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut out = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            out[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    out
}

pub fn transpose(m: &Mat3) -> Mat3 {
    let mut out = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            out[i][j] = m[j][i];
        }
    }
    out
}

pub fn mat_add(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut out = *a;
    for i in 0..3 {
        for j in 0..3 {
            out[i][j] += b[i][j];
        }
    }
    out
}

/// `R J R^T`: a tensor given in a frame with orientation `R`, re-expressed in the
/// outer frame. The result is symmetrised to remove rounding asymmetry.
pub fn rotate_tensor(r: &Mat3, j: &Mat3) -> Mat3 {
    let out = mat_mul(&mat_mul(r, j), &transpose(r));
    let mut sym = out;
    for i in 0..3 {
        for k in 0..3 {
            sym[i][k] = 0.5 * (out[i][k] + out[k][i]);
        }
    }
    sym
}

/// Inertia of a point mass `m` at offset `d` from the reference point:
/// `m (|d|^2 I - d d^T)` (parallel-axis theorem).
pub fn point_mass_inertia(m: f64, d: Vec3) -> Mat3 {
    let d2 = dot(d, d);
    let mut out = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            let delta = if i == j { d2 } else { 0.0 };
            out[i][j] = m * (delta - d[i] * d[j]);
        }
    }
    out
}

/// URDF roll-pitch-yaw to a rotation matrix, `Rz(y) Ry(p) Rx(r)`.
pub fn rpy_to_matrix(rpy: Vec3) -> Mat3 {
    let (sr, cr) = rpy[0].sin_cos();
    let (sp, cp) = rpy[1].sin_cos();
    let (sy, cy) = rpy[2].sin_cos();
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

/// A rotation matrix to URDF roll-pitch-yaw (pitch in `[-pi/2, pi/2]`).
pub fn matrix_to_rpy(m: &Mat3) -> Vec3 {
    let sin_pitch = (-m[2][0]).clamp(-1.0, 1.0);
    if sin_pitch.abs() > 1.0 - 1e-12 {
        // Gimbal lock: only roll -/+ yaw is determined; put it all in yaw.
        let pitch = sin_pitch.signum() * std::f64::consts::FRAC_PI_2;
        let yaw = (-m[0][1]).atan2(m[1][1]);
        [0.0, pitch, yaw]
    } else {
        [
            m[2][1].atan2(m[2][2]),
            sin_pitch.asin(),
            m[1][0].atan2(m[0][0]),
        ]
    }
}

/// The rotation that turns `+z` onto the unit vector `d` with the smallest angle.
pub fn rotation_z_to(d: Vec3) -> Mat3 {
    let z = [0.0, 0.0, 1.0];
    let c = dot(z, d);
    if c > 1.0 - 1e-15 {
        return IDENTITY;
    }
    if c < -1.0 + 1e-15 {
        // Half turn about x.
        return [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]];
    }
    let axis = cross(z, d);
    let s = norm(axis);
    let k = scale(1.0 / s, axis);
    axis_angle(k, s.atan2(c))
}

/// Rotation by `angle` about the unit vector `k` (Rodrigues' formula).
pub fn axis_angle(k: Vec3, angle: f64) -> Mat3 {
    let (s, c) = angle.sin_cos();
    let kx = [[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]];
    let kx2 = mat_mul(&kx, &kx);
    let mut out = IDENTITY;
    for i in 0..3 {
        for j in 0..3 {
            out[i][j] += s * kx[i][j] + (1.0 - c) * kx2[i][j];
        }
    }
    out
}

/// A rigid transform: `x_outer = rotation x_inner + translation`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    pub rotation: Mat3,
    pub translation: Vec3,
}

impl Transform {
    pub const IDENTITY: Transform = Transform {
        rotation: IDENTITY,
        translation: [0.0; 3],
    };

    /// The transform of a URDF `<origin xyz rpy>`.
    pub fn from_xyz_rpy(xyz: Vec3, rpy: Vec3) -> Self {
        Transform {
            rotation: rpy_to_matrix(rpy),
            translation: xyz,
        }
    }

    /// `self * inner`: first `inner`, then `self`.
    pub fn compose(&self, inner: &Transform) -> Transform {
        Transform {
            rotation: mat_mul(&self.rotation, &inner.rotation),
            translation: add(mat_vec(&self.rotation, inner.translation), self.translation),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &Mat3, b: &Mat3, tol: f64) -> bool {
        (0..3).all(|i| (0..3).all(|j| (a[i][j] - b[i][j]).abs() < tol))
    }

    #[test]
    fn rpy_matches_the_product_of_elementary_rotations() {
        let (r, p, y) = (0.3, -1.1, 2.4);
        let rx = axis_angle([1.0, 0.0, 0.0], r);
        let ry = axis_angle([0.0, 1.0, 0.0], p);
        let rz = axis_angle([0.0, 0.0, 1.0], y);
        let expected = mat_mul(&rz, &mat_mul(&ry, &rx));
        assert!(close(&rpy_to_matrix([r, p, y]), &expected, 1e-15));
    }

    #[test]
    fn matrix_to_rpy_inverts_rpy_to_matrix() {
        for rpy in [
            [0.3, -1.1, 2.4],
            [-2.9, 0.2, -0.7],
            [0.0, 1.5, 0.0],
            [1.0, 0.0, -3.0],
        ] {
            let m = rpy_to_matrix(rpy);
            let back = matrix_to_rpy(&m);
            assert!(
                close(&rpy_to_matrix(back), &m, 1e-12),
                "{rpy:?} -> {back:?}"
            );
        }
        // Gimbal lock keeps the rotation.
        let m = rpy_to_matrix([0.4, std::f64::consts::FRAC_PI_2, -0.3]);
        assert!(close(&rpy_to_matrix(matrix_to_rpy(&m)), &m, 1e-9));
    }

    #[test]
    fn rotation_z_to_maps_z_onto_the_direction() {
        let s = 1.0 / 3f64.sqrt();
        for d in [
            [1.0, 0.0, 0.0],
            [0.0, 0.0, -1.0],
            [0.0, 0.0, 1.0],
            [s, -s, s],
            [0.0, 1.0, 0.0],
        ] {
            let r = rotation_z_to(d);
            let z = mat_vec(&r, [0.0, 0.0, 1.0]);
            assert!(norm(sub(z, d)) < 1e-15, "{d:?} -> {z:?}");
            assert!(close(&mat_mul(&r, &transpose(&r)), &IDENTITY, 1e-15));
        }
    }

    #[test]
    fn parallel_axis_of_a_point_mass() {
        // 2 kg at (0, 3, 0): Ixx = Izz = 18, Iyy = 0.
        let j = point_mass_inertia(2.0, [0.0, 3.0, 0.0]);
        assert_eq!(j, [[18.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 18.0]]);
    }
}
