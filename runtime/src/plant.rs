//! The simulated "real" robot (docs/method.md §2, uncertainty): the nominal robot with
//! every link's mass and central inertia scaled by a per-link factor (same
//! geometry, armature unchanged) and optionally a point payload on the last link.
//! The controller only ever sees the nominal parameters.

use generated::Params;
use thiserror::Error;

/// A point mass rigidly attached to the last link.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Payload {
    /// Mass in kg.
    pub mass: f64,
    /// Position relative to the last joint point `O_n`, reference axes (like `com`).
    pub position: [f64; 3],
}

/// How the real robot differs from the model.
#[derive(Clone, Debug, PartialEq)]
pub struct Uncertainty {
    /// Factor on each link's mass and central inertia (1.15 for the paper's experiment,
    /// docs/method.md §2.3).
    pub mass_scale: Vec<f64>,
    /// A point mass on the last link, if any.
    pub payload: Option<Payload>,
}

#[derive(Debug, Error, PartialEq)]
/// Why an uncertainty cannot be applied to the robot.
pub enum PlantError {
    #[error("uncertainty.mass_scale has {found} values, the robot has {expected} links")]
    /// `uncertainty.mass_scale` does not have one value per link.
    MassScaleLength {
        /// The robot's number of links.
        expected: usize,
        /// The number of values given.
        found: usize,
    },
    #[error(
        "uncertainty.payload changes {parameter} of link `{link}`, which is zero in the robot \
         file and so fixed at zero in the generated code"
    )]
    /// The payload would change a parameter the generated code fixes at zero.
    StructuralZero {
        /// The link the parameter belongs to.
        link: String,
        /// The parameter, e.g. `com[1]`.
        parameter: &'static str,
    },
}

const INERTIA_NAMES: [&str; 6] = [
    "inertia.xx",
    "inertia.yy",
    "inertia.zz",
    "inertia.xy",
    "inertia.xz",
    "inertia.yz",
];
const COM_NAMES: [&str; 3] = ["com.x", "com.y", "com.z"];

/// The real robot's parameters: `nominal` with masses and inertias scaled, plus
/// the payload merged into the last link (new centre of mass; central inertia by
/// the parallel-axis theorem, `J += m (|d|^2 I - d d^T)` for each part's offset `d`).
pub fn true_params<const N: usize>(
    nominal: &Params<f64, N>,
    link_names: &[&str; N],
    uncertainty: &Uncertainty,
) -> Result<Params<f64, N>, PlantError> {
    let factors: [f64; N] =
        uncertainty
            .mass_scale
            .as_slice()
            .try_into()
            .map_err(|_| PlantError::MassScaleLength {
                expected: N,
                found: uncertainty.mass_scale.len(),
            })?;
    let mut out = nominal.with_mass_scale(&factors);
    let (Some(payload), Some(last)) = (uncertainty.payload, N.checked_sub(1)) else {
        return Ok(out);
    };
    if payload.mass == 0.0 {
        return Ok(out);
    }
    let link = out.links[last];
    let total = link.mass + payload.mass;
    let com: [f64; 3] = std::array::from_fn(|k| {
        (link.mass * link.com[k] + payload.mass * payload.position[k]) / total
    });
    let mut inertia = link.inertia;
    for (mass, point) in [(link.mass, link.com), (payload.mass, payload.position)] {
        let d: [f64; 3] = std::array::from_fn(|k| point[k] - com[k]);
        let d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        inertia[0] += mass * (d2 - d[0] * d[0]);
        inertia[1] += mass * (d2 - d[1] * d[1]);
        inertia[2] += mass * (d2 - d[2] * d[2]);
        inertia[3] -= mass * d[0] * d[1];
        inertia[4] -= mass * d[0] * d[2];
        inertia[5] -= mass * d[1] * d[2];
    }
    let nominal_link = nominal.links[last];
    let structural_zero = |before: f64, after: f64| before == 0.0 && after.abs() > 1e-12 * total;
    for k in 0..3 {
        if structural_zero(nominal_link.com[k], com[k]) {
            return Err(PlantError::StructuralZero {
                link: link_names[last].to_string(),
                parameter: COM_NAMES[k],
            });
        }
    }
    for k in 0..6 {
        if structural_zero(nominal_link.inertia[k], inertia[k]) {
            return Err(PlantError::StructuralZero {
                link: link_names[last].to_string(),
                parameter: INERTIA_NAMES[k],
            });
        }
    }
    out.links[last].mass = total;
    out.links[last].com = com;
    out.links[last].inertia = inertia;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use generated::LinkParams;

    fn two_links() -> Params<f64, 2> {
        let link = |m: f64| LinkParams {
            mass: m,
            com: [0.2, 0.0, 0.0],
            inertia: [0.001, 0.01, 0.01, 0.0, 0.0, 0.0],
            armature: 0.5,
        };
        Params {
            links: [link(2.0), link(1.0)],
        }
    }

    #[test]
    fn mass_scale_scales_mass_and_inertia_but_not_armature_or_geometry() {
        let u = Uncertainty {
            mass_scale: vec![1.15, 1.15],
            payload: None,
        };
        let p = true_params(&two_links(), &["a", "b"], &u).unwrap();
        assert!((p.links[0].mass - 2.3).abs() < 1e-15);
        assert!((p.links[1].inertia[1] - 0.0115).abs() < 1e-15);
        assert_eq!(p.links[1].armature, 0.5);
        assert_eq!(p.links[1].com, [0.2, 0.0, 0.0]);
        let bad = Uncertainty {
            mass_scale: vec![1.0],
            payload: None,
        };
        assert_eq!(
            true_params(&two_links(), &["a", "b"], &bad),
            Err(PlantError::MassScaleLength {
                expected: 2,
                found: 1
            })
        );
    }

    #[test]
    fn payload_on_the_link_axis_follows_the_parallel_axis_theorem() {
        // Link b: 1 kg at x = 0.2; payload 0.5 kg at x = 0.5. Combined com at 0.3.
        // Inertia about the new com around y: 0.01 + 1 * 0.1^2 + 0.5 * 0.2^2 = 0.04.
        let u = Uncertainty {
            mass_scale: vec![1.0, 1.0],
            payload: Some(Payload {
                mass: 0.5,
                position: [0.5, 0.0, 0.0],
            }),
        };
        let p = true_params(&two_links(), &["a", "b"], &u).unwrap();
        let b = p.links[1];
        assert!((b.mass - 1.5).abs() < 1e-15);
        assert!((b.com[0] - 0.3).abs() < 1e-15);
        assert!((b.inertia[1] - 0.04).abs() < 1e-15);
        assert!((b.inertia[2] - 0.04).abs() < 1e-15);
        assert!((b.inertia[0] - 0.001).abs() < 1e-15);
        assert_eq!(p.links[0], two_links().links[0]);
    }

    #[test]
    fn payload_off_the_axis_is_refused_when_the_code_fixes_that_value_at_zero() {
        let u = Uncertainty {
            mass_scale: vec![1.0, 1.0],
            payload: Some(Payload {
                mass: 0.5,
                position: [0.5, 0.1, 0.0],
            }),
        };
        let err = true_params(&two_links(), &["a", "b"], &u).unwrap_err();
        assert_eq!(
            err,
            PlantError::StructuralZero {
                link: "b".into(),
                parameter: "com.y"
            }
        );
        assert!(err.to_string().contains("zero in the robot file"));
    }
}
