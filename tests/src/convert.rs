//! Conversions between model-gen's [`InertialParams`] and the generated crate's
//! [`generated::Params`] (same field order: mass, com, inertia `[xx, yy, zz, xy, xz, yz]`,
//! armature).

use generated::{LinkParams, Params};
use robot::model::InertialParams;

/// `params` as the generated crate's type; panics if `params.len() != N`.
pub fn to_generated<const N: usize>(params: &[InertialParams]) -> Params<f64, N> {
    assert_eq!(
        params.len(),
        N,
        "{} parameter sets for {N} links",
        params.len()
    );
    Params {
        links: std::array::from_fn(|i| {
            let p = &params[i];
            LinkParams {
                mass: p.mass,
                com: p.com,
                inertia: p.inertia,
                armature: p.armature,
            }
        }),
    }
}

/// The generated crate's parameters as model-gen's type.
pub fn from_generated<const N: usize>(params: &Params<f64, N>) -> Vec<InertialParams> {
    params
        .links
        .iter()
        .map(|l| InertialParams {
            mass: l.mass,
            com: l.com,
            inertia: l.inertia,
            armature: l.armature,
        })
        .collect()
}
