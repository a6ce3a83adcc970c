//! Expression graph: a flat arena of scalar nodes with typed `u32` ids.
//!
//! Children always precede their parents, so the arena order is a topological
//! order: evaluation and emission are a single forward walk. With simplification
//! on (the default), nodes are *hash-consed* on construction — building the same
//! node twice returns the same id, so common subexpressions are shared by
//! construction (CSE falls out) — and the rules that pay are applied eagerly:
//! constant folding, `x + 0`, `x * 1`, `x * 0`, `--x`, negations pulled out of
//! products and sums, constant coefficients merged, and `k·s² + k·c² = k` for
//! `s = sin x`, `c = cos x`. Floats are hashed by their bits (`-0.0` is
//! normalised to `0.0`).
//!
//! With simplification off every call creates a fresh node: the graph is then the
//! literal derivation, which tests interpret as the unoptimised reference.
//!
//! Symbolic differentiation (`Graph::derivative`, `Graph::jacobian`, forward mode,
//! memoised, its results hash-consed like every node) lives in the `differentiate`
//! submodule (docs/method.md §1.17).

use std::collections::HashMap;

mod differentiate;

/// Typed index of a node in a [`Graph`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Id(u32);

impl Id {
    /// The position of the node in [`Graph::nodes`].
    pub fn index(self) -> usize {
        self.0 as usize
    }

    /// The id of the node at `index` of an arena being walked in order.
    pub(crate) fn from_index(index: usize) -> Self {
        Id(u32::try_from(index).expect("arena indices are u32"))
    }
}

/// An input of the generated code.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Var {
    /// Joint coordinate `q_i`.
    Q(u16),
    /// Joint velocity `qd_i`.
    Qd(u16),
    /// Joint acceleration `qdd_i`.
    Qdd(u16),
    /// Generalised force `Qu_i`.
    Tau(u16),
    /// Mass of link `i`.
    Mass(u16),
    /// Component `k` of link `i`'s centre of mass.
    Com(u16, u8),
    /// Component `k` (`xx yy zz xy xz yz`) of link `i`'s central inertia.
    Inertia(u16, u8),
    /// Armature of joint `i`.
    Armature(u16),
}

/// The input as a user addresses it: a state entry (`q[1]`) or a field of the
/// runtime `Params` (`links[0].com[2]`, `links[1].inertia[3] (xy)`); used in the
/// generated docs and `model-gen stats`.
impl std::fmt::Display for Var {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        const INERTIA: [&str; 6] = ["xx", "yy", "zz", "xy", "xz", "yz"];
        match *self {
            Var::Q(i) => write!(f, "q[{i}]"),
            Var::Qd(i) => write!(f, "qd[{i}]"),
            Var::Qdd(i) => write!(f, "qdd[{i}]"),
            Var::Tau(i) => write!(f, "tau[{i}]"),
            Var::Mass(i) => write!(f, "links[{i}].mass"),
            Var::Com(i, k) => write!(f, "links[{i}].com[{k}]"),
            Var::Inertia(i, k) => match INERTIA.get(usize::from(k)) {
                Some(name) => write!(f, "links[{i}].inertia[{k}] ({name})"),
                None => write!(f, "links[{i}].inertia[{k}]"),
            },
            Var::Armature(i) => write!(f, "links[{i}].armature"),
        }
    }
}

/// One node. Binary operations refer to earlier nodes only.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Node {
    /// A constant, stored as its bits.
    Const(u64),
    /// A variable: a joint coordinate or an inertial parameter.
    Var(Var),
    /// `a + b`.
    Add(Id, Id),
    /// `a - b`.
    Sub(Id, Id),
    /// `a * b`.
    Mul(Id, Id),
    /// `a / b`.
    Div(Id, Id),
    /// `-a`.
    Neg(Id),
    /// `sin a`.
    Sin(Id),
    /// `cos a`.
    Cos(Id),
}

impl Node {
    /// The children of the node.
    pub fn children(&self) -> impl Iterator<Item = Id> {
        let (a, b) = match *self {
            Node::Const(_) | Node::Var(_) => (None, None),
            Node::Neg(a) | Node::Sin(a) | Node::Cos(a) => (Some(a), None),
            Node::Add(a, b) | Node::Sub(a, b) | Node::Mul(a, b) | Node::Div(a, b) => {
                (Some(a), Some(b))
            }
        };
        a.into_iter().chain(b)
    }
}

/// The expression arena.
#[derive(Clone, Debug)]
pub struct Graph {
    nodes: Vec<Node>,
    index: HashMap<Node, Id>,
    simplify: bool,
}

impl Default for Graph {
    fn default() -> Self {
        Self::new(true)
    }
}

fn const_bits(x: f64) -> u64 {
    // one zero, one NaN pattern: keeps hashing canonical
    if x == 0.0 {
        0
    } else {
        x.to_bits()
    }
}

impl Graph {
    /// A new graph; `simplify = false` disables hash-consing and every rewrite.
    pub fn new(simplify: bool) -> Self {
        Graph {
            nodes: Vec::new(),
            index: HashMap::new(),
            simplify,
        }
    }

    /// Whether hash-consing and the algebraic rewrites are on.
    pub fn simplifies(&self) -> bool {
        self.simplify
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// `true` for a graph with no node.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The node `id`.
    pub fn node(&self, id: Id) -> Node {
        self.nodes[id.index()]
    }

    /// Every node, in creation order (operands before their users).
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    fn push(&mut self, node: Node) -> Id {
        if self.simplify {
            if let Some(&id) = self.index.get(&node) {
                return id;
            }
        }
        let id = Id(u32::try_from(self.nodes.len()).expect("expression graph exceeds u32 ids"));
        self.nodes.push(node);
        if self.simplify {
            self.index.insert(node, id);
        }
        id
    }

    /// The value of a constant node.
    pub fn as_const(&self, id: Id) -> Option<f64> {
        match self.nodes[id.index()] {
            Node::Const(bits) => Some(f64::from_bits(bits)),
            _ => None,
        }
    }

    fn is_const(&self, id: Id, value: f64) -> bool {
        self.simplify && self.as_const(id) == Some(value)
    }

    /// The constant `x` (`-0.0` is stored as `0.0`).
    pub fn constant(&mut self, x: f64) -> Id {
        self.push(Node::Const(const_bits(x)))
    }

    /// The constant `0`.
    pub fn zero(&mut self) -> Id {
        self.constant(0.0)
    }

    /// The constant `1`.
    pub fn one(&mut self) -> Id {
        self.constant(1.0)
    }

    /// The variable `var`.
    pub fn var(&mut self, var: Var) -> Id {
        self.push(Node::Var(var))
    }

    fn folded(&self, a: Id, b: Id) -> Option<(f64, f64)> {
        if !self.simplify {
            return None;
        }
        Some((self.as_const(a)?, self.as_const(b)?))
    }

    /// Splits `x` into `(coefficient, rest)` with `x = coefficient * rest`
    /// (rest `None` for a constant).
    fn coefficient(&self, x: Id) -> (f64, Option<Id>) {
        match self.nodes[x.index()] {
            Node::Const(bits) => (f64::from_bits(bits), None),
            Node::Neg(a) => {
                let (c, r) = self.coefficient(a);
                (-c, r)
            }
            Node::Mul(a, b) => match self.as_const(a) {
                Some(c) => (c, Some(b)),
                None => (1.0, Some(x)),
            },
            _ => (1.0, Some(x)),
        }
    }

    /// `-a`, folded and simplified (`--x = x`, `-c` for a constant).
    pub fn neg(&mut self, a: Id) -> Id {
        if self.simplify {
            match self.nodes[a.index()] {
                Node::Const(bits) => return self.constant(-f64::from_bits(bits)),
                Node::Neg(inner) => return inner,
                Node::Sub(x, y) => return self.sub(y, x),
                Node::Mul(c, x) if self.as_const(c).is_some() => {
                    let c = self.as_const(c).unwrap_or(1.0);
                    return self.scale(-c, x);
                }
                _ => {}
            }
        }
        self.push(Node::Neg(a))
    }

    /// `c * x` for a constant `c`.
    pub fn scale(&mut self, c: f64, x: Id) -> Id {
        let k = self.constant(c);
        self.mul(k, x)
    }

    /// `a + b`, folded and simplified (`x + 0 = x`, ...).
    pub fn add(&mut self, a: Id, b: Id) -> Id {
        if let Some((x, y)) = self.folded(a, b) {
            return self.constant(x + y);
        }
        if self.simplify {
            if self.is_const(a, 0.0) {
                return b;
            }
            if self.is_const(b, 0.0) {
                return a;
            }
            match (self.nodes[a.index()], self.nodes[b.index()]) {
                (_, Node::Neg(y)) => return self.sub(a, y),
                (Node::Neg(x), _) => return self.sub(b, x),
                // a + (x - a) = x
                (_, Node::Sub(x, y)) if y == a => return x,
                (Node::Sub(x, y), _) if y == b => return x,
                _ => {}
            }
            // merge like terms: c1*x + c2*x = (c1+c2)*x
            let (ca, ra) = self.coefficient(a);
            let (cb, rb) = self.coefficient(b);
            if let (Some(ra), Some(rb)) = (ra, rb) {
                if ra == rb {
                    return self.scale(ca + cb, ra);
                }
                if ca < 0.0 && cb > 0.0 {
                    let pos = self.scale(-ca, ra);
                    return self.sub(b, pos);
                }
                if cb < 0.0 && ca > 0.0 {
                    let pos = self.scale(-cb, rb);
                    return self.sub(a, pos);
                }
                if ca == cb {
                    if let Some(rest) = self.pythagoras(ra, rb) {
                        return self.scale(ca, rest);
                    }
                }
            }
            // canonical order for commutative nodes
            let (a, b) = if a <= b { (a, b) } else { (b, a) };
            return self.push(Node::Add(a, b));
        }
        self.push(Node::Add(a, b))
    }

    /// `a - b`, folded and simplified (`x - 0 = x`, `x - (-y) = x + y`, ...).
    pub fn sub(&mut self, a: Id, b: Id) -> Id {
        if let Some((x, y)) = self.folded(a, b) {
            return self.constant(x - y);
        }
        if self.simplify {
            if self.is_const(b, 0.0) {
                return a;
            }
            if self.is_const(a, 0.0) {
                return self.neg(b);
            }
            if a == b {
                return self.zero();
            }
            if let Node::Neg(y) = self.nodes[b.index()] {
                return self.add(a, y);
            }
            if let Node::Neg(x) = self.nodes[a.index()] {
                let s = self.add(x, b);
                return self.neg(s);
            }
            let (ca, ra) = self.coefficient(a);
            let (cb, rb) = self.coefficient(b);
            if let (Some(ra), Some(rb)) = (ra, rb) {
                if ra == rb {
                    return self.scale(ca - cb, ra);
                }
                if cb < 0.0 {
                    let pos = self.scale(-cb, rb);
                    return self.add(a, pos);
                }
                if ca < 0.0 {
                    // -x - y = -(x + y)
                    let pos = self.scale(-ca, ra);
                    let s = self.add(pos, b);
                    return self.neg(s);
                }
            }
        }
        self.push(Node::Sub(a, b))
    }

    /// `a * b`, folded and simplified (`x * 1 = x`, `x * 0 = 0`, ...).
    pub fn mul(&mut self, a: Id, b: Id) -> Id {
        if let Some((x, y)) = self.folded(a, b) {
            return self.constant(x * y);
        }
        if self.simplify {
            if self.is_const(a, 0.0) || self.is_const(b, 0.0) {
                return self.zero();
            }
            if self.is_const(a, 1.0) {
                return b;
            }
            if self.is_const(b, 1.0) {
                return a;
            }
            if self.is_const(a, -1.0) {
                return self.neg(b);
            }
            if self.is_const(b, -1.0) {
                return self.neg(a);
            }
            let (ca, ra) = self.coefficient(a);
            let (cb, rb) = self.coefficient(b);
            let c = ca * cb;
            let rest = match (ra, rb) {
                (Some(x), Some(y)) => {
                    let (x, y) = if x <= y { (x, y) } else { (y, x) };
                    if ca == 1.0 && cb == 1.0 {
                        return self.push(Node::Mul(x, y));
                    }
                    self.mul(x, y)
                }
                (Some(x), None) | (None, Some(x)) => x,
                (None, None) => return self.constant(c),
            };
            if c == 1.0 {
                return rest;
            }
            if c == -1.0 {
                return self.neg(rest);
            }
            if c < 0.0 {
                let k = self.constant(-c);
                let m = self.push(Node::Mul(k, rest));
                return self.push(Node::Neg(m));
            }
            let k = self.constant(c);
            return self.push(Node::Mul(k, rest));
        }
        self.push(Node::Mul(a, b))
    }

    /// `a / b`, folded; division by a constant becomes a multiplication.
    pub fn div(&mut self, a: Id, b: Id) -> Id {
        if let Some((x, y)) = self.folded(a, b) {
            if y != 0.0 {
                return self.constant(x / y);
            }
        }
        if self.simplify {
            if self.is_const(a, 0.0) {
                return self.zero();
            }
            if self.is_const(b, 1.0) {
                return a;
            }
            if let Some(y) = self.as_const(b) {
                if y != 0.0 {
                    return self.scale(1.0 / y, a);
                }
            }
        }
        self.push(Node::Div(a, b))
    }

    /// `sin a` (folded for a constant).
    pub fn sin(&mut self, a: Id) -> Id {
        if let Some(x) = self.as_const(a).filter(|_| self.simplify) {
            return self.constant(x.sin());
        }
        self.push(Node::Sin(a))
    }

    /// `cos a` (folded for a constant).
    pub fn cos(&mut self, a: Id) -> Id {
        if let Some(x) = self.as_const(a).filter(|_| self.simplify) {
            return self.constant(x.cos());
        }
        self.push(Node::Cos(a))
    }

    /// Multiplicative factors of a product tree (at most a few levels deep).
    fn factors(&self, x: Id, out: &mut Vec<Id>, depth: usize) {
        match self.nodes[x.index()] {
            Node::Mul(a, b) if depth < 6 => {
                self.factors(a, out, depth + 1);
                self.factors(b, out, depth + 1);
            }
            _ => out.push(x),
        }
    }

    /// `sin²x · R + cos²x · R = R`: returns `R` (as a product) when `a` and `b`
    /// have that form.
    fn pythagoras(&mut self, a: Id, b: Id) -> Option<Id> {
        let mut fa = Vec::new();
        let mut fb = Vec::new();
        self.factors(a, &mut fa, 0);
        self.factors(b, &mut fb, 0);
        if fa.len() != fb.len() || fa.len() < 2 {
            return None;
        }
        fa.sort();
        fb.sort();
        // find the argument of a sin in fa appearing twice, and cos twice in fb
        for &f in &fa {
            if let Node::Sin(arg) = self.nodes[f.index()] {
                let cos = *self.index.get(&Node::Cos(arg))?;
                let mut ra = fa.clone();
                let mut rb = fb.clone();
                if !remove_twice(&mut ra, f) || !remove_twice(&mut rb, cos) {
                    continue;
                }
                if ra != rb {
                    continue;
                }
                let mut product = self.one();
                for r in ra {
                    product = self.mul(product, r);
                }
                return Some(product);
            }
        }
        None
    }

    /// Evaluates every node, in arena order, with `value(var)` for inputs.
    pub fn evaluate(&self, mut value: impl FnMut(Var) -> f64) -> Vec<f64> {
        let mut v: Vec<f64> = Vec::with_capacity(self.nodes.len());
        for node in &self.nodes {
            let x = match *node {
                Node::Const(bits) => f64::from_bits(bits),
                Node::Var(var) => value(var),
                Node::Add(a, b) => v[a.index()] + v[b.index()],
                Node::Sub(a, b) => v[a.index()] - v[b.index()],
                Node::Mul(a, b) => v[a.index()] * v[b.index()],
                Node::Div(a, b) => v[a.index()] / v[b.index()],
                Node::Neg(a) => -v[a.index()],
                Node::Sin(a) => v[a.index()].sin(),
                Node::Cos(a) => v[a.index()].cos(),
            };
            v.push(x);
        }
        v
    }

    /// Marks the nodes reachable from `roots` (children before parents).
    pub fn reachable(&self, roots: impl IntoIterator<Item = Id>) -> Vec<bool> {
        let mut seen = vec![false; self.nodes.len()];
        let mut stack: Vec<Id> = roots.into_iter().collect();
        while let Some(id) = stack.pop() {
            if std::mem::replace(&mut seen[id.index()], true) {
                continue;
            }
            stack.extend(self.nodes[id.index()].children());
        }
        seen
    }
}

fn remove_twice(v: &mut Vec<Id>, x: Id) -> bool {
    for _ in 0..2 {
        match v.iter().position(|&y| y == x) {
            Some(i) => {
                v.remove(i);
            }
            None => return false,
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inputs_display_as_params_fields() {
        assert_eq!(Var::Qd(2).to_string(), "qd[2]");
        assert_eq!(Var::Mass(0).to_string(), "links[0].mass");
        assert_eq!(Var::Com(1, 2).to_string(), "links[1].com[2]");
        assert_eq!(Var::Inertia(1, 3).to_string(), "links[1].inertia[3] (xy)");
        assert_eq!(Var::Inertia(0, 5).to_string(), "links[0].inertia[5] (yz)");
        assert_eq!(Var::Armature(4).to_string(), "links[4].armature");
    }

    #[test]
    fn hash_consing_shares_structure() {
        let mut g = Graph::default();
        let x = g.var(Var::Q(0));
        let y = g.var(Var::Q(1));
        let a = g.mul(x, y);
        let b = g.mul(y, x);
        assert_eq!(a, b);
        let n = g.len();
        let _ = g.add(a, b);
        let _ = g.add(b, a);
        // 2*(x*y) created once: constant 2 and the product node
        assert_eq!(g.len(), n + 2);
    }

    #[test]
    fn folds_constants_and_identities() {
        let mut g = Graph::default();
        let x = g.var(Var::Q(0));
        let two = g.constant(2.0);
        let three = g.constant(3.0);
        let six = g.mul(two, three);
        assert_eq!(g.as_const(six), Some(6.0));
        let zero = g.zero();
        let one = g.one();
        assert_eq!(g.add(x, zero), x);
        assert_eq!(g.mul(x, one), x);
        assert_eq!(g.as_const(g.clone().mul(x, zero)), Some(0.0));
        let nx = g.neg(x);
        assert_eq!(g.neg(nx), x);
        let d = g.sub(x, x);
        assert_eq!(g.as_const(d), Some(0.0));
        let minus = g.constant(-1.0);
        let m = g.mul(minus, x);
        assert_eq!(g.add(x, m), g.zero());
    }

    #[test]
    fn pythagorean_identity() {
        let mut g = Graph::default();
        let q = g.var(Var::Q(0));
        let m = g.var(Var::Mass(0));
        let s = g.sin(q);
        let c = g.cos(q);
        let ss = g.mul(s, s);
        let cc = g.mul(c, c);
        let a = g.mul(ss, m);
        let b = g.mul(m, cc);
        assert_eq!(g.add(a, b), m);
        let k = g.constant(0.25);
        let a2 = g.mul(k, a);
        let b2 = g.mul(b, k);
        let sum = g.add(a2, b2);
        let expect = g.mul(k, m);
        assert_eq!(sum, expect);
    }

    #[test]
    fn unsimplified_graph_keeps_every_node() {
        let mut g = Graph::new(false);
        let x = g.var(Var::Q(0));
        let zero = g.zero();
        let y = g.add(x, zero);
        assert_ne!(x, y);
        let z = g.add(x, zero);
        assert_ne!(y, z);
    }
}
