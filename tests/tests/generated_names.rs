//! The names of the `generated` crate against the robot-name check: every item the
//! crate defines at its root (hand-written or emitted) is in
//! `robot::validate::GENERATED_CRATE_ITEMS`, the list has no stale entry, and a robot
//! whose type name would be one of them is refused by validation, so that a new item
//! cannot be forgotten again (a robot named `joint_trig` used to pass the check and
//! then fail to compile).

use robot::validate::{camel_case, robot_name_problem, GENERATED_CRATE_ITEMS};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The names a `pub` item (or `pub use`) adds to the module it is in.
fn public_names(items: &[syn::Item], out: &mut BTreeSet<String>) {
    fn leaf_names(tree: &syn::UseTree, out: &mut BTreeSet<String>) {
        match tree {
            syn::UseTree::Path(p) => leaf_names(&p.tree, out),
            syn::UseTree::Name(n) => {
                out.insert(n.ident.to_string());
            }
            syn::UseTree::Rename(r) => {
                out.insert(r.rename.to_string());
            }
            syn::UseTree::Group(g) => g.items.iter().for_each(|t| leaf_names(t, out)),
            // `pub use robots::*` re-exports the emitted items, collected separately
            syn::UseTree::Glob(_) => {}
        }
    }
    let public = |v: &syn::Visibility| matches!(v, syn::Visibility::Public(_));
    for item in items {
        let name = match item {
            syn::Item::Struct(i) if public(&i.vis) => &i.ident,
            syn::Item::Enum(i) if public(&i.vis) => &i.ident,
            syn::Item::Trait(i) if public(&i.vis) => &i.ident,
            syn::Item::Fn(i) if public(&i.vis) => &i.sig.ident,
            syn::Item::Const(i) if public(&i.vis) => &i.ident,
            syn::Item::Static(i) if public(&i.vis) => &i.ident,
            syn::Item::Type(i) if public(&i.vis) => &i.ident,
            syn::Item::Mod(i) if public(&i.vis) => &i.ident,
            syn::Item::Use(u) if public(&u.vis) => {
                leaf_names(&u.tree, out);
                continue;
            }
            _ => continue,
        };
        out.insert(name.to_string());
    }
}

fn parse(path: &Path, text: &str) -> syn::File {
    syn::parse_file(text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// `JointTrig` → `joint_trig`: the robot name whose type name is `name`.
fn snake_case(name: &str) -> String {
    let mut out = String::new();
    for (i, c) in name.chars().enumerate() {
        if c.is_ascii_uppercase() && i > 0 {
            out.push('_');
        }
        out.push(c.to_ascii_lowercase());
    }
    out
}

#[test]
fn every_item_of_the_generated_crate_is_listed_and_refused_as_a_robot_name() {
    let mut defined = BTreeSet::new();
    let lib = root().join("generated/src/lib.rs");
    public_names(
        &parse(&lib, &std::fs::read_to_string(&lib).unwrap()).items,
        &mut defined,
    );
    // the emitted part, for the shipped robots; the robots' own types are not items
    // of the list
    let generated = model_gen::driver::generate_dir(&root().join("robots"), &root()).unwrap();
    let emitted = parse(Path::new("robots.rs"), &generated.code);
    public_names(&emitted.items, &mut defined);
    let robots: BTreeSet<String> = generated::ROBOTS
        .iter()
        .map(|r| camel_case(r.name))
        .collect();
    let defined: BTreeSet<String> = defined.difference(&robots).cloned().collect();
    let listed: BTreeSet<String> = GENERATED_CRATE_ITEMS
        .iter()
        .map(|i| i.name.to_string())
        .collect();
    assert_eq!(
        defined, listed,
        "generated's root items (left) differ from robot::validate::GENERATED_CRATE_ITEMS (right)"
    );
    for item in GENERATED_CRATE_ITEMS {
        if !item.name.starts_with(|c: char| c.is_ascii_uppercase())
            || item.name.chars().all(|c| !c.is_ascii_lowercase())
        {
            continue; // functions and constants cannot clash with a robot's type name
        }
        let name = snake_case(item.name);
        assert_eq!(camel_case(&name), item.name);
        assert!(
            robot_name_problem(&name).is_some(),
            "a robot named `{name}` would clash with generated::{}",
            item.name
        );
    }
}

#[test]
fn the_emitted_use_list_is_the_imported_part_of_the_list() {
    let generated = model_gen::driver::generate_dir(&root().join("robots"), &root()).unwrap();
    let emitted = parse(Path::new("robots.rs"), &generated.code);
    let uses: Vec<String> = emitted
        .items
        .iter()
        .filter_map(|i| match i {
            syn::Item::Use(u) => Some(quote_use(&u.tree)),
            _ => None,
        })
        .collect();
    let expected: Vec<&str> = GENERATED_CRATE_ITEMS
        .iter()
        .filter(|i| i.imported)
        .map(|i| i.name)
        .collect();
    assert_eq!(uses, [format!("crate::{{{}}}", expected.join(", "))]);
}

fn quote_use(tree: &syn::UseTree) -> String {
    match tree {
        syn::UseTree::Path(p) => format!("{}::{}", p.ident, quote_use(&p.tree)),
        syn::UseTree::Name(n) => n.ident.to_string(),
        syn::UseTree::Group(g) => format!(
            "{{{}}}",
            g.items.iter().map(quote_use).collect::<Vec<_>>().join(", ")
        ),
        _ => panic!("the emitted `use` has a glob or a rename"),
    }
}
