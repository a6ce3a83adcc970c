//! The emit stage: a [`Derivation`] → Rust tokens (`quote!`) → `syn::File` →
//! prettyplease text.
//!
//! Each generated function walks the arena in order over the nodes its outputs
//! reach and binds every operation to a `let`; constants are inlined as
//! `S::from_f64(..)`, each joint's `sin`/`cos` is computed once with `sin_cos`.
//! Output is deterministic: the same robot gives byte-identical code.

use std::collections::BTreeSet;
use std::time::{Duration, Instant};

use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};

use crate::derive::{derive, Derivation, DeriveOptions};
use crate::expr::{Graph, Id, Node, Var};
use robot::model::{JointKind, Robot, Shape};
use robot::validate::GENERATED_CRATE_ITEMS;

mod kernels;
mod split;

/// Operation counts of one generated function (docs/method.md §1 kernels).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct OpCounts {
    /// Additions and subtractions.
    pub adds: usize,
    /// Multiplications.
    pub muls: usize,
    /// Divisions.
    pub divs: usize,
    /// Negations.
    pub negs: usize,
    /// `sin_cos` calls (one per joint angle used).
    pub trig: usize,
    /// `let` bindings.
    pub temporaries: usize,
    /// Multiply-add pairs fused into one `mul_add` / `mul_sub` / `neg_mul_add`
    /// (each still counted once in `adds` and once in `muls`).
    pub fused: usize,
}

impl OpCounts {
    /// Floating-point operations: additions, multiplications, divisions and negations.
    pub fn flops(&self) -> usize {
        self.adds + self.muls + self.divs + self.negs
    }
}

/// Statistics of one generated function.
#[derive(Clone, Debug)]
pub struct FunctionStats {
    /// The function's name, e.g. `mass_matrix`.
    pub name: &'static str,
    /// Its operation counts.
    pub ops: OpCounts,
    /// Time to emit the function's tokens.
    pub emit_time: Duration,
}

/// A generated robot: its code and statistics.
#[derive(Clone, Debug)]
pub struct GeneratedRobot {
    /// Items of the robot (struct + `impl RobotModel`).
    pub tokens: TokenStream,
    /// The robot's type name (`paper_arm` → `PaperArm`).
    pub type_name: Ident,
    /// Statistics of every generated function.
    pub functions: Vec<FunctionStats>,
    /// Time of the symbolic derivation.
    pub derive_time: Duration,
    /// Number of joints.
    pub dof: usize,
}

/// `snake_case` → `CamelCase`.
pub fn type_name(robot_name: &str) -> String {
    robot_name
        .split('_')
        .filter(|s| !s.is_empty())
        .map(|s| {
            let mut c = s.chars();
            match c.next() {
                Some(f) => f.to_ascii_uppercase().to_string() + c.as_str(),
                None => String::new(),
            }
        })
        .collect()
}

fn float(x: f64) -> TokenStream {
    if !x.is_finite() {
        // unreachable for a robot without a `driver::overflow_problem`;
        // a compile error names the problem instead of a panic in proc-macro2
        let message = format!("model-gen: a folded constant is not finite ({x})");
        return quote!(compile_error!(#message));
    }
    let lit = Literal::f64_unsuffixed(x.abs());
    if x.is_sign_negative() && x != 0.0 {
        quote!(-#lit)
    } else {
        quote!(#lit)
    }
}

fn index(i: usize) -> Literal {
    Literal::usize_unsuffixed(i)
}

/// Tokens of an input variable.
fn var_tokens(var: Var) -> TokenStream {
    match var {
        Var::Q(i) => {
            let i = index(i as usize);
            quote!(q[#i])
        }
        Var::Qd(i) => {
            let i = index(i as usize);
            quote!(qd[#i])
        }
        Var::Qdd(i) => {
            let i = index(i as usize);
            quote!(qdd[#i])
        }
        Var::Tau(i) => {
            let i = index(i as usize);
            quote!(tau[#i])
        }
        Var::Mass(i) => {
            let i = index(i as usize);
            quote!(p.links[#i].mass)
        }
        Var::Com(i, k) => {
            let (i, k) = (index(i as usize), index(k as usize));
            quote!(p.links[#i].com[#k])
        }
        Var::Inertia(i, k) => {
            let (i, k) = (index(i as usize), index(k as usize));
            quote!(p.links[#i].inertia[#k])
        }
        Var::Armature(i) => {
            let i = index(i as usize);
            quote!(p.links[#i].armature)
        }
    }
}

/// The statements computing a kernel's roots and their op counts.
struct Body {
    /// The binding of the joint angles' sin/cos, when the kernel uses any.
    trig: Option<TokenStream>,
    /// One `let` per operation node, in arena order, with the node it binds.
    lets: Vec<(Id, TokenStream)>,
    /// The products fused into the sums that use them (no `let` of their own).
    fused: Vec<bool>,
    ops: OpCounts,
}

fn operand(g: &Graph, id: Id) -> TokenStream {
    match g.node(id) {
        Node::Const(bits) => {
            let x = float(f64::from_bits(bits));
            quote!(S::from_f64(#x))
        }
        Node::Var(v) => var_tokens(v),
        Node::Sin(a) | Node::Cos(a) if matches!(g.node(a), Node::Var(Var::Q(_))) => {
            let Node::Var(Var::Q(i)) = g.node(a) else {
                unreachable!()
            };
            if matches!(g.node(id), Node::Sin(_)) {
                let s = format_ident!("s{}", i);
                quote!(#s)
            } else {
                let c = format_ident!("c{}", i);
                quote!(#c)
            }
        }
        _ => {
            let x = format_ident!("x{}", id.index());
            quote!(#x)
        }
    }
}

/// The joints whose angle's sine or cosine `roots` use, in joint order.
fn angles_used(g: &Graph, roots: &[Id]) -> BTreeSet<u16> {
    let reach = g.reachable(roots.iter().copied());
    let mut angles = BTreeSet::new();
    for (i, node) in g.nodes().iter().enumerate() {
        if !reach[i] {
            continue;
        }
        if let Node::Sin(a) | Node::Cos(a) = node {
            if let Node::Var(Var::Q(j)) = g.node(*a) {
                angles.insert(j);
            }
        }
    }
    angles
}

/// Where a kernel gets the sine and cosine of its joint angles.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Trig {
    /// One `S::sin_cos_array` call over the angles it uses.
    Compute,
    /// From a `JointTrig` argument `t` (computed once by `joint_trig`).
    Given,
}

/// The statement that binds `s{j}`, `c{j}` for `angles`.
fn trig_statement(angles: &BTreeSet<u16>, trig: Trig) -> Option<TokenStream> {
    if angles.is_empty() {
        return None;
    }
    let sines: Vec<_> = angles.iter().map(|j| format_ident!("s{}", j)).collect();
    let cosines: Vec<_> = angles.iter().map(|j| format_ident!("c{}", j)).collect();
    let idx: Vec<_> = angles.iter().map(|&j| index(j as usize)).collect();
    Some(match trig {
        Trig::Compute => {
            quote!(let ([#(#sines),*], [#(#cosines),*]) = S::sin_cos_array([#(q[#idx]),*]);)
        }
        Trig::Given => quote! {
            let [#(#sines),*] = [#(t.sin[#idx]),*];
            let [#(#cosines),*] = [#(t.cos[#idx]),*];
        },
    })
}

/// Emits the statements computing `roots`, in arena order.
fn body(g: &Graph, roots: &[Id], trig: Trig) -> Body {
    let reach = g.reachable(roots.iter().copied());
    let mut lets = Vec::new();
    let mut ops = OpCounts::default();
    // sin/cos of joint angles, once per joint
    let angles = angles_used(g, roots);
    let trig_binding = trig_statement(&angles, trig);
    if trig_binding.is_some() && trig == Trig::Compute {
        ops.trig += angles.len();
    }
    let fused = fused_products(g, &reach, roots);
    for (i, node) in g.nodes().iter().enumerate() {
        if !reach[i] || fused[i] {
            continue;
        }
        let name = format_ident!("x{}", i);
        let Some(expr) = node_expression(g, *node, &fused, &mut ops) else {
            continue;
        };
        ops.temporaries += 1;
        lets.push((Id::from_index(i), quote!(let #name = #expr;)));
    }
    Body {
        trig: trig_binding,
        lets,
        fused,
        ops,
    }
}

/// Marks the products fused into the sum that uses them: a product used once,
/// by a sum, becomes its `mul_add` / `mul_sub` / `neg_mul_add`.
fn fused_products(g: &Graph, reach: &[bool], roots: &[Id]) -> Vec<bool> {
    let mut uses = vec![0u32; g.len()];
    for (i, node) in g.nodes().iter().enumerate() {
        if reach[i] {
            for c in node.children() {
                uses[c.index()] += 1;
            }
        }
    }
    for r in roots {
        uses[r.index()] += 1;
    }
    let fusable = |id: Id| matches!(g.node(id), Node::Mul(..)) && uses[id.index()] == 1;
    let mut fused = vec![false; g.len()];
    for (i, node) in g.nodes().iter().enumerate() {
        if !reach[i] {
            continue;
        }
        if let Node::Add(a, b) | Node::Sub(a, b) = *node {
            if fusable(a) {
                fused[a.index()] = true;
            } else if fusable(b) {
                fused[b.index()] = true;
            }
        }
    }
    fused
}

/// The expression bound to an operation node's `let`, counted in `ops`; `None`
/// for the nodes used inline (constants, inputs, the joint angles' sin/cos).
fn node_expression(
    g: &Graph,
    node: Node,
    fused: &[bool],
    ops: &mut OpCounts,
) -> Option<TokenStream> {
    Some(match node {
        Node::Const(_) | Node::Var(_) => return None,
        Node::Sin(a) | Node::Cos(a) if matches!(g.node(a), Node::Var(Var::Q(_))) => return None,
        Node::Sin(a) => {
            ops.trig += 1;
            let a = operand(g, a);
            quote!(#a.sin_cos().0)
        }
        Node::Cos(a) => {
            ops.trig += 1;
            let a = operand(g, a);
            quote!(#a.sin_cos().1)
        }
        Node::Add(a, b) => sum_expression(g, a, b, true, fused, ops),
        Node::Sub(a, b) => sum_expression(g, a, b, false, fused, ops),
        Node::Mul(a, b) => {
            ops.muls += 1;
            let (a, b) = (operand(g, a), operand(g, b));
            quote!(#a * #b)
        }
        Node::Div(a, b) => {
            ops.divs += 1;
            let (a, b) = (operand(g, a), operand(g, b));
            quote!(#a / #b)
        }
        Node::Neg(a) => {
            ops.negs += 1;
            let a = operand(g, a);
            quote!(-#a)
        }
    })
}

/// `a + b` or `a - b`, with a fused product operand as a multiply-add.
fn sum_expression(
    g: &Graph,
    a: Id,
    b: Id,
    is_add: bool,
    fused: &[bool],
    ops: &mut OpCounts,
) -> TokenStream {
    let factors = |id: Id| match g.node(id) {
        Node::Mul(x, y) => (operand(g, x), operand(g, y)),
        _ => unreachable!("only products are fused"),
    };
    ops.adds += 1;
    if fused[a.index()] {
        ops.muls += 1;
        ops.fused += 1;
        let (x, y) = factors(a);
        let c = operand(g, b);
        if is_add {
            quote!(#x.mul_add(#y, #c))
        } else {
            quote!(#x.mul_sub(#y, #c))
        }
    } else if fused[b.index()] {
        ops.muls += 1;
        ops.fused += 1;
        let (x, y) = factors(b);
        let c = operand(g, a);
        if is_add {
            quote!(#x.mul_add(#y, #c))
        } else {
            quote!(#x.neg_mul_add(#y, #c))
        }
    } else {
        let (a, b) = (operand(g, a), operand(g, b));
        if is_add {
            quote!(#a + #b)
        } else {
            quote!(#a - #b)
        }
    }
}

fn vector(g: &Graph, ids: &[Id]) -> TokenStream {
    let items = ids.iter().map(|&id| operand(g, id));
    quote!([#(#items),*])
}

fn matrix(g: &Graph, rows: &[Vec<Id>]) -> TokenStream {
    let items = rows.iter().map(|r| vector(g, r));
    quote!([#(#items),*])
}

fn joint_kind(kind: JointKind) -> TokenStream {
    match kind {
        JointKind::Revolute => quote!(JointKind::Revolute),
        JointKind::Prismatic => quote!(JointKind::Prismatic),
    }
}

fn option_f64(x: Option<f64>) -> TokenStream {
    match x {
        Some(v) => {
            let v = float(v);
            quote!(Some(#v))
        }
        None => quote!(None),
    }
}

/// Generates one robot from its derivation. `source` is the path to name in
/// docs and `SOURCE` (relative to the workspace root), `yaml` the file's text.
pub fn generate_robot(robot: &Robot, source: &str, yaml: &str) -> GeneratedRobot {
    let start = Instant::now();
    let derivation = derive(robot, &DeriveOptions::default());
    let derive_time = start.elapsed();
    emit_robot(robot, &derivation, source, yaml, derive_time)
}

/// Emits the tokens of one robot from a derivation.
pub fn emit_robot(
    robot: &Robot,
    d: &Derivation,
    source: &str,
    yaml: &str,
    derive_time: Duration,
) -> GeneratedRobot {
    let n = d.dof;
    let nl = index(n);
    let ty = format_ident!("{}", type_name(&robot.name));
    let (items, functions) = kernels::emit_kernels(&d.graph, &d.outputs, n);
    let doc = robot_doc(robot, d, source);
    let constants = robot_constants(robot, source, yaml, &nl);
    let kernel_ops = kernel_ops_constant(&functions);
    let nominal = nominal_link_params(robot);
    let tokens = quote! {
        #[doc = #doc]
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
        pub struct #ty;

        impl RobotModel<#nl> for #ty {
            #constants
            #kernel_ops

            fn nominal_params() -> Params<f64, #nl> {
                Params { links: [#(#nominal),*] }
            }

            #(#items)*
        }
    };
    GeneratedRobot {
        tokens,
        type_name: ty,
        functions,
        derive_time,
        dof: n,
    }
}

/// The doc of the robot's struct: name, DOF, source and structural zeros.
fn robot_doc(robot: &Robot, d: &Derivation, source: &str) -> String {
    let name = &robot.name;
    let n = d.dof;
    format!(
        "The robot `{name}` ({n} DOF) of `{source}`: a unit struct whose \
         [`RobotModel<{n}>`](crate::RobotModel) implementation holds its dynamics, derived by \
         model-gen (docs/method.md §1.14); \
         [`nominal_params`](crate::RobotModel::nominal_params) gives the file's inertial \
         parameters.\n\nStructural zeros (parameters zero in the file, never read): {}.",
        if d.structural_zeros.is_empty() {
            "none".to_string()
        } else {
            d.structural_zeros
                .iter()
                .map(|v| format!("`{v}`"))
                .collect::<Vec<_>>()
                .join(", ")
        }
    )
}

/// The associated constants of `RobotModel`.
fn robot_constants(robot: &Robot, source: &str, yaml: &str, n: &Literal) -> TokenStream {
    let name = &robot.name;
    let gravity = robot.gravity.map(float);
    let link_names = robot.links.iter().map(|l| &l.name);
    let joints = joint_infos(robot);
    let shapes = link_shapes(robot);
    quote! {
        const NAME: &'static str = #name;
        const SOURCE: &'static str = #source;
        const YAML: &'static str = #yaml;
        const GRAVITY: [f64; 3] = [#(#gravity),*];
        const LINK_NAMES: [&'static str; #n] = [#(#link_names),*];
        const JOINTS: [JointInfo; #n] = [#(#joints),*];
        const SHAPES: [LinkShape; #n] = [#(#shapes),*];
    }
}

/// `RobotModel::KERNEL_OPS`: the counts of `functions`, the statistics of the
/// kernels just emitted (one source for the names and the numbers).
fn kernel_ops_constant(functions: &[FunctionStats]) -> TokenStream {
    let entries = functions.iter().map(|f| {
        let name = f.name;
        let OpCounts {
            adds,
            muls,
            divs,
            negs,
            trig,
            fused,
            temporaries: _,
        } = f.ops;
        let [adds, muls, divs, negs, trig, fused] = [adds, muls, divs, negs, trig, fused].map(index);
        quote!((#name, KernelOps { adds: #adds, muls: #muls, divs: #divs, negs: #negs, trig: #trig, fused: #fused }))
    });
    quote!(const KERNEL_OPS: &'static [(&'static str, KernelOps)] = &[#(#entries),*];)
}

/// A `JointInfo` per link.
fn joint_infos(robot: &Robot) -> Vec<TokenStream> {
    robot
        .links
        .iter()
        .map(|l| {
            let kind = joint_kind(l.joint.kind);
            let axis = l.joint.axis.map(float);
            let origin = l.joint.origin.map(float);
            let lim = &l.joint.limits;
            let (lo, up, ve, ef) = (
                option_f64(lim.lower),
                option_f64(lim.upper),
                option_f64(lim.velocity),
                option_f64(lim.effort),
            );
            quote!(JointInfo {
                kind: #kind, axis: [#(#axis),*], origin: [#(#origin),*],
                lower: #lo, upper: #up, velocity: #ve, effort: #ef,
            })
        })
        .collect()
}

/// A `LinkShape` per link.
fn link_shapes(robot: &Robot) -> Vec<TokenStream> {
    robot
        .links
        .iter()
        .map(|l| match &l.shape {
            Some(Shape::Frustum {
                direction,
                length,
                base_radius,
                tip_radius,
            }) => {
                let dir = direction.map(float);
                let (len, rb, rt) = (float(*length), float(*base_radius), float(*tip_radius));
                quote!(LinkShape::Frustum { direction: [#(#dir),*], length: #len, base_radius: #rb, tip_radius: #rt })
            }
            None => quote!(LinkShape::None),
        })
        .collect()
}

/// The `LinkParams` of the robot file, per link.
fn nominal_link_params(robot: &Robot) -> Vec<TokenStream> {
    robot
        .nominal_params()
        .into_iter()
        .map(|p| {
            let mass = float(p.mass);
            let com = p.com.map(float);
            let inertia = p.inertia.map(float);
            let arm = float(p.armature);
            quote!(LinkParams { mass: #mass, com: [#(#com),*], inertia: [#(#inertia),*], armature: #arm })
        })
        .collect()
}

/// One robot to put into the generated file.
#[derive(Clone, Debug)]
pub struct RobotSource<'a> {
    /// The validated robot.
    pub robot: &'a Robot,
    /// Path relative to the workspace root, e.g. `robots/paper_arm.yaml`.
    pub source: &'a str,
    /// Text of the robot file (embedded as `RobotModel::YAML`).
    pub yaml: &'a str,
}

/// The whole generated file for a set of robots (sorted by name): robot items,
/// the registry `ROBOTS` and the dispatcher `visit_robot`.
pub fn generate_file(robots: &[RobotSource<'_>]) -> String {
    let mut sorted: Vec<&RobotSource<'_>> = robots.iter().collect();
    sorted.sort_by(|a, b| a.robot.name.cmp(&b.robot.name));
    let generated: Vec<GeneratedRobot> = sorted
        .iter()
        .map(|r| generate_robot(r.robot, r.source, r.yaml))
        .collect();
    let items = generated.iter().map(|g| &g.tokens);
    let infos = generated.iter().map(|g| {
        let ty = &g.type_name;
        let n = index(g.dof);
        quote!(crate::info::<#ty, #n>(
            &<#ty as RobotModel<#n>>::LINK_NAMES,
            &<#ty as RobotModel<#n>>::JOINTS,
            &crate::Dyn::<#ty, #n>::NEW,
        ))
    });
    let arms = generated.iter().zip(&sorted).map(|(g, r)| {
        let ty = &g.type_name;
        let n = index(g.dof);
        let name = &r.robot.name;
        quote!(#name => Some(visitor.visit::<#ty, #n>()),)
    });
    let imported = GENERATED_CRATE_ITEMS
        .iter()
        .filter(|i| i.imported)
        .map(|i| format_ident!("{}", i.name));
    let file_tokens = quote! {
        #[allow(unused_imports)]
        use crate::{#(#imported),*};

        #(#items)*

        /// Every generated robot, sorted by name.
        pub static ROBOTS: &[crate::RobotInfo] = &[#(#infos),*];

        /// Runs `visitor` with the robot called `name`; `None` when there is none.
        pub fn visit_robot<V: crate::RobotVisitor>(name: &str, visitor: V) -> Option<V::Output> {
            match name {
                #(#arms)*
                _ => None,
            }
        }
    };
    let sources: Vec<&str> = sorted.iter().map(|r| r.source).collect();
    format_file(file_tokens, &sources)
}

/// Pretty-prints tokens with the `@generated` header.
pub fn format_file(tokens: TokenStream, sources: &[&str]) -> String {
    let file: syn::File = match syn::parse2(tokens) {
        Ok(f) => f,
        Err(e) => {
            // emission bug: keep the raw tokens visible rather than panic
            return format!("compile_error!(\"model-gen emitted invalid Rust: {e}\");\n");
        }
    };
    let mut out = if sources.is_empty() {
        String::from("// @generated by model-gen from no robot files. Do not edit.\n\n")
    } else {
        format!(
            "// @generated by model-gen from {}. Do not edit.\n\n",
            sources.join(", ")
        )
    };
    out.push_str(&prettyplease::unparse(&file));
    out
}

/// The generated code of a single robot as a standalone listing.
pub fn generate_single(robot: &Robot, source: &str, yaml: &str) -> String {
    generate_file(&[RobotSource {
        robot,
        source,
        yaml,
    }])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn emission_is_valid_rust_and_deterministic() {
        let robot = crate::derive::tests::test_robot();
        let a = generate_single(&robot, "robots/mixed.yaml", "name: mixed\n");
        let b = generate_single(&robot, "robots/mixed.yaml", "name: mixed\n");
        assert_eq!(a, b);
        assert!(a.starts_with("// @generated by model-gen from robots/mixed.yaml"));
        assert!(!a.contains("compile_error"), "{a}");
        syn::parse_file(&a).unwrap();
        assert!(a.contains("impl RobotModel<4> for Mixed"));
        if let Ok(path) = std::env::var("MODEL_GEN_DUMP") {
            std::fs::write(path, &a).unwrap();
        }
    }

    #[test]
    fn the_header_of_an_empty_robot_directory_says_so() {
        let code = generate_file(&[]);
        assert!(
            code.starts_with("// @generated by model-gen from no robot files. Do not edit."),
            "{code}"
        );
        syn::parse_file(&code).unwrap();
    }

    #[test]
    fn type_names() {
        assert_eq!(type_name("paper_arm"), "PaperArm");
        assert_eq!(type_name("puma560"), "Puma560");
        assert_eq!(type_name("planar_2link"), "Planar2link");
    }
}
