//! The body of the fuzz target `urdf_import` (see the parent module).

use std::path::Path;

use super::check_diagnostic;
use crate::load::load_robot_str;
use crate::model::Robot;
use crate::urdf::export::robot_to_urdf;
use crate::urdf::{import_urdf_str, ImportOptions, UrdfError};

/// The URDF target's import options, from the first three bytes: byte 0 picks
/// whether a base, a tip, a name and a gravity are given; bytes 1 and 2 pick the
/// base and the tip among the links the file declares (or a link it lacks).
fn urdf_options(header: &[u8], text: &str) -> ImportOptions {
    let byte = |i: usize| header.get(i).copied().unwrap_or(0);
    // the importer's own scanner: urdf-rs may panic on text the importer refuses first
    let links: Vec<String> = crate::urdf::scan::scan(text)
        .map(|doc| doc.links.into_iter().filter_map(|l| l.name).collect())
        .unwrap_or_default();
    let pick = |selector: u8| match links.len() {
        0 => "missing_link".to_string(),
        n => links
            .get(selector as usize % (n + 1))
            .cloned()
            .unwrap_or_else(|| "missing_link".to_string()),
    };
    let flags = byte(0);
    ImportOptions {
        base: (flags & 1 != 0).then(|| pick(byte(1))),
        tip: (flags & 2 != 0).then(|| pick(byte(2))),
        name: (flags & 4 != 0)
            .then(|| ["fuzz_arm", "Fuzz-Arm", "", "type"][(flags >> 4 & 3) as usize].to_string()),
        gravity: (flags & 8 != 0).then_some([0.0, -9.81, 0.0]),
        // snapping off keeps rounding noise: the written robot must still load back
        snap_tolerance: (flags & 64 != 0).then_some(0.0),
    }
}

/// Fuzz target `urdf_import`: three header bytes (see [`urdf_options`]), then URDF
/// text. An import that succeeds writes a robot file that loads back into the same
/// robot, and exports a URDF that imports again; one that fails has well-formed
/// diagnostics.
pub fn urdf_import(data: &[u8]) {
    let (header, body) = data.split_at(data.len().min(3));
    let text = String::from_utf8_lossy(body);
    let path = Path::new("fuzz.urdf");
    let options = urdf_options(header, &text);
    match import_urdf_str(&text, path, &options) {
        Ok(imported) => {
            let yaml = imported.to_yaml();
            match load_robot_str(&yaml, path) {
                Ok(robot) => assert_eq!(robot, imported.robot, "written robot differs:\n{yaml}"),
                Err(e) => panic!("the written robot file does not load: {e}\n{yaml}"),
            }
            check_export(&imported.robot);
        }
        Err(UrdfError::Invalid { problems, .. }) => {
            assert!(!problems.is_empty(), "an invalid urdf without problems");
            problems.iter().for_each(check_diagnostic);
        }
        Err(e @ UrdfError::Read { .. }) => panic!("reading text cannot fail: {e}"),
    }
}

/// The robot exported to URDF (`rodilc export-urdf`) imports again, with the same
/// name, links and joint kinds.
fn check_export(robot: &Robot) {
    let urdf = robot_to_urdf(robot);
    let back = import_urdf_str(&urdf, Path::new("exported.urdf"), &ImportOptions::default())
        .unwrap_or_else(|e| panic!("the exported urdf does not import: {e}\n{urdf}"))
        .robot;
    let outline = |r: &Robot| {
        let links: Vec<_> = r
            .links
            .iter()
            .map(|l| (l.name.clone(), l.joint.kind))
            .collect();
        (r.name.clone(), links)
    };
    assert_eq!(outline(&back), outline(robot), "exported:\n{urdf}");
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_committed_urdf_inputs_replay_without_a_failure() {
        super::super::replay("urdf_import", super::urdf_import);
    }
}
