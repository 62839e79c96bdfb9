//! The fuzzy inference engine of the behavior arbitration (SPEC §8).
//!
//! Input and output variables with ranges and analytic membership functions, rule blocks of
//! `and` / `or` / `not` / `any` antecedents with weights, Mamdani min implication and max
//! aggregation per output term. One call gives every output term's activation degree, every
//! rule's firing strength and the paper's decision: the highest-activated output term, ties
//! to the earliest term in the output variable's order. Nothing firing is a normal result (all
//! degrees 0, decision 0), never an error.
//!
//! Engines are plain data, usually read from the fuzzylite language with [`crate::fll`].
//!
//! The engine has exactly one output variable (multiple inputs, single output). Per-term
//! degrees do not depend on the implication operator (it only shapes a term for
//! defuzzification), so the implication only matters to [`Engine::defuzzify`], which makes
//! a crisp value of the degrees by centroid, mean of maximum or weighted average.
//!
//! # Examples
//! ```
//! use fuzzynav_core::fuzzy::{Engine, InputVariable, OutputVariable, Rule, RuleBlock, Expr, Shape, Term};
//! let pa = InputVariable::new("PA", 0.0, 1.0, vec![Term::new("L", Shape::Ramp { start: 1.0, end: 0.0 })]);
//! let bh = OutputVariable::new("BH", 0.0, 1.0, vec![
//!     Term::new("PT", Shape::Constant { value: 0.2 }),
//!     Term::new("OA", Shape::Constant { value: 0.4 }),
//! ]);
//! let rules = vec![
//!     Rule::new(Expr::Any { var: 0 }, vec![0], 0.5),
//!     Rule::new(Expr::Is { var: 0, term: 0, negated: false }, vec![1], 1.0),
//! ];
//! let engine = Engine::new("demo", vec![pa], bh, vec![RuleBlock::new("rules", rules)]).unwrap();
//! let e = engine.evaluate(&[0.2]).unwrap();
//! assert_eq!(e.term_degrees, vec![0.5, 0.8]);
//! assert_eq!(e.decision, 1);
//! ```

use crate::error::{show, Error, Result};
use crate::fuzzy_program::Program;

/// A membership function, evaluated analytically.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// 0 outside `[a, c]`, rising to 1 at `b`, falling back to 0 at `c`; `a == b` or `b == c` is
    /// a vertical shoulder whose plateau includes the edge.
    Triangle {
        /// Left foot.
        a: f64,
        /// Peak.
        b: f64,
        /// Right foot.
        c: f64,
    },
    /// 0 outside `[a, d]`, rising on `[a, b)`, 1 on `[b, c]`, falling on `(c, d]`; `a == b` or
    /// `c == d` is a vertical shoulder whose plateau includes the edge.
    Trapezoid {
        /// Left foot.
        a: f64,
        /// Left end of the plateau.
        b: f64,
        /// Right end of the plateau.
        c: f64,
        /// Right foot.
        d: f64,
    },
    /// 0 at and beyond `start`, 1 at and beyond `end`, linear between (either direction);
    /// `start == end` is 0 everywhere.
    Ramp {
        /// Where the membership is 0.
        start: f64,
        /// Where the membership is 1.
        end: f64,
    },
    /// `exp(-(x - mean)² / (2 sigma²))`.
    Gaussian {
        /// Centre.
        mean: f64,
        /// Standard deviation, > 0.
        sigma: f64,
    },
    /// The same membership `value` for every input: as an output term, a singleton at `value`.
    Constant {
        /// The constant (an output singleton's position).
        value: f64,
    },
}

impl Shape {
    /// The membership of `x` (NaN in, NaN out; callers refuse NaN first).
    #[inline]
    pub fn membership(&self, x: f64) -> f64 {
        match *self {
            Shape::Triangle { a, b, c } => trapezoid(x, a, b, b, c),
            Shape::Trapezoid { a, b, c, d } => trapezoid(x, a, b, c, d),
            Shape::Ramp { start, end } => {
                if start == end {
                    0.0
                } else if start < end {
                    unit_clamp((x - start) / (end - start))
                } else {
                    unit_clamp((start - x) / (start - end))
                }
            }
            Shape::Gaussian { mean, sigma } => {
                let z = x - mean;
                (-(z * z) / (2.0 * sigma * sigma)).exp()
            }
            Shape::Constant { value } => value,
        }
    }

    /// The shape's class name in the fuzzylite language.
    pub fn class_name(&self) -> &'static str {
        match self {
            Shape::Triangle { .. } => "Triangle",
            Shape::Trapezoid { .. } => "Trapezoid",
            Shape::Ramp { .. } => "Ramp",
            Shape::Gaussian { .. } => "Gaussian",
            Shape::Constant { .. } => "Constant",
        }
    }

    /// The parameters in the fuzzylite order.
    pub fn params(&self) -> Vec<f64> {
        match *self {
            Shape::Triangle { a, b, c } => vec![a, b, c],
            Shape::Trapezoid { a, b, c, d } => vec![a, b, c, d],
            Shape::Ramp { start, end } => vec![start, end],
            Shape::Gaussian { mean, sigma } => vec![mean, sigma],
            Shape::Constant { value } => vec![value],
        }
    }

    /// Checks the parameters: finite, in order, sigma > 0. `field` names the term in errors.
    pub fn validate(&self, field: &str) -> Result<()> {
        let params = self.params();
        if let Some(p) = params.iter().find(|p| !p.is_finite()) {
            return Err(Error::config(field, show(*p), "membership parameters must be finite"));
        }
        let ordered = |ps: &[f64]| ps.windows(2).all(|w| w[0] <= w[1]);
        match self {
            Shape::Triangle { .. } | Shape::Trapezoid { .. } if !ordered(&params) => Err(Error::config(
                field,
                format!("{params:?}"),
                format!("{} parameters must be non-decreasing", self.class_name()),
            )),
            Shape::Gaussian { sigma, .. } if *sigma <= 0.0 => {
                Err(Error::config(field, show(*sigma), "Gaussian sigma must be > 0"))
            }
            _ => Ok(()),
        }
    }
}

/// The trapezoid membership of the SPEC: plateau `[b, c]` closed, shoulders included.
///
/// Written without branches on `x` (the side is a select, the saturation a min and a max), so
/// a batch of random inputs costs no mispredictions. The values are those of the plain
/// definition, bit for bit: left of `b` it is `(x - a) / (b - a)` clamped to `[0, 1]`, which is
/// 0 left of `a`; from `b` on `(d - x) / (d - c)` clamped, which is at least 1 up to `c` and
/// below 0 right of `d`. A vertical shoulder divides by 0: `±inf` saturates, and the `0 / 0` at
/// the shoulder's own edge is NaN, which `f64::min` drops in favour of 1 (the plateau includes
/// the edge).
#[inline]
pub(crate) fn trapezoid(x: f64, a: f64, b: f64, c: f64, d: f64) -> f64 {
    let left = x < b;
    let num = if left { x - a } else { d - x };
    let den = if left { b - a } else { d - c };
    unit_clamp(num / den)
}

/// `r` clamped to `[0, 1]`, NaN to 1 (see [`trapezoid`]).
#[inline]
#[allow(clippy::manual_clamp, reason = "clamp keeps NaN; this must map it to 1")]
pub(crate) fn unit_clamp(r: f64) -> f64 {
    r.min(1.0).max(0.0)
}

/// A named membership function with a height (the membership is scaled by it).
#[derive(Debug, Clone, PartialEq)]
pub struct Term {
    /// The term's name, unique within its variable.
    pub name: String,
    /// The membership function.
    pub shape: Shape,
    /// Scale of the membership, in `[0, 1]`; 1 unless the rule file says otherwise.
    pub height: f64,
}

impl Term {
    /// A term of height 1.
    pub fn new(name: impl Into<String>, shape: Shape) -> Self {
        Term { name: name.into(), shape, height: 1.0 }
    }

    /// The membership of `x`.
    #[inline]
    pub fn membership(&self, x: f64) -> f64 {
        self.height * self.shape.membership(x)
    }
}

/// What inputs and the output share: a name, a range and terms. An input variable is exactly
/// this; [`OutputVariable`] adds how its terms are aggregated and defuzzified.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// The variable's name, unique in the engine.
    pub name: String,
    /// Free text.
    pub description: String,
    /// Kept for the rule file; a disabled variable is still evaluated.
    pub enabled: bool,
    /// Lower end of the range.
    pub min: f64,
    /// Upper end of the range.
    pub max: f64,
    /// Inputs: whether values outside `[min, max]` are clamped to it (fuzzylite's
    /// `lock-range`). The output: whether [`Engine::defuzzify`] clamps its value.
    pub lock_range: bool,
    /// The terms, in order (for the output, the decision's tie order).
    pub terms: Vec<Term>,
}

/// A crisp input with its range and terms.
pub type InputVariable = Variable;

impl Variable {
    /// An enabled variable without lock-range or description.
    pub fn new(name: impl Into<String>, min: f64, max: f64, terms: Vec<Term>) -> Self {
        Variable { name: name.into(), description: String::new(), enabled: true, min, max, lock_range: false, terms }
    }

    /// The value the terms see: clamped to the range when `lock_range` is set.
    #[inline]
    pub fn locked(&self, x: f64) -> f64 {
        if self.lock_range {
            x.clamp(self.min, self.max)
        } else {
            x
        }
    }
}

/// A t-norm: the `and` of a rule block, or its implication.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TNorm {
    /// `min(a, b)`.
    Minimum,
    /// `a * b`.
    AlgebraicProduct,
}

impl TNorm {
    /// Combines two degrees.
    #[inline]
    pub fn apply(self, a: f64, b: f64) -> f64 {
        match self {
            TNorm::Minimum => a.min(b),
            TNorm::AlgebraicProduct => a * b,
        }
    }

    /// The fuzzylite name.
    pub fn name(self) -> &'static str {
        match self {
            TNorm::Minimum => "Minimum",
            TNorm::AlgebraicProduct => "AlgebraicProduct",
        }
    }
}

/// An s-norm: the `or` of a rule block, or the aggregation of an output.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SNorm {
    /// `max(a, b)`.
    Maximum,
    /// `a + b - a * b`.
    AlgebraicSum,
}

impl SNorm {
    /// Combines two degrees.
    #[inline]
    pub fn apply(self, a: f64, b: f64) -> f64 {
        match self {
            SNorm::Maximum => a.max(b),
            SNorm::AlgebraicSum => a + b - a * b,
        }
    }

    /// The fuzzylite name.
    pub fn name(self) -> &'static str {
        match self {
            SNorm::Maximum => "Maximum",
            SNorm::AlgebraicSum => "AlgebraicSum",
        }
    }
}

/// How [`Engine::defuzzify`] makes a continuous output crisp (the decision of
/// [`Engine::evaluate`] is the highest-activated term and needs none).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Defuzzifier {
    /// Centre of gravity over `resolution` samples of the range.
    Centroid {
        /// Number of samples.
        resolution: usize,
    },
    /// Mean of the points of maximum membership over `resolution` samples.
    MeanOfMaximum {
        /// Number of samples.
        resolution: usize,
    },
    /// Degree-weighted average of the singleton positions.
    WeightedAverage,
}

/// The single output variable: its terms are what the rules conclude.
#[derive(Debug, Clone)]
pub struct OutputVariable {
    /// Name, range, lock-range and terms, as an input's.
    pub variable: Variable,
    /// How the degrees of the rules concluding one term are combined.
    pub aggregation: SNorm,
    /// What [`Engine::defuzzify`] uses; `None` is fuzzylite's `none`.
    pub defuzzifier: Option<Defuzzifier>,
    /// The crisp value of [`Engine::defuzzify`] when nothing fires (NaN by default).
    pub default: f64,
    /// Kept for the rule file.
    pub lock_previous: bool,
}

impl OutputVariable {
    /// An enabled output with max aggregation, no defuzzifier and a NaN default.
    pub fn new(name: impl Into<String>, min: f64, max: f64, terms: Vec<Term>) -> Self {
        OutputVariable {
            variable: Variable::new(name, min, max, terms),
            aggregation: SNorm::Maximum,
            defuzzifier: None,
            default: f64::NAN,
            lock_previous: false,
        }
    }
}

/// Equal field by field, a NaN `default` equal to a NaN `default` (so an engine read back from
/// its rule file compares equal).
impl PartialEq for OutputVariable {
    fn eq(&self, other: &Self) -> bool {
        let same_default = self.default == other.default || (self.default.is_nan() && other.default.is_nan());
        self.variable == other.variable
            && self.aggregation == other.aggregation
            && self.defuzzifier == other.defuzzifier
            && same_default
            && self.lock_previous == other.lock_previous
    }
}

/// A rule antecedent.
#[derive(Debug, Clone, PartialEq)]
pub enum Expr {
    /// `var is [not] term`: the term's membership of the input (or 1 minus it).
    Is {
        /// Index of the input variable.
        var: usize,
        /// Index of the term in that variable.
        term: usize,
        /// `not`: 1 minus the membership.
        negated: bool,
    },
    /// `var is any`: 1 whatever the input.
    Any {
        /// Index of the input variable.
        var: usize,
    },
    /// Both, by the rule block's conjunction.
    And(Box<Expr>, Box<Expr>),
    /// Either, by the rule block's disjunction.
    Or(Box<Expr>, Box<Expr>),
}

impl Expr {
    /// Checks the variable and term indices.
    fn validate(&self, inputs: &[InputVariable], field: &str) -> Result<()> {
        let var_ok = |var: usize| {
            if var < inputs.len() {
                Ok(())
            } else {
                Err(Error::config(field, var, format!("input index out of range (the engine has {})", inputs.len())))
            }
        };
        match self {
            Expr::Is { var, term, .. } => {
                var_ok(*var)?;
                let n = inputs[*var].terms.len();
                if *term < n {
                    Ok(())
                } else {
                    Err(Error::config(field, term, format!("term index out of range ({} has {n})", inputs[*var].name)))
                }
            }
            Expr::Any { var } => var_ok(*var),
            Expr::And(l, r) | Expr::Or(l, r) => {
                l.validate(inputs, field)?;
                r.validate(inputs, field)
            }
        }
    }
}

/// `if antecedent then output is term (and output is term)* with weight`.
#[derive(Debug, Clone, PartialEq)]
pub struct Rule {
    /// The condition.
    pub antecedent: Expr,
    /// Indices of the output terms concluded.
    pub consequents: Vec<usize>,
    /// Multiplies the antecedent's degree, in `[0, 1]`.
    pub weight: f64,
}

impl Rule {
    /// A rule concluding `consequents` with `weight`.
    pub fn new(antecedent: Expr, consequents: Vec<usize>, weight: f64) -> Self {
        Rule { antecedent, consequents, weight }
    }
}

/// Rules sharing their operators.
#[derive(Debug, Clone, PartialEq)]
pub struct RuleBlock {
    /// The block's name.
    pub name: String,
    /// Free text.
    pub description: String,
    /// A disabled block's rules never fire (strength 0).
    pub enabled: bool,
    /// The `and`.
    pub conjunction: TNorm,
    /// The `or`.
    pub disjunction: SNorm,
    /// Kept for the rule file; `None` is fuzzylite's `none`.
    pub implication: Option<TNorm>,
    /// The rules, in order.
    pub rules: Vec<Rule>,
}

impl RuleBlock {
    /// An enabled block with min `and`, max `or` and min implication.
    pub fn new(name: impl Into<String>, rules: Vec<Rule>) -> Self {
        RuleBlock {
            name: name.into(),
            description: String::new(),
            enabled: true,
            conjunction: TNorm::Minimum,
            disjunction: SNorm::Maximum,
            implication: Some(TNorm::Minimum),
            rules,
        }
    }
}

/// A complete controller: inputs, the output and the rule blocks.
#[derive(Debug, Clone, PartialEq)]
pub struct Engine {
    /// The engine's name.
    pub name: String,
    /// Free text.
    pub description: String,
    inputs: Vec<InputVariable>,
    output: OutputVariable,
    blocks: Vec<RuleBlock>,
    n_rules: usize,
    program: Program,
}

/// The result of one evaluation.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// Activation degree of every output term, in the output's term order.
    pub term_degrees: Vec<f64>,
    /// Firing strength (weight × antecedent degree) of every rule, blocks in order.
    pub rule_strengths: Vec<f64>,
    /// Index of the highest-activated output term; ties (and nothing firing) go to the
    /// earliest.
    pub decision: usize,
}

impl Engine {
    /// An engine, after checking names are unique, term parameters valid, rule indices in
    /// range and weights in `[0, 1]`.
    pub fn new(
        name: impl Into<String>,
        inputs: Vec<InputVariable>,
        output: OutputVariable,
        blocks: Vec<RuleBlock>,
    ) -> Result<Self> {
        let mut names: Vec<&str> = Vec::new();
        for var_name in inputs.iter().map(|v| v.name.as_str()).chain([output.variable.name.as_str()]) {
            if names.contains(&var_name) {
                return Err(Error::config("variable", var_name, "variable names must be unique"));
            }
            names.push(var_name);
        }
        let all_terms = inputs.iter().map(|v| (&v.name, &v.terms, v.min, v.max)).chain([(
            &output.variable.name,
            &output.variable.terms,
            output.variable.min,
            output.variable.max,
        )]);
        for (var_name, terms, min, max) in all_terms {
            if !(min.is_finite() && max.is_finite() && min <= max) {
                return Err(Error::config(
                    format!("{var_name}.range"),
                    format!("{} {}", show(min), show(max)),
                    "the range must be finite with min <= max",
                ));
            }
            for (i, t) in terms.iter().enumerate() {
                let field = format!("{var_name}.{}", t.name);
                t.shape.validate(&field)?;
                if !(0.0..=1.0).contains(&t.height) {
                    return Err(Error::config(field, show(t.height), "the height must be in [0, 1]"));
                }
                if terms[..i].iter().any(|u| u.name == t.name) {
                    return Err(Error::config(field, &t.name, "term names must be unique within a variable"));
                }
            }
        }
        if output.variable.terms.is_empty() {
            return Err(Error::config(
                &output.variable.name,
                "no terms",
                "the output variable needs at least one term",
            ));
        }
        for block in &blocks {
            for (i, rule) in block.rules.iter().enumerate() {
                let field = format!("{}.rule[{i}]", block.name);
                rule.antecedent.validate(&inputs, &field)?;
                if rule.consequents.is_empty() {
                    return Err(Error::config(field, "no consequent", "a rule must conclude an output term"));
                }
                if let Some(t) = rule.consequents.iter().find(|&&t| t >= output.variable.terms.len()) {
                    return Err(Error::config(field, t, "output term index out of range"));
                }
                if !(0.0..=1.0).contains(&rule.weight) {
                    return Err(Error::config(field, show(rule.weight), "the weight must be in [0, 1]"));
                }
            }
        }
        let n_rules = blocks.iter().map(|b| b.rules.len()).sum();
        let program = Program::compile(&inputs, &blocks, output.aggregation);
        Ok(Engine { name: name.into(), description: String::new(), inputs, output, blocks, n_rules, program })
    }

    /// The input variables, in input order.
    pub fn inputs(&self) -> &[InputVariable] {
        &self.inputs
    }

    /// The output variable.
    pub fn output(&self) -> &OutputVariable {
        &self.output
    }

    /// The rule blocks.
    pub fn blocks(&self) -> &[RuleBlock] {
        &self.blocks
    }

    /// Number of inputs.
    pub fn n_inputs(&self) -> usize {
        self.inputs.len()
    }

    /// Number of output terms.
    pub fn n_terms(&self) -> usize {
        self.output.variable.terms.len()
    }

    /// Number of rules over all blocks.
    pub fn n_rules(&self) -> usize {
        self.n_rules
    }

    /// Evaluates one point `x` (one value per input, in input order).
    pub fn evaluate(&self, x: &[f64]) -> Result<Evaluation> {
        let mut term_degrees = vec![0.0; self.n_terms()];
        let mut rule_strengths = vec![0.0; self.n_rules];
        let decision = self.evaluate_into(x, &mut term_degrees, &mut rule_strengths)?;
        Ok(Evaluation { term_degrees, rule_strengths, decision })
    }

    /// Evaluates one point into caller buffers of lengths [`Engine::n_terms`] and
    /// [`Engine::n_rules`]; returns the decision.
    pub fn evaluate_into(&self, x: &[f64], term_degrees: &mut [f64], rule_strengths: &mut [f64]) -> Result<usize> {
        if x.len() != self.inputs.len() {
            return Err(Error::config("x", format!("{} values", x.len()), format!("expected {}", self.inputs.len())));
        }
        if let Some(i) = x.iter().position(|v| v.is_nan()) {
            return Err(self.nan_error(i, None));
        }
        if term_degrees.len() != self.n_terms() || rule_strengths.len() != self.n_rules {
            return Err(Error::config(
                "buffers",
                format!("{} terms, {} rules", term_degrees.len(), rule_strengths.len()),
                format!("expected {} terms, {} rules", self.n_terms(), self.n_rules),
            ));
        }
        // Scratch on the stack for the usual small engine, on the heap past that.
        let mut stack = [0.0; 64];
        let mut heap = Vec::new();
        let n_slots = self.program.n_slots();
        let slots = if n_slots <= stack.len() {
            &mut stack[..n_slots]
        } else {
            heap.resize(n_slots, 0.0);
            &mut heap[..]
        };
        self.program.run(x, slots, term_degrees, rule_strengths);
        Ok(decide(term_degrees))
    }

    /// Evaluates `rows` points, `x` row-major (rows × n_inputs), into flat row-major buffers
    /// (rows × n_terms, rows × n_rules, rows). No allocation per row. A NaN anywhere refuses
    /// the batch before anything is evaluated, with an error naming the variable and the row.
    pub fn evaluate_batch(
        &self,
        x: &[f64],
        term_degrees: &mut [f64],
        rule_strengths: &mut [f64],
        decisions: &mut [usize],
    ) -> Result<()> {
        let (n_in, n_t, n_r) = (self.n_inputs(), self.n_terms(), self.n_rules);
        let rows = decisions.len();
        if x.len() != rows * n_in || term_degrees.len() != rows * n_t || rule_strengths.len() != rows * n_r {
            return Err(Error::config(
                "x",
                format!("{} values for {rows} rows", x.len()),
                format!("expected rows × {n_in} inputs with matching output buffers"),
            ));
        }
        self.program
            .run_batch(x, term_degrees, rule_strengths, decisions)
            .map_err(|i| self.nan_error(i % n_in.max(1), Some(i / n_in.max(1))))?;
        Ok(())
    }

    /// The error for a NaN in input `input` (of batch row `row`).
    fn nan_error(&self, input: usize, row: Option<usize>) -> Error {
        let reason = match row {
            Some(row) => format!("an input must not be NaN (row {row})"),
            None => "an input must not be NaN".to_string(),
        };
        Error::config(&self.inputs[input].name, "NaN", reason)
    }
}

impl Engine {
    /// The crisp output for `term_degrees` (as [`Evaluation::term_degrees`]) by the output's
    /// defuzzifier. Nothing activated gives the output's `default` (NaN unless the rule file
    /// sets one); the result is clamped to the range when the output's `lock_range` is set.
    ///
    /// Centroid and mean of maximum sample the aggregated output at `resolution` points
    /// `min + (i + 0.5) (max - min) / resolution`, each term cut (min) or scaled (product) by
    /// its degree according to the first rule block's implication (`none` counts as min; with
    /// max aggregation this equals implying rule by rule). Mean of maximum is the mean of the
    /// samples where the aggregate is largest. Weighted average is `Σ dᵢ vᵢ / Σ dᵢ` over
    /// Constant terms and needs every output term to be Constant.
    pub fn defuzzify(&self, term_degrees: &[f64]) -> Result<f64> {
        let out = &self.output;
        if term_degrees.len() != out.variable.terms.len() {
            return Err(Error::config(
                "term_degrees",
                format!("{} values", term_degrees.len()),
                format!("expected {}", out.variable.terms.len()),
            ));
        }
        if let Some(d) = term_degrees.iter().find(|d| !(0.0..=1.0).contains(*d)) {
            return Err(Error::config("term_degrees", show(*d), "degrees must be in [0, 1]"));
        }
        let Some(defuzzifier) = out.defuzzifier else {
            return Err(Error::config("defuzzifier", "none", "the output variable has no defuzzifier"));
        };
        let implication = self.blocks.first().and_then(|b| b.implication).unwrap_or(TNorm::Minimum);
        let aggregate = |x: f64| {
            out.variable
                .terms
                .iter()
                .zip(term_degrees)
                .filter(|(_, &d)| d > 0.0)
                .fold(0.0, |acc, (t, &d)| out.aggregation.apply(acc, implication.apply(d, t.membership(x))))
        };
        let sample =
            |i: usize, n: usize| out.variable.min + (i as f64 + 0.5) * (out.variable.max - out.variable.min) / n as f64;
        let value = match defuzzifier {
            Defuzzifier::WeightedAverage => {
                let mut num = 0.0;
                let mut den = 0.0;
                for (t, &d) in out.variable.terms.iter().zip(term_degrees) {
                    let Shape::Constant { value } = t.shape else {
                        return Err(Error::config(
                            format!("{}.{}", out.variable.name, t.name),
                            t.shape.class_name(),
                            "WeightedAverage needs Constant output terms",
                        ));
                    };
                    num += d * value;
                    den += d;
                }
                weighted_mean(num, den)
            }
            Defuzzifier::Centroid { resolution } => {
                let (mut num, mut den) = (0.0, 0.0);
                for i in 0..resolution {
                    let x = sample(i, resolution);
                    let y = aggregate(x);
                    num += x * y;
                    den += y;
                }
                weighted_mean(num, den)
            }
            Defuzzifier::MeanOfMaximum { resolution } => {
                let (mut best, mut sum, mut count) = (0.0, 0.0, 0usize);
                for i in 0..resolution {
                    let x = sample(i, resolution);
                    let y = aggregate(x);
                    if y > best {
                        (best, sum, count) = (y, x, 1);
                    } else if y == best && y > 0.0 {
                        sum += x;
                        count += 1;
                    }
                }
                weighted_mean(sum, count as f64)
            }
        };
        let value = if value.is_nan() { out.default } else { value };
        Ok(if out.variable.lock_range && !value.is_nan() {
            value.clamp(out.variable.min, out.variable.max)
        } else {
            value
        })
    }
}

/// The index of the largest degree, the earliest on ties (0 when all are 0).
#[inline]
fn decide(degrees: &[f64]) -> usize {
    let mut best = 0;
    for (i, &d) in degrees.iter().enumerate().skip(1) {
        if d > degrees[best] {
            best = i;
        }
    }
    best
}

/// `num / den`, or NaN when nothing was weighed (`den` = 0): the defuzzifiers' "nothing fired".
fn weighted_mean(num: f64, den: f64) -> f64 {
    if den > 0.0 {
        num / den
    } else {
        f64::NAN
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    /// The trapezoid and ramp by their plain definitions, with branches.
    fn trapezoid_reference(x: f64, a: f64, b: f64, c: f64, d: f64) -> f64 {
        if x < a || x > d {
            0.0
        } else if x < b {
            (x - a) / (b - a)
        } else if x <= c {
            1.0
        } else {
            (d - x) / (d - c)
        }
    }

    fn ramp_reference(x: f64, start: f64, end: f64) -> f64 {
        if start == end {
            0.0
        } else if start < end {
            if x <= start {
                0.0
            } else if x >= end {
                1.0
            } else {
                (x - start) / (end - start)
            }
        } else if x >= start {
            0.0
        } else if x <= end {
            1.0
        } else {
            (start - x) / (start - end)
        }
    }

    #[test]
    fn branchless_shapes_equal_the_definitions_bit_for_bit() {
        // Breakpoints drawn from a coarse grid so shoulders (a == b, c == d), spikes and exact
        // hits on every breakpoint are common; x also on the grid and between, and its
        // neighbours one ulp away.
        let mut rng = crate::rng::Rng::new(11);
        let grid = |rng: &mut crate::rng::Rng| (rng.uniform(0.0, 8.0).floor() - 2.0) * 0.1;
        for _ in 0..20_000 {
            let mut p = [grid(&mut rng), grid(&mut rng), grid(&mut rng), grid(&mut rng)];
            p.sort_by(f64::total_cmp);
            let [a, b, c, d] = p;
            let on = grid(&mut rng);
            for x in [on, on + rng.uniform(-0.1, 0.1), f64::from_bits(on.to_bits() + 1), on - 1e-17, -1e9, 1e9] {
                let shape = Shape::Trapezoid { a, b, c, d };
                assert_eq!(shape.membership(x).to_bits(), trapezoid_reference(x, a, b, c, d).to_bits(), "{x} {p:?}");
                let tri = Shape::Triangle { a, b, c };
                assert_eq!(tri.membership(x).to_bits(), trapezoid_reference(x, a, b, b, c).to_bits(), "{x} {p:?}");
                for (start, end) in [(a, d), (d, a), (b, b)] {
                    let ramp = Shape::Ramp { start, end };
                    assert_eq!(ramp.membership(x).to_bits(), ramp_reference(x, start, end).to_bits(), "{x} {p:?}");
                }
            }
        }
    }

    #[test]
    fn shapes_by_hand() {
        let tri = Shape::Triangle { a: 0.1, b: 0.3, c: 0.5 };
        assert_eq!(tri.membership(0.1), 0.0);
        assert_eq!(tri.membership(0.3), 1.0);
        assert!((tri.membership(0.2) - 0.5).abs() < 1e-15);
        assert_eq!(tri.membership(0.6), 0.0);
        let shoulder = Shape::Trapezoid { a: 0.0, b: 0.0, c: 0.1, d: 0.3 };
        assert_eq!(shoulder.membership(0.0), 1.0);
        assert_eq!(shoulder.membership(-0.01), 0.0);
        let right = Shape::Trapezoid { a: 0.7, b: 0.9, c: 1.0, d: 1.0 };
        assert_eq!(right.membership(1.0), 1.0);
        assert_eq!(right.membership(1.01), 0.0);
        let up = Shape::Ramp { start: 0.0, end: 2.0 };
        assert_eq!((up.membership(-1.0), up.membership(1.0), up.membership(3.0)), (0.0, 0.5, 1.0));
        let down = Shape::Ramp { start: 2.0, end: 0.0 };
        assert_eq!((down.membership(3.0), down.membership(1.5), down.membership(-1.0)), (0.0, 0.25, 1.0));
        let g = Shape::Gaussian { mean: 1.0, sigma: 0.5 };
        assert_eq!(g.membership(1.0), 1.0);
        assert!((g.membership(1.5) - (-0.5f64).exp()).abs() < 1e-15);
        assert_eq!(Shape::Constant { value: 0.3 }.membership(9.0), 0.3);
    }

    /// `e` compiled again after its fields were edited in place.
    fn rebuilt(e: Engine) -> Engine {
        Engine::new(e.name, e.inputs, e.output, e.blocks).unwrap()
    }

    fn engine(and: TNorm, or: SNorm, lock: bool) -> Engine {
        let low = Term::new("L", Shape::Ramp { start: 1.0, end: 0.0 });
        let high = Term::new("H", Shape::Ramp { start: 0.0, end: 1.0 });
        let mut a = InputVariable::new("A", 0.0, 1.0, vec![low.clone(), high.clone()]);
        a.lock_range = lock;
        let b = InputVariable::new("B", 0.0, 1.0, vec![low, high]);
        let out = OutputVariable::new(
            "Y",
            0.0,
            1.0,
            vec![Term::new("P", Shape::Constant { value: 0.0 }), Term::new("Q", Shape::Constant { value: 1.0 })],
        );
        let is = |var, term| Box::new(Expr::Is { var, term, negated: false });
        let rules = vec![
            Rule::new(Expr::And(is(0, 1), is(1, 1)), vec![1], 1.0),
            Rule::new(Expr::Or(is(0, 0), Box::new(Expr::Is { var: 1, term: 1, negated: true })), vec![0], 0.5),
        ];
        let mut block = RuleBlock::new("r", rules);
        block.conjunction = and;
        block.disjunction = or;
        Engine::new("e", vec![a, b], out, vec![block]).unwrap()
    }

    #[test]
    fn operators_weights_and_decision_by_hand() {
        let e = engine(TNorm::Minimum, SNorm::Maximum, false).evaluate(&[0.8, 0.6]).unwrap();
        // rule 1: min(0.8, 0.6) = 0.6; rule 2: 0.5 * max(0.2, 0.4) = 0.2
        assert!((e.rule_strengths[0] - 0.6).abs() < 1e-15 && (e.rule_strengths[1] - 0.2).abs() < 1e-15);
        assert_eq!(e.decision, 1);
        let e = engine(TNorm::AlgebraicProduct, SNorm::AlgebraicSum, false).evaluate(&[0.8, 0.6]).unwrap();
        assert!((e.rule_strengths[0] - 0.48).abs() < 1e-15);
        assert!((e.rule_strengths[1] - 0.5 * (0.2 + 0.4 - 0.08)).abs() < 1e-15);
    }

    #[test]
    fn ties_nothing_firing_nan_and_lock_range() {
        let eng = engine(TNorm::Minimum, SNorm::Maximum, false);
        // all zero: decision 0
        let mut none = eng.clone();
        none.blocks[0].enabled = false;
        let e = rebuilt(none).evaluate(&[0.5, 0.5]).unwrap();
        assert_eq!((e.term_degrees, e.decision), (vec![0.0, 0.0], 0));
        assert_eq!(decide(&[0.2, 0.5, 0.5]), 1);
        let err = eng.evaluate(&[0.5, f64::NAN]).unwrap_err();
        assert!(err.to_string().starts_with("B = NaN"), "{err}");
        // out of range: ramps saturate either way, so check with lock-range on a triangle
        let mut x = eng.clone();
        x.inputs[0].terms[1].shape = Shape::Triangle { a: 0.0, b: 1.0, c: 1.0 };
        let mut x = rebuilt(x);
        let unlocked = x.evaluate(&[1.5, 1.0]).unwrap();
        assert_eq!(unlocked.rule_strengths[0], 0.0);
        x.inputs[0].lock_range = true;
        let locked = rebuilt(x).evaluate(&[1.5, 1.0]).unwrap();
        assert_eq!(locked.rule_strengths[0], 1.0);
    }

    #[test]
    fn defuzzifiers_by_hand() {
        let mut eng = engine(TNorm::Minimum, SNorm::Maximum, false);
        assert!(eng.defuzzify(&[0.5, 0.5]).is_err(), "no defuzzifier");
        eng.output.defuzzifier = Some(Defuzzifier::WeightedAverage);
        // singletons at 0 and 1 with degrees 0.2 and 0.6: 0.6 / 0.8
        assert!((eng.defuzzify(&[0.2, 0.6]).unwrap() - 0.75).abs() < 1e-15);
        assert!(eng.defuzzify(&[0.0, 0.0]).unwrap().is_nan(), "nothing fired: the NaN default");
        eng.output.default = 0.5;
        assert_eq!(eng.defuzzify(&[0.0, 0.0]).unwrap(), 0.5);
        // Centroid of two ramps cut at 1 and 0: the area under 1 - x on [0, 1] has centroid 1/3.
        eng.output.variable.terms[0].shape = Shape::Ramp { start: 1.0, end: 0.0 };
        eng.output.variable.terms[1].shape = Shape::Ramp { start: 0.0, end: 1.0 };
        assert!(eng.defuzzify(&[0.2, 0.6]).unwrap_err().to_string().contains("needs Constant output terms"));
        eng.output.defuzzifier = Some(Defuzzifier::Centroid { resolution: 10_000 });
        assert!((eng.defuzzify(&[1.0, 0.0]).unwrap() - 1.0 / 3.0).abs() < 1e-6);
        // symmetric degrees: centroid in the middle
        assert!((eng.defuzzify(&[0.5, 0.5]).unwrap() - 0.5).abs() < 1e-9);
        // Mean of maximum: the right ramp cut at 0.6 is flat on [0.6, 1], mean 0.8.
        eng.output.defuzzifier = Some(Defuzzifier::MeanOfMaximum { resolution: 1000 });
        assert!((eng.defuzzify(&[0.0, 0.6]).unwrap() - 0.8).abs() < 1e-3);
        eng.output.variable.lock_range = true;
        eng.output.default = 7.0;
        assert_eq!(eng.defuzzify(&[0.0, 0.0]).unwrap(), 1.0, "a locked default is clamped");
        assert!(eng.defuzzify(&[0.5]).is_err());
        assert!(eng.defuzzify(&[0.5, 1.5]).is_err());
    }

    #[test]
    fn raising_a_membership_never_lowers_a_strength() {
        // Term H of both inputs is the ramp 0 -> 1, so its membership is the input itself.
        for (and, or) in [(TNorm::Minimum, SNorm::Maximum), (TNorm::AlgebraicProduct, SNorm::AlgebraicSum)] {
            let eng = engine(and, or, true);
            let grid: Vec<f64> = (0..=20).map(|i| i as f64 / 20.0).collect();
            for &b in &grid {
                let mut previous = f64::NEG_INFINITY;
                for &a in &grid {
                    let s = eng.evaluate(&[a, b]).unwrap().rule_strengths[0];
                    assert!(s >= previous, "A = {a}, B = {b}: {s} < {previous}");
                    previous = s;
                }
            }
        }
    }

    #[test]
    fn batch_equals_singles() {
        let eng = engine(TNorm::Minimum, SNorm::Maximum, true);
        let xs: Vec<f64> = (0..40).map(|i| (i as f64 * 0.37).sin().abs() * 1.2 - 0.1).collect();
        let rows = xs.len() / 2;
        let (mut td, mut rs, mut ds) = (vec![0.0; rows * 2], vec![0.0; rows * 2], vec![0; rows]);
        eng.evaluate_batch(&xs, &mut td, &mut rs, &mut ds).unwrap();
        for r in 0..rows {
            let e = eng.evaluate(&xs[r * 2..r * 2 + 2]).unwrap();
            assert_eq!(e.term_degrees, td[r * 2..r * 2 + 2]);
            assert_eq!(e.rule_strengths, rs[r * 2..r * 2 + 2]);
            assert_eq!(e.decision, ds[r]);
        }
    }
}
