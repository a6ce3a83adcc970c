//! Symbolic differentiation on the expression graph (docs/method.md §1.7 for the
//! Christoffel symbols, §1.17 for the derivatives of the dynamics).
//!
//! Forward mode: the derivative of every node reachable from the roots with respect
//! to one variable node `x` is built once, children before parents, with the rules
//!
//! ```text
//! d(a ± b) = da ± db,   d(a b) = da b + a db,   d(a / b) = (da − (a/b) db) / b,
//! d(−a) = −da,          d sin a = cos a da,     d cos a = −sin a da
//! ```
//!
//! Each derivative is memoised per node (a node shared by many roots is
//! differentiated once), and it is built with the graph's own constructors, so it is
//! hash-consed and simplified like any other node: a subgraph that does not depend on
//! `x` differentiates to the constant 0 without a single new node, `d sin q_i/dq_i`
//! is the `cos q_i` the kernels already compute, and common subexpressions among
//! derivatives (and between derivatives and the original graph) are shared by
//! construction.
//!
//! *Held* nodes are treated as independent of `x` (their derivative is 0 whatever
//! they are built from): a partial derivative with some intermediate quantities held
//! fixed, e.g. `∂Qu/∂q` at a fixed `qdd` given by an expression in `q`.

use std::collections::HashMap;

use super::{Graph, Id, Node};

impl Graph {
    /// Derivative of `f` with respect to the variable node `x`.
    pub fn derivative(&mut self, f: Id, x: Id) -> Id {
        let mut memo: HashMap<Id, Id> = HashMap::new();
        self.derivative_memo(f, x, &mut memo)
    }

    /// Derivatives of many expressions with respect to `x`, sharing work.
    pub fn derivatives(&mut self, fs: &[Id], x: Id) -> Vec<Id> {
        self.derivatives_holding(fs, x, &[])
    }

    /// Derivatives of `fs` with respect to `x`, the nodes `held` treated as
    /// independent of `x`.
    pub fn derivatives_holding(&mut self, fs: &[Id], x: Id, held: &[Id]) -> Vec<Id> {
        let zero = self.zero();
        let mut memo: HashMap<Id, Id> = held.iter().map(|&h| (h, zero)).collect();
        fs.iter()
            .map(|&f| self.derivative_memo(f, x, &mut memo))
            .collect()
    }

    /// The Jacobian `d[i][j] = ∂fs_i/∂xs_j` (each `xs_j` a variable node), the
    /// nodes `held` treated as constants.
    pub fn jacobian(&mut self, fs: &[Id], xs: &[Id], held: &[Id]) -> Vec<Vec<Id>> {
        let columns: Vec<Vec<Id>> = xs
            .iter()
            .map(|&x| self.derivatives_holding(fs, x, held))
            .collect();
        (0..fs.len())
            .map(|i| columns.iter().map(|column| column[i]).collect())
            .collect()
    }

    fn derivative_memo(&mut self, f: Id, x: Id, memo: &mut HashMap<Id, Id>) -> Id {
        // iterative post-order to avoid deep recursion on long chains
        let mut stack = vec![(f, false)];
        while let Some((node, expanded)) = stack.pop() {
            if memo.contains_key(&node) {
                continue;
            }
            if !expanded {
                stack.push((node, true));
                for child in self.nodes[node.index()].children() {
                    if !memo.contains_key(&child) {
                        stack.push((child, false));
                    }
                }
                continue;
            }
            let result = self.derivative_of_node(node, x, memo);
            memo.insert(node, result);
        }
        memo[&f]
    }

    /// The derivative of `node`, its children's derivatives in `memo`.
    fn derivative_of_node(&mut self, node: Id, x: Id, memo: &HashMap<Id, Id>) -> Id {
        let d = |id: Id| memo[&id];
        match self.nodes[node.index()] {
            Node::Const(_) => self.zero(),
            Node::Var(_) => {
                if node == x {
                    self.one()
                } else {
                    self.zero()
                }
            }
            Node::Add(a, b) => self.add(d(a), d(b)),
            Node::Sub(a, b) => self.sub(d(a), d(b)),
            Node::Neg(a) => self.neg(d(a)),
            Node::Mul(a, b) => {
                let l = self.mul(d(a), b);
                let r = self.mul(a, d(b));
                self.add(l, r)
            }
            Node::Div(a, b) => {
                // (a/b)' = (a' - (a/b) b') / b
                let (da, db) = (d(a), d(b));
                let q = self.div(a, b);
                let t = self.mul(q, db);
                let num = self.sub(da, t);
                self.div(num, b)
            }
            Node::Sin(a) => {
                let da = d(a);
                let c = self.cos(a);
                self.mul(c, da)
            }
            Node::Cos(a) => {
                let da = d(a);
                let s = self.sin(a);
                let p = self.mul(s, da);
                self.neg(p)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::Var;
    use super::*;

    fn eval_at(g: &Graph, id: Id, value: impl Fn(Var) -> f64) -> f64 {
        g.evaluate(value)[id.index()]
    }

    /// `f(q0, q1) = (sin q0 q1 + cos q0)^2 / (cos q0 + 3)^2`, every rule used.
    fn quotient(g: &mut Graph) -> (Id, Id, Id) {
        let q = g.var(Var::Q(0));
        let p = g.var(Var::Q(1));
        let s = g.sin(q);
        let c = g.cos(q);
        let sp = g.mul(s, p);
        let num = g.add(sp, c);
        let three = g.constant(3.0);
        let den = g.add(c, three);
        let f = g.div(num, den);
        let minus_f = g.neg(f);
        let f2 = g.mul(minus_f, minus_f);
        let shifted = g.sub(f2, p);
        (shifted, q, p)
    }

    #[test]
    fn derivative_matches_central_differences() {
        for simplify in [true, false] {
            let mut g = Graph::new(simplify);
            let (f, q, p) = quotient(&mut g);
            let dq = g.derivative(f, q);
            let dp = g.derivative(f, p);
            let at = |q0: f64, q1: f64| {
                move |v: Var| match v {
                    Var::Q(0) => q0,
                    Var::Q(1) => q1,
                    _ => 0.0,
                }
            };
            let h = 1e-6;
            // central differences: truncation ~h² f''' ≈ 1e-12, rounding ~1e-16/h
            let fd_q =
                (eval_at(&g, f, at(0.3 + h, 0.7)) - eval_at(&g, f, at(0.3 - h, 0.7))) / (2.0 * h);
            let fd_p =
                (eval_at(&g, f, at(0.3, 0.7 + h)) - eval_at(&g, f, at(0.3, 0.7 - h))) / (2.0 * h);
            let exact_q = eval_at(&g, dq, at(0.3, 0.7));
            let exact_p = eval_at(&g, dp, at(0.3, 0.7));
            assert!((fd_q - exact_q).abs() < 1e-8, "{fd_q} vs {exact_q}");
            assert!((fd_p - exact_p).abs() < 1e-8, "{fd_p} vs {exact_p}");
        }
    }

    #[test]
    fn derivatives_are_hash_consed_and_reuse_the_graph() {
        let mut g = Graph::default();
        let q = g.var(Var::Q(0));
        let m = g.var(Var::Mass(0));
        let s = g.sin(q);
        let c = g.cos(q);
        let ms = g.mul(m, s);
        // d(m sin q)/dq = m cos q: the product of the two existing nodes
        let d = g.derivative(ms, q);
        assert_eq!(d, g.mul(m, c));
        // differentiating again builds nothing new
        let len = g.len();
        assert_eq!(g.derivative(ms, q), d);
        assert_eq!(g.len(), len);
        // nothing that does not depend on the variable is built
        let p = g.var(Var::Q(1));
        let len = g.len();
        assert_eq!(g.derivative(ms, p), g.zero());
        assert_eq!(g.len(), len);
    }

    #[test]
    fn held_nodes_differentiate_to_zero() {
        // f = y q with y = sin q held: ∂f/∂q = y, not y + q cos q
        let mut g = Graph::default();
        let q = g.var(Var::Q(0));
        let y = g.sin(q);
        let f = g.mul(y, q);
        assert_eq!(g.derivatives_holding(&[f], q, &[y]), [y]);
        let total = g.derivative(f, q);
        let c = g.cos(q);
        let qc = g.mul(q, c);
        assert_eq!(total, g.add(y, qc));
    }

    #[test]
    fn jacobian_is_rows_of_outputs_and_columns_of_variables() {
        // f = (q0 q1, q0 + 2 q1): J = [[q1, q0], [1, 2]]
        let mut g = Graph::default();
        let q0 = g.var(Var::Q(0));
        let q1 = g.var(Var::Q(1));
        let f0 = g.mul(q0, q1);
        let two_q1 = g.scale(2.0, q1);
        let f1 = g.add(q0, two_q1);
        let j = g.jacobian(&[f0, f1], &[q0, q1], &[]);
        let (one, two) = (g.one(), g.constant(2.0));
        assert_eq!(j, vec![vec![q1, q0], vec![one, two]]);
    }
}
