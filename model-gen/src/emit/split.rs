//! Giant kernels in parts (docs/method.md §1.14).
//!
//! A kernel is one straight-line block of `let`s. Compile time and memory grow faster
//! than linearly with the size of one function (register allocation, instruction
//! combining and scheduling work on the whole block), and a 20-joint chain's
//! Christoffel kernel has about 36,000 `let`s. So a kernel of more than
//! [`MAX_PART_LETS`] `let`s is emitted as consecutive parts of at most that many, each
//! a nested `#[inline(never)]` function:
//!
//! ```text
//! fn christoffel<S: Scalar>(p: &Params<S, 20>, q: &[S; 20]) -> ... {
//!     #[inline(never)]
//!     fn part0<S: Scalar>(p: &Params<S, 20>, q: &[S; 20], live: [S; 40]) -> [S; 310] {
//!         let [s0, ..., c19] = live;   // the values it uses from before it
//!         let x41 = ...;               // its share of the kernel's lets, unchanged
//!         [x57, ...]                   // the values used after it
//!     }
//!     ...
//!     let ([s0, ...], [c0, ...]) = S::sin_cos_array([q[0], ...]);
//!     let [x57, ...] = part0(p, q, [s0, ..., c19]);
//!     ...
//!     [[...]]
//! }
//! ```
//!
//! Every statement is emitted exactly as in the unsplit kernel and in the same order,
//! so the arithmetic, and with it every result, is the same to the bit; only values
//! live across a cut are passed in arrays. Kernels at most [`MAX_PART_LETS`] long
//! (those of every shipped robot) are emitted as one block.

use std::collections::BTreeSet;

use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

use super::{index, operand, Body};
use crate::expr::{Graph, Id, Node, Var};

/// The most `let`s in one function: kernels above it are split into parts.
pub(crate) const MAX_PART_LETS: usize = 4096;

/// Whether a node is a value passed between parts: a `let`-bound node or a joint
/// angle's sin/cos (constants and inputs are written inline wherever used).
fn is_passed(g: &Graph, id: Id) -> bool {
    !matches!(g.node(id), Node::Const(_) | Node::Var(_))
}

/// The passed values the `let` of `id` reads: its operands, through a fused product
/// to the product's factors.
fn reads(g: &Graph, id: Id, fused: &[bool], out: &mut BTreeSet<Id>) {
    for child in g.node(id).children() {
        if fused[child.index()] {
            reads(g, child, fused, out);
        } else if is_passed(g, child) {
            out.insert(child);
        }
    }
}

/// A nested part function and the statement that calls it.
struct Part {
    function: TokenStream,
    call: TokenStream,
}

/// The statements of a kernel's body: its `let`s as they are, or, above
/// [`MAX_PART_LETS`], the part functions and their calls (see the module docs).
/// `parameters` and `arguments` are the kernel's own (`p: &Params<S, N>`, ... and
/// `p`, ...); `roots` are the values the kernel returns.
pub(super) fn statements(
    g: &Graph,
    b: &Body,
    roots: &[Id],
    parameters: &[TokenStream],
    arguments: &[TokenStream],
) -> Vec<TokenStream> {
    statements_in_parts_of(MAX_PART_LETS, g, b, roots, parameters, arguments)
}

fn statements_in_parts_of(
    max_lets: usize,
    g: &Graph,
    b: &Body,
    roots: &[Id],
    parameters: &[TokenStream],
    arguments: &[TokenStream],
) -> Vec<TokenStream> {
    let trig = b.trig.iter().cloned();
    if b.lets.len() <= max_lets {
        return trig.chain(b.lets.iter().map(|(_, s)| s.clone())).collect();
    }
    let count = b.lets.len().div_ceil(max_lets);
    let size = b.lets.len().div_ceil(count);
    let chunks: Vec<&[(Id, TokenStream)]> = b.lets.chunks(size).collect();
    // what each part reads from before it, then what is still needed after it
    let live_in: Vec<BTreeSet<Id>> = chunks
        .iter()
        .map(|chunk| {
            let mut read = BTreeSet::new();
            for (id, _) in *chunk {
                reads(g, *id, &b.fused, &mut read);
            }
            let first = chunk[0].0;
            read.retain(|v| v.index() < first.index() || !is_let(g, *v));
            read
        })
        .collect();
    let mut needed: BTreeSet<Id> = roots.iter().copied().filter(|&r| is_passed(g, r)).collect();
    let mut parts: Vec<Part> = Vec::with_capacity(count);
    for (k, chunk) in chunks.iter().enumerate().rev() {
        let first = chunk[0].0.index();
        let last = chunk[chunk.len() - 1].0.index();
        let live_out: Vec<Id> = needed
            .iter()
            .copied()
            .filter(|v| (first..=last).contains(&v.index()) && is_let(g, *v))
            .collect();
        parts.push(part(
            g,
            k,
            chunk,
            &live_in[k],
            &live_out,
            parameters,
            arguments,
        ));
        needed.retain(|v| !(first..=last).contains(&v.index()) || !is_let(g, *v));
        needed.extend(live_in[k].iter().copied());
    }
    parts.reverse();
    let functions = parts.iter().map(|p| p.function.clone());
    let calls = parts.iter().map(|p| p.call.clone());
    functions.chain(trig).chain(calls).collect()
}

/// Whether `id` is bound by a `let` of the kernel (not a sin/cos of a joint angle,
/// which the trig statement binds before every part).
fn is_let(g: &Graph, id: Id) -> bool {
    match g.node(id) {
        Node::Const(_) | Node::Var(_) => false,
        Node::Sin(a) | Node::Cos(a) => !matches!(g.node(a), Node::Var(Var::Q(_))),
        _ => true,
    }
}

fn part(
    g: &Graph,
    k: usize,
    chunk: &[(Id, TokenStream)],
    live_in: &BTreeSet<Id>,
    live_out: &[Id],
    parameters: &[TokenStream],
    arguments: &[TokenStream],
) -> Part {
    let name = format_ident!("part{}", k);
    let ins: Vec<TokenStream> = live_in.iter().map(|&v| operand(g, v)).collect();
    let outs: Vec<TokenStream> = live_out.iter().map(|&v| operand(g, v)).collect();
    let (n_in, n_out): (Literal, Literal) = (index(ins.len()), index(outs.len()));
    let lets = chunk.iter().map(|(_, s)| s);
    let function = quote! {
        #[inline(never)]
        #[allow(unused_variables)]
        fn #name<S: Scalar>(#(#parameters,)* live: [S; #n_in]) -> [S; #n_out] {
            let [#(#ins),*] = live;
            #(#lets)*
            [#(#outs),*]
        }
    };
    let call = quote!(let [#(#outs),*] = #name(#(#arguments,)* [#(#ins),*]););
    Part { function, call }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::derive::{derive, DeriveOptions};
    use crate::emit::{body, Trig};
    use std::collections::BTreeMap;

    /// The identifiers `x…`, `s…`, `c…` in `code`, in order.
    fn identifiers(code: &str) -> Vec<String> {
        code.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .filter(|w| {
                let mut chars = w.chars();
                matches!(chars.next(), Some('x' | 's' | 'c'))
                    && !chars.as_str().is_empty()
                    && chars.all(|c| c.is_ascii_digit())
            })
            .map(str::to_string)
            .collect()
    }

    /// Checks, for the PUMA 560's Christoffel kernel cut into parts of 40 `let`s, that
    /// every `let` of the kernel is emitted once and unchanged, and that every value a
    /// part reads is bound before it: by the part itself, by its `live` input, or, for
    /// the calls, by the trig statement or an earlier call.
    #[test]
    fn parts_hold_every_let_once_and_read_only_values_bound_before() {
        let robot = robot::load::load_robot_file(
            &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/puma560.yaml"),
        )
        .unwrap();
        let d = derive(&robot, &DeriveOptions::default());
        let roots: Vec<Id> = d
            .outputs
            .christoffel
            .iter()
            .flatten()
            .flatten()
            .copied()
            .collect();
        let b = body(&d.graph, &roots, Trig::Compute);
        assert!(b.lets.len() > 200, "{} lets", b.lets.len());
        let parameters = [quote!(p: &Params<S, 6>), quote!(q: &[S; 6])];
        let arguments = [quote!(p), quote!(q)];
        let whole =
            statements_in_parts_of(usize::MAX, &d.graph, &b, &roots, &parameters, &arguments);
        let split = statements_in_parts_of(40, &d.graph, &b, &roots, &parameters, &arguments);
        let parts: Vec<String> = split
            .iter()
            .map(|s| s.to_string())
            .filter(|s| s.contains("fn part"))
            .collect();
        assert_eq!(parts.len(), b.lets.len().div_ceil(40));
        // every let once, as it was
        let lets = |code: &[String]| {
            let mut all: Vec<String> = code
                .iter()
                .flat_map(|c| {
                    c.split(';')
                        .map(str::trim)
                        .filter(|s| s.starts_with("let x"))
                        .map(str::to_string)
                        .collect::<Vec<_>>()
                })
                .collect();
            all.sort();
            all
        };
        let whole_text: Vec<String> = whole.iter().map(|s| s.to_string()).collect();
        assert_eq!(lets(&parts), lets(&whole_text));
        // inside a part, nothing is read before it is bound
        for part in &parts {
            let body = part.split_once("-> [S ;").unwrap().1;
            let (live, rest) = body.split_once("= live ;").unwrap();
            let mut bound: BTreeMap<String, ()> =
                identifiers(live).into_iter().map(|i| (i, ())).collect();
            for statement in rest.split(';') {
                let ids = identifiers(statement);
                let (defined, read) = match statement.trim().strip_prefix("let ") {
                    Some(_) if !statement.contains("= part") => (
                        ids.first().cloned(),
                        ids.iter().skip(1).cloned().collect::<Vec<_>>(),
                    ),
                    _ => (None, ids),
                };
                for id in read {
                    assert!(
                        bound.contains_key(&id),
                        "{id} read before it is bound in {part}"
                    );
                }
                if let Some(id) = defined {
                    bound.insert(id, ());
                }
            }
        }
        // the calls: each reads only what the trig statement and earlier calls bound
        let mut bound: BTreeMap<String, ()> = BTreeMap::new();
        for statement in split
            .iter()
            .map(|s| s.to_string())
            .filter(|s| !s.contains("fn part"))
        {
            let (outs, call) = statement.split_once('=').unwrap();
            if let Some((_, ins)) = call.split_once("( p , q ,") {
                for id in identifiers(ins) {
                    assert!(
                        bound.contains_key(&id),
                        "{id} passed before it is bound: {statement}"
                    );
                }
            }
            for id in identifiers(outs) {
                bound.insert(id, ());
            }
        }
        for root in &roots {
            let name = operand(&d.graph, *root).to_string();
            if identifiers(&name).len() == 1 {
                assert!(bound.contains_key(&name), "returned {name} is not bound");
            }
        }
    }
}
