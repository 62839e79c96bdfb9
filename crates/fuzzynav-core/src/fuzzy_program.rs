//! The fuzzy engine compiled to a flat program, so evaluating a point is a few straight loops
//! over arrays instead of a walk of rule trees.
//!
//! Slots hold degrees: slot 0 is the constant 0 (a disabled block's rules), slot 1 the constant
//! 1 (`is any`), then one slot per distinct `(input, term)` membership the rules read, then one
//! per `and` / `or` / `not` node, in an order where every node comes after its operands. A
//! rule's strength is its weight times its root slot. The arithmetic is the rule trees' own,
//! operation for operation (a term's `height × membership`, `1 − μ` for `not`, the block's
//! norm per node), so results are the same bits as evaluating the trees.
//!
//! A batch runs the same program a column at a time over chunks of [`CHUNK`] rows: each
//! membership over the chunk's values of its input, each node over its operands' columns, each
//! rule over its root's column. The inner loops are straight and branch-free, so the compiler
//! vectorises them, and every element sees exactly the scalar path's operations, so a batch
//! equals the loop of single evaluations bit for bit.

use crate::fuzzy::{trapezoid, unit_clamp, Expr, InputVariable, RuleBlock, SNorm, Shape, TNorm};

/// One membership a rule reads: `height × shape(x)` of one input, clamped first if locked.
#[derive(Debug, Clone, PartialEq)]
struct Membership {
    input: usize,
    shape: Shape,
    height: f64,
}

/// A node of an antecedent: `slot[out] = op(slot[a], slot[b])`.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Op {
    And(TNorm, usize, usize),
    Or(SNorm, usize, usize),
    Not(usize),
}

/// A rule's root slot, weight and output terms (a range of [`Program::consequents`]).
#[derive(Debug, Clone, PartialEq)]
struct CompiledRule {
    root: usize,
    weight: f64,
    consequents: std::ops::Range<usize>,
}

/// Rows per chunk of a batch: the chunk's columns (slots, inputs, term degrees) stay in L1.
const CHUNK: usize = 64;

const ZERO: usize = 0;
const ONE: usize = 1;
const FIRST_MEMBERSHIP: usize = 2;

/// An engine's rules as a flat program over degree slots.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Program {
    /// Per input, the clamp of `lock-range` (±∞ when unlocked: clamping to them is the identity).
    locks: Vec<(f64, f64)>,
    memberships: Vec<Membership>,
    ops: Vec<Op>,
    rules: Vec<CompiledRule>,
    consequents: Vec<usize>,
    aggregation: SNorm,
}

impl Program {
    /// Compiles validated rule blocks (indices in range) over `inputs`.
    pub(crate) fn compile(inputs: &[InputVariable], blocks: &[RuleBlock], aggregation: SNorm) -> Program {
        let locks = inputs
            .iter()
            .map(|v| if v.lock_range { (v.min, v.max) } else { (f64::NEG_INFINITY, f64::INFINITY) })
            .collect();
        let mut memberships: Vec<(usize, usize)> = Vec::new();
        let mut collect = |e: &Expr| collect_memberships(e, &mut memberships);
        blocks.iter().filter(|b| b.enabled).flat_map(|b| &b.rules).for_each(|r| collect(&r.antecedent));
        let base = FIRST_MEMBERSHIP + memberships.len();
        let mut builder = Builder { memberships: &memberships, base, ops: Vec::new() };
        let mut rules = Vec::new();
        let mut consequents = Vec::new();
        for block in blocks {
            for rule in &block.rules {
                let root = if block.enabled { builder.node(&rule.antecedent, block) } else { ZERO };
                let start = consequents.len();
                consequents.extend_from_slice(&rule.consequents);
                rules.push(CompiledRule { root, weight: rule.weight, consequents: start..consequents.len() });
            }
        }
        let ops = builder.ops;
        let memberships = memberships
            .iter()
            .map(|&(input, term)| {
                let t = &inputs[input].terms[term];
                Membership { input, shape: t.shape.clone(), height: t.height }
            })
            .collect();
        Program { locks, memberships, ops, rules, consequents, aggregation }
    }

    /// Number of slots a scratch buffer needs.
    pub(crate) fn n_slots(&self) -> usize {
        FIRST_MEMBERSHIP + self.memberships.len() + self.ops.len()
    }

    /// Evaluates one point (checked: right length, no NaN) into `term_degrees` and
    /// `rule_strengths` (right lengths), with `slots` of [`Program::n_slots`] as scratch.
    #[inline]
    pub(crate) fn run(&self, x: &[f64], slots: &mut [f64], term_degrees: &mut [f64], rule_strengths: &mut [f64]) {
        slots[ZERO] = 0.0;
        slots[ONE] = 1.0;
        let base = FIRST_MEMBERSHIP + self.memberships.len();
        for (slot, m) in slots[FIRST_MEMBERSHIP..base].iter_mut().zip(&self.memberships) {
            let (lo, hi) = self.locks[m.input];
            *slot = m.height * m.shape.membership(x[m.input].clamp(lo, hi));
        }
        for (i, op) in self.ops.iter().enumerate() {
            let value = match *op {
                Op::And(t, a, b) => t.apply(slots[a], slots[b]),
                Op::Or(s, a, b) => s.apply(slots[a], slots[b]),
                Op::Not(a) => 1.0 - slots[a],
            };
            slots[base + i] = value;
        }
        term_degrees.fill(0.0);
        for (rule, strength) in self.rules.iter().zip(rule_strengths.iter_mut()) {
            let s = rule.weight * slots[rule.root];
            *strength = s;
            for &t in &self.consequents[rule.consequents.clone()] {
                term_degrees[t] = self.aggregation.apply(term_degrees[t], s);
            }
        }
    }
}

impl Program {
    /// Evaluates `decisions.len()` rows of `x` (row-major, one value per input) into row-major
    /// `term_degrees` and `rule_strengths` (right lengths) and `decisions`. A NaN stops it:
    /// `Err` holds the flat index in `x` of the first NaN, and the outputs are partly written.
    pub(crate) fn run_batch(
        &self,
        x: &[f64],
        term_degrees: &mut [f64],
        rule_strengths: &mut [f64],
        decisions: &mut [usize],
    ) -> Result<(), usize> {
        let (n_in, n_r) = (self.locks.len(), self.rules.len());
        let n_t = if decisions.is_empty() { 0 } else { term_degrees.len() / decisions.len() };
        let base = FIRST_MEMBERSHIP + self.memberships.len();
        let mut slots = vec![0.0; self.n_slots() * CHUNK];
        let mut inputs = vec![0.0; n_in * CHUNK];
        let mut degrees = vec![0.0; n_t * CHUNK];
        let (mut best, mut best_term) = ([0.0; CHUNK], [0usize; CHUNK]);
        slots[ONE * CHUNK..(ONE + 1) * CHUNK].fill(1.0);
        for (chunk, rows) in decisions.chunks_mut(CHUNK).enumerate() {
            let (first, n) = (chunk * CHUNK, rows.len());
            // The chunk's inputs as columns, clamped as the scalar path clamps them.
            let values = &x[first * n_in..(first + n) * n_in];
            if values.iter().fold(false, |nan, v| nan | v.is_nan()) {
                return Err(first * n_in + values.iter().position(|v| v.is_nan()).unwrap_or_default());
            }
            for (j, column) in inputs.chunks_exact_mut(CHUNK).enumerate() {
                let (lo, hi) = self.locks[j];
                for (i, v) in column[..n].iter_mut().enumerate() {
                    *v = values[i * n_in + j].clamp(lo, hi);
                }
            }
            for (k, m) in self.memberships.iter().enumerate() {
                let xs = &inputs[m.input * CHUNK..m.input * CHUNK + n];
                let out = &mut slots[(FIRST_MEMBERSHIP + k) * CHUNK..][..n];
                memberships(&m.shape, m.height, xs, out);
            }
            for (i, op) in self.ops.iter().enumerate() {
                let (done, rest) = slots.split_at_mut((base + i) * CHUNK);
                let out = &mut rest[..n];
                let column = |s: usize| &done[s * CHUNK..s * CHUNK + n];
                match *op {
                    Op::And(t, a, b) => zip_into(out, column(a), column(b), |p, q| t.apply(p, q)),
                    Op::Or(s, a, b) => zip_into(out, column(a), column(b), |p, q| s.apply(p, q)),
                    Op::Not(a) => out.iter_mut().zip(column(a)).for_each(|(o, &p)| *o = 1.0 - p),
                }
            }
            degrees.fill(0.0);
            for (r, rule) in self.rules.iter().enumerate() {
                let root = &slots[rule.root * CHUNK..rule.root * CHUNK + n];
                for (i, &d) in root.iter().enumerate() {
                    rule_strengths[(first + i) * n_r + r] = rule.weight * d;
                }
                for &t in &self.consequents[rule.consequents.clone()] {
                    let column = &mut degrees[t * CHUNK..t * CHUNK + n];
                    for (acc, &d) in column.iter_mut().zip(root) {
                        *acc = self.aggregation.apply(*acc, rule.weight * d);
                    }
                }
            }
            // The decision as `decide` makes it (the earliest of the largest), branch-free.
            if n_t > 0 {
                best[..n].copy_from_slice(&degrees[..n]);
                best_term[..n].fill(0);
            }
            for t in 1..n_t {
                let column = &degrees[t * CHUNK..t * CHUNK + n];
                for ((b, bt), &d) in best[..n].iter_mut().zip(&mut best_term[..n]).zip(column) {
                    let higher = d > *b;
                    *b = if higher { d } else { *b };
                    *bt = if higher { t } else { *bt };
                }
            }
            for (i, decision) in rows.iter_mut().enumerate() {
                let out = &mut term_degrees[(first + i) * n_t..(first + i + 1) * n_t];
                for (t, o) in out.iter_mut().enumerate() {
                    *o = degrees[t * CHUNK + i];
                }
                *decision = best_term[i];
            }
        }
        Ok(())
    }
}

/// `out[i] = f(a[i], b[i])`.
#[inline]
fn zip_into(out: &mut [f64], a: &[f64], b: &[f64], f: impl Fn(f64, f64) -> f64) {
    for ((o, &p), &q) in out.iter_mut().zip(a).zip(b) {
        *o = f(p, q);
    }
}

/// `out[i] = height × shape(xs[i])`, the shape matched once for the whole column so the loop
/// is branch-free. The same operations as [`Shape::membership`] per element.
fn memberships(shape: &Shape, height: f64, xs: &[f64], out: &mut [f64]) {
    let each = |out: &mut [f64], f: &dyn Fn(f64) -> f64| {
        for (o, &x) in out.iter_mut().zip(xs) {
            *o = height * f(x);
        }
    };
    match *shape {
        Shape::Triangle { a, b, c } => {
            for (o, &x) in out.iter_mut().zip(xs) {
                *o = height * trapezoid(x, a, b, b, c);
            }
        }
        Shape::Trapezoid { a, b, c, d } => {
            for (o, &x) in out.iter_mut().zip(xs) {
                *o = height * trapezoid(x, a, b, c, d);
            }
        }
        Shape::Ramp { start, end } if start < end => {
            for (o, &x) in out.iter_mut().zip(xs) {
                *o = height * unit_clamp((x - start) / (end - start));
            }
        }
        Shape::Ramp { start, end } if start > end => {
            for (o, &x) in out.iter_mut().zip(xs) {
                *o = height * unit_clamp((start - x) / (start - end));
            }
        }
        Shape::Ramp { .. } | Shape::Gaussian { .. } | Shape::Constant { .. } => each(out, &|x| shape.membership(x)),
    }
}

/// The distinct `(input, term)` pairs an antecedent reads, in first-use order.
fn collect_memberships(e: &Expr, out: &mut Vec<(usize, usize)>) {
    match e {
        Expr::Is { var, term, .. } => {
            if !out.contains(&(*var, *term)) {
                out.push((*var, *term));
            }
        }
        Expr::Any { .. } => {}
        Expr::And(l, r) | Expr::Or(l, r) => {
            collect_memberships(l, out);
            collect_memberships(r, out);
        }
    }
}

/// Emits the nodes of antecedents, operands first.
struct Builder<'a> {
    memberships: &'a [(usize, usize)],
    base: usize,
    ops: Vec<Op>,
}

impl Builder<'_> {
    /// The slot holding `e`'s degree, emitting the nodes it needs.
    fn node(&mut self, e: &Expr, block: &RuleBlock) -> usize {
        let op = match e {
            Expr::Is { var, term, negated } => {
                let k = self.memberships.iter().position(|&m| m == (*var, *term));
                let slot = FIRST_MEMBERSHIP + k.unwrap_or_default();
                if !*negated {
                    return slot;
                }
                Op::Not(slot)
            }
            Expr::Any { .. } => return ONE,
            Expr::And(l, r) => {
                let (a, b) = (self.node(l, block), self.node(r, block));
                Op::And(block.conjunction, a, b)
            }
            Expr::Or(l, r) => {
                let (a, b) = (self.node(l, block), self.node(r, block));
                Op::Or(block.disjunction, a, b)
            }
        };
        self.ops.push(op);
        self.base + self.ops.len() - 1
    }
}
