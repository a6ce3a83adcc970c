//! What URDF itself does not carry: armature from Drake's transmission extension,
//! gravity from rodilc's `<rodilc:gravity>`, and the robot's registry name.

use super::super::error::problem;
use super::super::scan;
use super::{registry_name, Converter, URDF_GRAVITY};
use crate::diagnostic::Diagnostic;
use crate::validate::robot_name_problem;
use std::collections::HashMap;

impl<'a> Converter<'a> {
    /// Armature per joint from Drake's `<drake:rotor_inertia>` / `<drake:gear_ratio>`.
    pub(super) fn armatures(&self, problems: &mut Vec<Diagnostic>) -> HashMap<&'a str, f64> {
        let mut out = HashMap::new();
        let parse = |value: &scan::ScannedValue,
                     what: &str,
                     t: &str,
                     problems: &mut Vec<Diagnostic>|
         -> Option<f64> {
            match value.text.trim().parse::<f64>() {
                Ok(v) if v.is_finite() && v >= 0.0 => Some(v),
                _ => {
                    problems.push(problem(
                        value.at,
                        format!("transmission `{t}` <{what}>"),
                        format!("value=\"{}\" is not a nonnegative number", value.text),
                    ));
                    None
                }
            }
        };
        for t in &self.doc.transmissions {
            for actuator in &t.actuators {
                let Some(rotor) = &actuator.rotor_inertia else {
                    continue;
                };
                let Some(rotor) = parse(rotor, "drake:rotor_inertia", &t.name, problems) else {
                    continue;
                };
                let ratio = match &actuator.gear_ratio {
                    Some(g) => match parse(g, "drake:gear_ratio", &t.name, problems) {
                        Some(g) => g,
                        None => continue,
                    },
                    None => 1.0,
                };
                for joint in &t.joints {
                    match self.urdf.joints.iter().find(|j| &j.name == joint) {
                        Some(j) => {
                            *out.entry(j.name.as_str()).or_insert(0.0) += rotor * ratio * ratio
                        }
                        None => problems.push(problem(
                            t.at,
                            format!("transmission `{}`", t.name),
                            format!("its joint `{joint}` is not defined; fix the joint name"),
                        )),
                    }
                }
            }
        }
        out
    }

    pub(super) fn gravity(&self, problems: &mut Vec<Diagnostic>) -> [f64; 3] {
        if let Some(g) = self.options.gravity {
            return g;
        }
        let Some(written) = &self.doc.gravity else {
            return URDF_GRAVITY;
        };
        let values: Vec<f64> = written
            .text
            .split_whitespace()
            .map(|v| v.parse::<f64>().unwrap_or(f64::NAN))
            .collect();
        match <[f64; 3]>::try_from(values) {
            Ok(g) if g.iter().all(|x| x.is_finite()) => g,
            _ => {
                problems.push(problem(
                    written.at,
                    "<rodilc:gravity>",
                    format!(
                        "xyz=\"{}\" is not three finite numbers; write e.g. xyz=\"0 0 -9.81\"",
                        written.text
                    ),
                ));
                URDF_GRAVITY
            }
        }
    }

    pub(super) fn robot_name(&self, problems: &mut Vec<Diagnostic>) -> String {
        match &self.options.name {
            Some(name) => {
                if let Some((message, help)) = robot_name_problem(name) {
                    problems.push(problem(
                        None,
                        format!("--name `{name}`"),
                        format!("{message}; {help}"),
                    ));
                }
                name.clone()
            }
            None => registry_name(self.doc.robot_name.as_deref().unwrap_or("")),
        }
    }
}
