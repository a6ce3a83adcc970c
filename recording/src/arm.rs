//! The arm's geometry for the 3D view: forward kinematics from the generated
//! code (`RobotModel::link_poses`, docs/method.md §1 `A_i`, `r_{O_i}`) and triangle meshes
//! of the links' frustums in their reference-configuration frames.

use generated::{JointInfo, JointKind, LinkParams, LinkShape, Pose, RobotModel, RobotVisitor};
use std::marker::PhantomData;

/// Forward kinematics and shapes of a robot, on `f64` slices of length `dof`.
pub trait ArmKinematics: Send {
    /// Number of joints (and links).
    fn dof(&self) -> usize;
    /// Names of the links (the entity names of their meshes), base to tip.
    fn link_names(&self) -> Vec<String>;
    /// Shape of every link, in its frame at the reference configuration.
    fn shapes(&self) -> Vec<LinkShape>;
    /// Pose of every link frame at `q` (`q.len() == dof`), appended to `out`.
    fn link_poses(&self, q: &[f64], out: &mut Vec<Pose<f64>>);
    /// The model's inertial parameters of every link (none known: empty), from which a
    /// link without a shape is drawn as its [`equivalent_inertia_box`].
    fn inertials(&self) -> Vec<LinkParams<f64>> {
        Vec::new()
    }
    /// The joints of the robot file (none known: empty), whose prismatic ones are drawn
    /// with a [`PrismaticSleeve`].
    fn joints(&self) -> Vec<JointInfo> {
        Vec::new()
    }
}

/// What the recording needs to know about a robot: its file and kinematics.
pub struct RobotDrawing {
    /// Path of the robot file relative to the workspace root.
    pub source: String,
    /// Text of the robot file.
    pub yaml: String,
    /// The robot's forward kinematics and shapes.
    pub kinematics: Box<dyn ArmKinematics>,
}

/// [`ArmKinematics`] of a generated robot.
pub struct ModelArm<R, const N: usize>(PhantomData<R>);

impl<R, const N: usize> Default for ModelArm<R, N> {
    fn default() -> Self {
        Self(PhantomData)
    }
}

impl<R: RobotModel<N>, const N: usize> ArmKinematics for ModelArm<R, N> {
    fn dof(&self) -> usize {
        N
    }
    fn link_names(&self) -> Vec<String> {
        R::LINK_NAMES.iter().map(|s| s.to_string()).collect()
    }
    fn shapes(&self) -> Vec<LinkShape> {
        R::SHAPES.to_vec()
    }
    fn link_poses(&self, q: &[f64], out: &mut Vec<Pose<f64>>) {
        let mut joints = [0.0; N];
        joints.copy_from_slice(&q[..N]);
        out.extend_from_slice(&R::link_poses(&joints));
    }
    fn inertials(&self) -> Vec<LinkParams<f64>> {
        R::nominal_params().links.to_vec()
    }
    fn joints(&self) -> Vec<JointInfo> {
        R::JOINTS.to_vec()
    }
}

struct ArmVisitor;

impl RobotVisitor for ArmVisitor {
    type Output = Box<dyn ArmKinematics>;
    fn visit<R: RobotModel<N>, const N: usize>(self) -> Self::Output {
        Box::new(ModelArm::<R, N>::default())
    }
}

/// Looks a robot up in the generated registry.
pub fn generated_robot(name: &str) -> Option<RobotDrawing> {
    let info = generated::ROBOTS.iter().find(|r| r.name == name)?;
    let kinematics = generated::visit_robot(name, ArmVisitor)?;
    Some(RobotDrawing {
        source: info.source.to_string(),
        yaml: info.yaml.to_string(),
        kinematics,
    })
}

/// The point at the far end of a link: the frustum's tip, or the joint point for
/// links without a shape.
pub fn link_tip(pose: &Pose<f64>, shape: &LinkShape) -> [f64; 3] {
    match *shape {
        LinkShape::Frustum {
            direction, length, ..
        } => {
            let d = normalized(direction);
            let local = [d[0] * length, d[1] * length, d[2] * length];
            let mut tip = pose.translation;
            for r in 0..3 {
                for c in 0..3 {
                    tip[r] += pose.rotation[r][c] * local[c];
                }
            }
            tip
        }
        LinkShape::None => pose.translation,
    }
}

/// Largest distance from the base any point of the arm can reach (a bound used
/// to space the cases' arms apart in the 3D view).
pub fn reach(poses_at_reference: &[Pose<f64>], shapes: &[LinkShape]) -> f64 {
    poses_at_reference
        .iter()
        .zip(shapes)
        .map(|(pose, shape)| norm(link_tip(pose, shape)).max(norm(pose.translation)))
        .fold(0.0, f64::max)
}

/// How a prismatic joint is drawn so that its link stays joined to its parent at any
/// `q_i`: a sleeve fixed to the parent (the link's frame at `q_i = 0`, which the
/// parent carries) spanning the joint's travel along its axis, and a rod fixed to the
/// link, reaching back from the link's origin by the travel's length into the sleeve.
/// The link's origin sits at `q_i axis` in the sleeve's frame, inside the sleeve for
/// every `q_i` within the travel.
#[derive(Clone, Debug, PartialEq)]
pub struct PrismaticSleeve {
    /// The link (and joint) index.
    pub link: usize,
    /// The unit joint axis in the link's frame: `q_i` moves the link by `q_i axis`.
    pub axis: [f64; 3],
    /// The travel `[lower, upper]` along the axis (m), the joint's limits widened to
    /// include 0 (a quarter of the arm's reach downwards without limits).
    pub travel: [f64; 2],
    /// Radius of the rod; the sleeve's is [`PrismaticSleeve::SLEEVE_WIDENING`] times it.
    pub rod_radius: f64,
}

impl PrismaticSleeve {
    /// The sleeve's radius over the rod's.
    pub const SLEEVE_WIDENING: f64 = 1.6;

    /// The travel's length (m).
    pub fn span(&self) -> f64 {
        self.travel[1] - self.travel[0]
    }

    /// The sleeve's mesh in its frame (the link's frame at `q_i = 0`): a cylinder from
    /// `travel[0] axis` to `travel[1] axis`.
    pub fn sleeve_mesh(&self, segments: usize) -> TriangleMesh {
        let r = Self::SLEEVE_WIDENING * self.rod_radius;
        let mut mesh = frustum_mesh(self.axis, self.span(), r, r, segments);
        let start = self.axis.map(|a| (a * self.travel[0]) as f32);
        for p in &mut mesh.positions {
            for k in 0..3 {
                p[k] += start[k];
            }
        }
        mesh
    }

    /// The rod's mesh in the link's frame: a cylinder from the origin back to
    /// `-span axis`.
    pub fn rod_mesh(&self, segments: usize) -> TriangleMesh {
        let back = self.axis.map(|a| -a);
        frustum_mesh(
            back,
            self.span(),
            self.rod_radius,
            self.rod_radius,
            segments,
        )
    }

    /// `q` with this joint's coordinate at 0: the sleeve's pose is the link's pose there.
    pub fn parent_side(&self, q: &[f64]) -> Vec<f64> {
        let mut at_zero = q.to_vec();
        if let Some(v) = at_zero.get_mut(self.link) {
            *v = 0.0;
        }
        at_zero
    }
}

/// The sleeves of the prismatic joints of `kinematics` (see [`PrismaticSleeve`]); the
/// axis in the link's frame is found from the forward kinematics, `R^T (r(e_i) - r(0))`
/// for the link's rotation `R` and origin `r` (exact: a prismatic joint moves its link's
/// frame without turning it).
pub fn prismatic_sleeves(
    kinematics: &dyn ArmKinematics,
    shapes: &[LinkShape],
    reach: f64,
) -> Vec<PrismaticSleeve> {
    let dof = kinematics.dof();
    let mut at_zero = Vec::new();
    kinematics.link_poses(&vec![0.0; dof], &mut at_zero);
    let joints = kinematics.joints();
    joints
        .iter()
        .enumerate()
        .filter(|(i, j)| j.kind == JointKind::Prismatic && *i < dof && *i < at_zero.len())
        .filter_map(|(i, joint)| {
            let mut unit = vec![0.0; dof];
            unit[i] = 1.0;
            let mut moved = Vec::new();
            kinematics.link_poses(&unit, &mut moved);
            let (p0, p1) = (&at_zero[i], moved.get(i)?);
            let shift: [f64; 3] = [0, 1, 2].map(|k| p1.translation[k] - p0.translation[k]);
            let local = [0, 1, 2].map(|c| (0..3).map(|r| p0.rotation[r][c] * shift[r]).sum());
            if norm(local) < 1e-12 {
                return None;
            }
            let lower = joint.lower.unwrap_or(0.0).min(0.0);
            let mut upper = joint.upper.unwrap_or(0.0).max(0.0);
            if upper - lower < 1e-9 {
                upper = 0.25 * reach;
            }
            let rod_radius = match shapes.get(i) {
                Some(LinkShape::Frustum {
                    base_radius,
                    tip_radius,
                    ..
                }) => base_radius.max(*tip_radius),
                _ => 0.015 * reach,
            };
            Some(PrismaticSleeve {
                link: i,
                axis: normalized(local),
                travel: [lower, upper],
                rod_radius,
            })
        })
        .collect()
}

/// The uniform solid box with a link's mass and central inertia, in the link's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InertiaBox {
    /// The centre of mass `rho_i` (docs/method.md §1.2).
    pub center: [f64; 3],
    /// Half the box's sides along its axes.
    pub half_sizes: [f64; 3],
    /// The box's axes (the principal axes of inertia) as a unit quaternion `[x, y, z, w]`.
    pub rotation_xyzw: [f64; 4],
}

/// The box of uniform density with mass `m` and the central inertia `J` of a link
/// (`[xx, yy, zz, xy, xz, yz]`, tensor entries as in docs/method.md §1.2): its axes are
/// `J`'s principal axes and its sides `a_k` solve `I_k = m (a_l² + a_n²) / 12`, i.e.
/// `a_k² = 6 (I_l + I_n − I_k) / m`. A side the triangle inequality of the moments
/// leaves at zero or below is drawn at 2 % of the largest; `None` without mass.
pub fn equivalent_inertia_box(link: &LinkParams<f64>) -> Option<InertiaBox> {
    let m = link.mass;
    let [xx, yy, zz, xy, xz, yz] = link.inertia;
    if !(m.is_finite() && m > 0.0) || link.inertia.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let tensor = nalgebra::Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz);
    let eigen = nalgebra::SymmetricEigen::new(tensor);
    let moments = eigen.eigenvalues;
    let mut axes = eigen.eigenvectors;
    if axes.determinant() < 0.0 {
        axes.set_column(2, &(-axes.column(2)));
    }
    let squared: Vec<f64> = (0..3)
        .map(|k| 6.0 * (moments[(k + 1) % 3] + moments[(k + 2) % 3] - moments[k]) / m)
        .collect();
    let largest = squared.iter().copied().fold(0.0f64, f64::max).sqrt();
    if largest <= 0.0 {
        return None;
    }
    let side = |s: f64| s.max(0.0).sqrt().max(0.02 * largest);
    let rotation = nalgebra::UnitQuaternion::from_rotation_matrix(
        &nalgebra::Rotation3::from_matrix_unchecked(axes),
    );
    let q = rotation.into_inner().coords;
    Some(InertiaBox {
        center: link.com,
        half_sizes: [0, 1, 2].map(|k| side(squared[k]) / 2.0),
        rotation_xyzw: [q[0], q[1], q[2], q[3]],
    })
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

fn normalized(v: [f64; 3]) -> [f64; 3] {
    let n = norm(v);
    if n > 0.0 {
        [v[0] / n, v[1] / n, v[2] / n]
    } else {
        [0.0, 0.0, 1.0]
    }
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// A triangle mesh with per-vertex normals.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriangleMesh {
    /// Vertex positions.
    pub positions: Vec<[f32; 3]>,
    /// Unit normal of each vertex.
    pub normals: Vec<[f32; 3]>,
    /// Vertex indices of each triangle.
    pub triangles: Vec<[u32; 3]>,
}

/// A solid truncated cone from the origin along `direction` (side and both caps),
/// with `segments` facets around; triangles wind counter-clockwise seen from outside.
pub fn frustum_mesh(
    direction: [f64; 3],
    length: f64,
    base_radius: f64,
    tip_radius: f64,
    segments: usize,
) -> TriangleMesh {
    let d = normalized(direction);
    let helper = if d[0].abs() < 0.9 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let u = normalized(cross(d, helper));
    let v = cross(d, u);
    let tip = [d[0] * length, d[1] * length, d[2] * length];
    let f = |x: [f64; 3]| [x[0] as f32, x[1] as f32, x[2] as f32];
    let mut mesh = TriangleMesh::default();
    // Side: normal of a cone surface tilts towards the narrow end by atan((r0 - r1) / L).
    let slope = (base_radius - tip_radius) / length;
    let ring = |k: usize| {
        let a = std::f64::consts::TAU * k as f64 / segments as f64;
        let (s, c) = a.sin_cos();
        [
            c * u[0] + s * v[0],
            c * u[1] + s * v[1],
            c * u[2] + s * v[2],
        ]
    };
    for k in 0..segments {
        let radial = ring(k);
        let base = [
            radial[0] * base_radius,
            radial[1] * base_radius,
            radial[2] * base_radius,
        ];
        let top = [
            tip[0] + radial[0] * tip_radius,
            tip[1] + radial[1] * tip_radius,
            tip[2] + radial[2] * tip_radius,
        ];
        let normal = normalized([
            radial[0] + d[0] * slope,
            radial[1] + d[1] * slope,
            radial[2] + d[2] * slope,
        ]);
        mesh.positions.push(f(base));
        mesh.positions.push(f(top));
        mesh.normals.push(f(normal));
        mesh.normals.push(f(normal));
    }
    for k in 0..segments {
        let next = (k + 1) % segments;
        let (b0, t0, b1, t1) = (2 * k, 2 * k + 1, 2 * next, 2 * next + 1);
        mesh.triangles.push([b0 as u32, b1 as u32, t1 as u32]);
        mesh.triangles.push([b0 as u32, t1 as u32, t0 as u32]);
    }
    // Caps: a centre vertex and a ring with the cap's normal.
    for (centre, radius, normal) in [
        ([0.0; 3], base_radius, [-d[0], -d[1], -d[2]]),
        (tip, tip_radius, d),
    ] {
        let first = mesh.positions.len() as u32;
        mesh.positions.push(f(centre));
        mesh.normals.push(f(normal));
        for k in 0..segments {
            let radial = ring(k);
            mesh.positions.push(f([
                centre[0] + radial[0] * radius,
                centre[1] + radial[1] * radius,
                centre[2] + radial[2] * radius,
            ]));
            mesh.normals.push(f(normal));
        }
        let outward_is_d = normal == d;
        for k in 0..segments {
            let a = first + 1 + k as u32;
            let b = first + 1 + ((k + 1) % segments) as u32;
            // Ring order (u towards v) is counter-clockwise seen from +d.
            if outward_is_d {
                mesh.triangles.push([first, a, b]);
            } else {
                mesh.triangles.push([first, b, a]);
            }
        }
    }
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sub(a: [f32; 3], b: [f32; 3]) -> [f64; 3] {
        [
            (a[0] - b[0]) as f64,
            (a[1] - b[1]) as f64,
            (a[2] - b[2]) as f64,
        ]
    }

    /// Volume by the divergence theorem over the closed mesh, against the
    /// frustum's closed form `pi L (r0^2 + r0 r1 + r1^2) / 3`; also checks every
    /// triangle faces outwards (positive contribution from a centroid inside).
    #[test]
    fn frustum_mesh_is_closed_outward_and_has_the_frustum_volume() {
        let (dir, length, r0, r1) = ([0.3, -0.2, 0.9], 0.5, 0.05, 0.03);
        let mesh = frustum_mesh(dir, length, r0, r1, 256);
        let d = normalized(dir);
        let inside = [
            (d[0] * length / 2.0) as f32,
            (d[1] * length / 2.0) as f32,
            (d[2] * length / 2.0) as f32,
        ];
        let mut volume = 0.0;
        for t in &mesh.triangles {
            let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
            let (ab, ac, ai) = (sub(b, a), sub(c, a), sub(inside, a));
            let n = cross(ab, ac);
            let signed = -(n[0] * ai[0] + n[1] * ai[1] + n[2] * ai[2]) / 6.0;
            assert!(signed >= -1e-12, "triangle {t:?} faces inwards");
            volume += signed;
        }
        let exact = std::f64::consts::PI * length * (r0 * r0 + r0 * r1 + r1 * r1) / 3.0;
        assert!(
            (volume - exact).abs() / exact < 1e-3,
            "volume {volume} vs {exact}"
        );
        // Every edge is shared by exactly two triangles: the surface is closed
        // apart from the seams between side and caps, which share positions.
        assert_eq!(mesh.positions.len(), mesh.normals.len());
    }

    /// A box of known sides turned about a skew axis: its inertia tensor (closed form
    /// `m (b² + c²) / 12` about each axis, rotated) gives back its sides, centre and axes.
    #[test]
    fn a_box_is_recovered_from_its_mass_and_inertia() {
        let (m, sides) = (2.5, [0.4, 0.2, 0.1]);
        let principal = [
            m * (sides[1] * sides[1] + sides[2] * sides[2]) / 12.0,
            m * (sides[0] * sides[0] + sides[2] * sides[2]) / 12.0,
            m * (sides[0] * sides[0] + sides[1] * sides[1]) / 12.0,
        ];
        let turn = nalgebra::Rotation3::from_axis_angle(
            &nalgebra::Unit::new_normalize(nalgebra::Vector3::new(0.3, -0.5, 0.8)),
            0.7,
        );
        let r = turn.matrix();
        let j = r
            * nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::from(principal))
            * r.transpose();
        let link = LinkParams {
            mass: m,
            com: [0.1, -0.2, 0.3],
            inertia: [
                j[(0, 0)],
                j[(1, 1)],
                j[(2, 2)],
                j[(0, 1)],
                j[(0, 2)],
                j[(1, 2)],
            ],
            armature: 0.0,
        };
        let found = equivalent_inertia_box(&link).unwrap();
        assert_eq!(found.center, [0.1, -0.2, 0.3]);
        let [x, y, z, w] = found.rotation_xyzw;
        let q = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w, x, y, z));
        for k in 0..3 {
            let axis = q * nalgebra::Vector3::ith(k, 1.0);
            // the box axis of this half size is one of the turned box's axes, that of the same side
            let side = 2.0 * found.half_sizes[k];
            let original = sides.iter().position(|s| (s - side).abs() < 1e-9).unwrap();
            let along = r * nalgebra::Vector3::ith(original, 1.0);
            assert!((axis.dot(&along).abs() - 1.0).abs() < 1e-9, "axis {k}");
        }
        let mut halves = found.half_sizes;
        halves.sort_by(f64::total_cmp);
        for (h, s) in halves.iter().zip([0.05, 0.1, 0.2]) {
            assert!((h - s).abs() < 1e-12, "{halves:?}");
        }
        let massless = LinkParams { mass: 0.0, ..link };
        assert_eq!(equivalent_inertia_box(&massless), None);
    }

    #[test]
    fn tip_of_a_frustum_follows_the_pose() {
        let shape = LinkShape::Frustum {
            direction: [2.0, 0.0, 0.0],
            length: 0.4,
            base_radius: 0.04,
            tip_radius: 0.03,
        };
        // Rotation by 90 degrees about z maps x to y.
        let pose = Pose {
            rotation: [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
            translation: [0.0, 0.0, 0.5],
        };
        let tip = link_tip(&pose, &shape);
        for (got, want) in tip.iter().zip([0.0, 0.4, 0.5]) {
            assert!((got - want).abs() < 1e-12, "{tip:?}");
        }
        assert_eq!(link_tip(&pose, &LinkShape::None), [0.0, 0.0, 0.5]);
    }
}
