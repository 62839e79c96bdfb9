//! Reading and writing the fuzzylite language (FLL) for the engines of [`crate::fuzzy`].
//!
//! Written from the format's description (one `key: value` statement a line, `#` comments,
//! `Engine:` / `InputVariable:` / `OutputVariable:` / `RuleBlock:` opening blocks), not from
//! fuzzylite's code. The subset read is what [`crate::fuzzy`] evaluates: Triangle, Trapezoid,
//! Ramp, Gaussian and Constant terms (with an optional trailing height); Minimum /
//! AlgebraicProduct conjunction and implication; Maximum / AlgebraicSum disjunction and
//! aggregation; `General` activation; rules `if <antecedent> then <output> is <term>
//! (and <output> is <term>)* [with <weight>]` whose antecedents join `var is [not] term` and
//! `var is any` with `and`, `or` and parentheses. A mix of `and` and `or` must be grouped with
//! parentheses (the writer always groups). Anything else is an [`Error::Config`] whose field is
//! the line (`line 12`) and whose reason says what was expected.
//!
//! # Examples
//! ```
//! let text = "Engine: e\nInputVariable: A\n  range: 0 1\n  term: L Ramp 1 0\n\
//!             OutputVariable: Y\n  range: 0 1\n  term: P Constant 0.5\n\
//!             RuleBlock: r\n  rule: if A is L then Y is P\n";
//! let engine = fuzzynav_core::fll::from_fll(text).unwrap();
//! assert_eq!(engine.evaluate(&[0.25]).unwrap().term_degrees, vec![0.75]);
//! assert_eq!(fuzzynav_core::fll::from_fll(&fuzzynav_core::fll::to_fll(&engine)).unwrap(), engine);
//! ```

use std::fmt::Write as _;

use crate::error::{Error, Result};
use crate::fuzzy::{
    Defuzzifier, Engine, Expr, InputVariable, OutputVariable, Rule, RuleBlock, SNorm, Shape, TNorm, Term, Variable,
};

/// A parse error at 1-based line `line`: `value` is what was found, `reason` what was
/// expected.
fn at(line: usize, value: &str, reason: impl Into<String>) -> Error {
    let value = if value.chars().count() > 80 {
        format!("{}...", value.chars().take(77).collect::<String>())
    } else {
        value.to_string()
    };
    Error::config(format!("line {line}"), value, reason)
}

/// A rule as read, before the names are resolved (names are resolved once every variable is
/// known, so a rule block may come before a variable it uses).
struct RawRule {
    line: usize,
    text: String,
}

struct RawBlock {
    block: RuleBlock,
    rules: Vec<RawRule>,
}

enum Section {
    None,
    Engine,
    Input,
    Output,
    Rules,
}

/// Parses FLL text into an engine with exactly one output variable.
pub fn from_fll(text: &str) -> Result<Engine> {
    let mut name = String::new();
    let mut description = String::new();
    let mut inputs: Vec<InputVariable> = Vec::new();
    let mut outputs: Vec<(usize, OutputVariable)> = Vec::new();
    let mut blocks: Vec<RawBlock> = Vec::new();
    let mut section = Section::None;
    for (i, raw_line) in text.lines().enumerate() {
        let line = i + 1;
        let content = raw_line.split('#').next().unwrap_or("").trim();
        if content.is_empty() {
            continue;
        }
        let Some((key, value)) = content.split_once(':') else {
            return Err(at(line, content, "expected `key: value`"));
        };
        let (key, value) = (key.trim(), value.trim());
        match key {
            "Engine" => {
                name = value.to_string();
                section = Section::Engine;
                continue;
            }
            "InputVariable" => {
                inputs.push(InputVariable::new(identifier(line, value)?, 0.0, 1.0, Vec::new()));
                section = Section::Input;
                continue;
            }
            "OutputVariable" => {
                outputs.push((line, OutputVariable::new(identifier(line, value)?, 0.0, 1.0, Vec::new())));
                section = Section::Output;
                continue;
            }
            "RuleBlock" => {
                let mut block = RuleBlock::new(value, Vec::new());
                // An absent `implication:` reads as `none` (which `defuzzify` treats as min).
                block.implication = None;
                blocks.push(RawBlock { block, rules: Vec::new() });
                section = Section::Rules;
                continue;
            }
            _ => {}
        }
        match section {
            Section::None => {
                return Err(at(
                    line,
                    content,
                    "expected `Engine:`, `InputVariable:`, `OutputVariable:` or `RuleBlock:`",
                ))
            }
            Section::Engine => match key {
                "description" => description = value.to_string(),
                _ => return Err(at(line, key, "expected `description` in Engine")),
            },
            Section::Input => {
                let Some(v) = inputs.last_mut() else { return Err(at(line, key, "no InputVariable open")) };
                if !variable_key(v, line, key, value)? {
                    return Err(at(line, key, format!("expected one of {VARIABLE_KEYS} in InputVariable")));
                }
            }
            Section::Output => {
                let Some((_, v)) = outputs.last_mut() else { return Err(at(line, key, "no OutputVariable open")) };
                if variable_key(&mut v.variable, line, key, value)? {
                    continue;
                }
                match key {
                    "aggregation" => {
                        v.aggregation =
                            snorm(value).ok_or_else(|| at(line, value, "expected Maximum or AlgebraicSum"))?
                    }
                    "defuzzifier" => v.defuzzifier = defuzzifier(line, value)?,
                    "default" => v.default = number(line, value)?,
                    "lock-previous" => v.lock_previous = boolean(line, value)?,
                    _ => {
                        return Err(at(
                            line,
                            key,
                            format!(
                                "expected one of {VARIABLE_KEYS}, aggregation, defuzzifier, default, lock-previous \
                                 in OutputVariable"
                            ),
                        ))
                    }
                }
            }
            Section::Rules => {
                let Some(raw) = blocks.last_mut() else { return Err(at(line, key, "no RuleBlock open")) };
                let b = &mut raw.block;
                match key {
                    "description" => b.description = value.to_string(),
                    "enabled" => b.enabled = boolean(line, value)?,
                    "conjunction" => {
                        b.conjunction =
                            tnorm(value).ok_or_else(|| at(line, value, "expected Minimum or AlgebraicProduct"))?
                    }
                    "disjunction" => {
                        b.disjunction =
                            snorm(value).ok_or_else(|| at(line, value, "expected Maximum or AlgebraicSum"))?
                    }
                    "implication" => {
                        b.implication = if value == "none" {
                            None
                        } else {
                            Some(
                                tnorm(value)
                                    .ok_or_else(|| at(line, value, "expected Minimum, AlgebraicProduct or none"))?,
                            )
                        }
                    }
                    "activation" => {
                        if value != "General" {
                            return Err(at(line, value, "expected General (the only activation supported)"));
                        }
                    }
                    "rule" => raw.rules.push(RawRule { line, text: value.to_string() }),
                    _ => {
                        return Err(at(
                            line,
                            key,
                            "expected one of description, enabled, conjunction, disjunction, implication, \
                             activation, rule in RuleBlock",
                        ))
                    }
                }
            }
        }
    }
    let output = match outputs.len() {
        1 => outputs.remove(0).1,
        0 => return Err(at(text.lines().count().max(1), "end of text", "expected one OutputVariable, found none")),
        _ => {
            return Err(at(
                outputs[1].0,
                &outputs[1].1.variable.name,
                "expected exactly one OutputVariable (MISO engine)",
            ))
        }
    };
    let mut resolved = Vec::with_capacity(blocks.len());
    for RawBlock { mut block, rules } in blocks {
        for r in rules {
            block.rules.push(rule(r.line, &r.text, &inputs, &output)?);
        }
        resolved.push(block);
    }
    let mut engine = Engine::new(name, inputs, output, resolved)?;
    engine.description = description;
    Ok(engine)
}

/// A variable or term name: one word of letters, digits and `_`.
fn identifier(line: usize, value: &str) -> Result<String> {
    let ok = !value.is_empty() && value.chars().all(|c| c.is_alphanumeric() || c == '_' || c == '.');
    if ok {
        Ok(value.to_string())
    } else {
        Err(at(line, value, "expected a name (letters, digits, `_`)"))
    }
}

/// The keys inputs and the output share.
const VARIABLE_KEYS: &str = "description, enabled, range, lock-range, term";

/// Applies `key: value` to a variable if it is one of [`VARIABLE_KEYS`]; false for another key.
fn variable_key(v: &mut Variable, line: usize, key: &str, value: &str) -> Result<bool> {
    match key {
        "description" => v.description = value.to_string(),
        "enabled" => v.enabled = boolean(line, value)?,
        "range" => (v.min, v.max) = range(line, value)?,
        "lock-range" => v.lock_range = boolean(line, value)?,
        "term" => v.terms.push(term(line, value)?),
        _ => return Ok(false),
    }
    Ok(true)
}

fn boolean(line: usize, value: &str) -> Result<bool> {
    match value {
        "true" => Ok(true),
        "false" => Ok(false),
        _ => Err(at(line, value, "expected true or false")),
    }
}

fn number(line: usize, value: &str) -> Result<f64> {
    value.parse::<f64>().map_err(|_| at(line, value, "expected a number (or nan, inf, -inf)"))
}

fn range(line: usize, value: &str) -> Result<(f64, f64)> {
    let parts: Vec<&str> = value.split_whitespace().collect();
    match parts[..] {
        [lo, hi] => Ok((number(line, lo)?, number(line, hi)?)),
        _ => Err(at(line, value, "expected `range: min max`")),
    }
}

fn tnorm(value: &str) -> Option<TNorm> {
    match value {
        "Minimum" => Some(TNorm::Minimum),
        "AlgebraicProduct" => Some(TNorm::AlgebraicProduct),
        _ => None,
    }
}

fn snorm(value: &str) -> Option<SNorm> {
    match value {
        "Maximum" => Some(SNorm::Maximum),
        "AlgebraicSum" => Some(SNorm::AlgebraicSum),
        _ => None,
    }
}

fn defuzzifier(line: usize, value: &str) -> Result<Option<Defuzzifier>> {
    let parts: Vec<&str> = value.split_whitespace().collect();
    let resolution = |p: Option<&&str>| -> Result<usize> {
        match p {
            None => Ok(100),
            Some(r) => {
                r.parse::<usize>().ok().filter(|&r| r > 0).ok_or_else(|| at(line, r, "expected a resolution > 0"))
            }
        }
    };
    match parts[..] {
        ["none"] => Ok(None),
        ["Centroid", ..] if parts.len() <= 2 => {
            Ok(Some(Defuzzifier::Centroid { resolution: resolution(parts.get(1))? }))
        }
        ["MeanOfMaximum", ..] if parts.len() <= 2 => {
            Ok(Some(Defuzzifier::MeanOfMaximum { resolution: resolution(parts.get(1))? }))
        }
        ["WeightedAverage"] | ["WeightedAverage", "Automatic"] => Ok(Some(Defuzzifier::WeightedAverage)),
        _ => Err(at(
            line,
            value,
            "expected none, Centroid [resolution], MeanOfMaximum [resolution] or WeightedAverage [Automatic]",
        )),
    }
}

/// `Name Class p1 p2 ... [height]`.
fn term(line: usize, value: &str) -> Result<Term> {
    let parts: Vec<&str> = value.split_whitespace().collect();
    let (Some(name), Some(class)) = (parts.first(), parts.get(1)) else {
        return Err(at(line, value, "expected `term: Name Class parameters...`"));
    };
    let name = identifier(line, name)?;
    let params = parts[2..].iter().map(|p| number(line, p)).collect::<Result<Vec<f64>>>()?;
    let arity = match *class {
        "Triangle" => 3,
        "Trapezoid" => 4,
        "Ramp" | "Gaussian" => 2,
        "Constant" => 1,
        _ => {
            return Err(at(line, class, "expected a term class: Triangle, Trapezoid, Ramp, Gaussian or Constant"));
        }
    };
    let has_height = *class != "Constant" && params.len() == arity + 1;
    if params.len() != arity && !has_height {
        let height = if *class == "Constant" { "" } else { " [height]" };
        return Err(at(line, value, format!("expected {class} with {arity} parameters{height}")));
    }
    let p = &params;
    let shape = match *class {
        "Triangle" => Shape::Triangle { a: p[0], b: p[1], c: p[2] },
        "Trapezoid" => Shape::Trapezoid { a: p[0], b: p[1], c: p[2], d: p[3] },
        "Ramp" => Shape::Ramp { start: p[0], end: p[1] },
        "Gaussian" => Shape::Gaussian { mean: p[0], sigma: p[1] },
        _ => Shape::Constant { value: p[0] },
    };
    shape.validate(&format!("line {line}"))?;
    let mut t = Term::new(name, shape);
    if has_height {
        t.height = p[arity];
    }
    Ok(t)
}

/// Splits rule text into words and parentheses.
fn tokens(text: &str) -> Vec<&str> {
    let mut out = Vec::new();
    for word in text.split_whitespace() {
        let mut rest = word;
        while !rest.is_empty() {
            if let Some(stripped) = rest.strip_prefix(['(', ')']) {
                out.push(&rest[..1]);
                rest = stripped;
            } else {
                let end = rest.find(['(', ')']).unwrap_or(rest.len());
                out.push(&rest[..end]);
                rest = &rest[end..];
            }
        }
    }
    out
}

struct RuleParser<'a> {
    line: usize,
    toks: Vec<&'a str>,
    pos: usize,
    inputs: &'a [InputVariable],
}

impl<'a> RuleParser<'a> {
    fn peek(&self) -> Option<&'a str> {
        self.toks.get(self.pos).copied()
    }

    fn next(&mut self, expected: &str) -> Result<&'a str> {
        let t = self.peek().ok_or_else(|| at(self.line, "end of rule", format!("expected {expected}")))?;
        self.pos += 1;
        Ok(t)
    }

    fn expect(&mut self, word: &str) -> Result<()> {
        let t = self.next(&format!("`{word}`"))?;
        if t == word {
            Ok(())
        } else {
            Err(at(self.line, t, format!("expected `{word}`")))
        }
    }

    /// `atom (op atom)*` with one operator per level.
    fn expr(&mut self) -> Result<Expr> {
        let mut left = self.atom()?;
        let mut op: Option<&str> = None;
        while let Some(t @ ("and" | "or")) = self.peek() {
            if op.is_some_and(|o| o != t) {
                return Err(at(self.line, t, "expected parentheses to group a mix of `and` and `or`"));
            }
            op = Some(t);
            self.pos += 1;
            let right = self.atom()?;
            left = if t == "and" {
                Expr::And(Box::new(left), Box::new(right))
            } else {
                Expr::Or(Box::new(left), Box::new(right))
            };
        }
        Ok(left)
    }

    fn atom(&mut self) -> Result<Expr> {
        if self.peek() == Some("(") {
            self.pos += 1;
            let e = self.expr()?;
            self.expect(")")?;
            return Ok(e);
        }
        let name = self.next("an input variable")?;
        let Some(var) = self.inputs.iter().position(|v| v.name == name) else {
            let known = self.inputs.iter().map(|v| v.name.as_str()).collect::<Vec<_>>().join(", ");
            return Err(at(self.line, name, format!("unknown input variable {name} (expected one of {known})")));
        };
        self.expect("is")?;
        let mut negated = false;
        let mut word = self.next("a term, `not` or `any`")?;
        if word == "not" {
            negated = true;
            word = self.next("a term after `not`")?;
        }
        if word == "any" {
            if negated {
                return Err(at(self.line, "not any", "expected `any` without `not`"));
            }
            return Ok(Expr::Any { var });
        }
        let v = &self.inputs[var];
        let Some(term) = v.terms.iter().position(|t| t.name == word) else {
            let known = v.terms.iter().map(|t| t.name.as_str()).collect::<Vec<_>>().join(", ");
            return Err(at(self.line, word, format!("unknown term {word} of {} (expected one of {known})", v.name)));
        };
        Ok(Expr::Is { var, term, negated })
    }
}

/// `if <antecedent> then <output> is <term> (and <output> is <term>)* [with <weight>]`.
fn rule(line: usize, text: &str, inputs: &[InputVariable], output: &OutputVariable) -> Result<Rule> {
    let mut p = RuleParser { line, toks: tokens(text), pos: 0, inputs };
    p.expect("if")?;
    let antecedent = p.expr()?;
    p.expect("then")?;
    let mut consequents = Vec::new();
    loop {
        let name = p.next("the output variable")?;
        if name != output.variable.name {
            return Err(at(line, name, format!("unknown output variable {name} (expected {})", output.variable.name)));
        }
        p.expect("is")?;
        let word = p.next("an output term")?;
        let Some(t) = output.variable.terms.iter().position(|t| t.name == word) else {
            let known = output.variable.terms.iter().map(|t| t.name.as_str()).collect::<Vec<_>>().join(", ");
            return Err(at(
                line,
                word,
                format!("unknown term {word} of {} (expected one of {known})", output.variable.name),
            ));
        };
        consequents.push(t);
        if p.peek() == Some("and") {
            p.pos += 1;
        } else {
            break;
        }
    }
    let mut weight = 1.0;
    if p.peek() == Some("with") {
        p.pos += 1;
        let w = p.next("a weight")?;
        weight = number(line, w)?;
        if !(0.0..=1.0).contains(&weight) {
            return Err(at(line, w, "expected a weight in [0, 1]"));
        }
    }
    if let Some(extra) = p.peek() {
        return Err(at(line, extra, "expected the end of the rule (or `and`, `with`)"));
    }
    Ok(Rule::new(antecedent, consequents, weight))
}

/// A float in the shortest form that reads back to the same value.
fn num(x: f64) -> String {
    if x.is_nan() {
        "nan".to_string()
    } else if x.is_infinite() {
        if x > 0.0 { "inf" } else { "-inf" }.to_string()
    } else {
        format!("{x}")
    }
}

fn write_term(out: &mut String, t: &Term) {
    let params = t.shape.params().into_iter().map(num).collect::<Vec<_>>().join(" ");
    let _ = write!(out, "  term: {} {} {params}", t.name, t.shape.class_name());
    if t.height != 1.0 && !matches!(t.shape, Shape::Constant { .. }) {
        let _ = write!(out, " {}", num(t.height));
    }
    out.push('\n');
}

fn write_expr(out: &mut String, e: &Expr, engine: &Engine, parent: Option<&str>) {
    let inputs = engine.inputs();
    match e {
        Expr::Is { var, term, negated } => {
            let v = &inputs[*var];
            let not = if *negated { "not " } else { "" };
            let _ = write!(out, "{} is {not}{}", v.name, v.terms[*term].name);
        }
        Expr::Any { var } => {
            let _ = write!(out, "{} is any", inputs[*var].name);
        }
        Expr::And(l, r) | Expr::Or(l, r) => {
            let op = if matches!(e, Expr::And(..)) { "and" } else { "or" };
            // Left-nested chains of one operator need no parentheses; anything else is grouped.
            let group = parent.is_some();
            if group {
                out.push('(');
            }
            let left_parent = if matches!((e, &**l), (Expr::And(..), Expr::And(..)) | (Expr::Or(..), Expr::Or(..))) {
                None
            } else {
                Some(op)
            };
            write_expr(out, l, engine, left_parent);
            let _ = write!(out, " {op} ");
            write_expr(out, r, engine, Some(op));
            if group {
                out.push(')');
            }
        }
    }
}

/// The engine in the fuzzylite language; [`from_fll`] reads it back to an equal engine.
pub fn to_fll(engine: &Engine) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "Engine: {}", engine.name);
    if !engine.description.is_empty() {
        let _ = writeln!(out, "  description: {}", engine.description);
    }
    let var_head =
        |out: &mut String, kind: &str, name: &str, description: &str, enabled: bool, min: f64, max: f64, lock: bool| {
            let _ = writeln!(out, "{kind}: {name}");
            if !description.is_empty() {
                let _ = writeln!(out, "  description: {description}");
            }
            let _ = writeln!(out, "  enabled: {enabled}");
            let _ = writeln!(out, "  range: {} {}", num(min), num(max));
            let _ = writeln!(out, "  lock-range: {lock}");
        };
    for v in engine.inputs() {
        var_head(&mut out, "InputVariable", &v.name, &v.description, v.enabled, v.min, v.max, v.lock_range);
        for t in &v.terms {
            write_term(&mut out, t);
        }
    }
    let o = engine.output();
    let ov = &o.variable;
    var_head(&mut out, "OutputVariable", &ov.name, &ov.description, ov.enabled, ov.min, ov.max, ov.lock_range);
    let _ = writeln!(out, "  aggregation: {}", o.aggregation.name());
    let defuzzifier = match o.defuzzifier {
        None => "none".to_string(),
        Some(Defuzzifier::Centroid { resolution }) => format!("Centroid {resolution}"),
        Some(Defuzzifier::MeanOfMaximum { resolution }) => format!("MeanOfMaximum {resolution}"),
        Some(Defuzzifier::WeightedAverage) => "WeightedAverage".to_string(),
    };
    let _ = writeln!(out, "  defuzzifier: {defuzzifier}");
    let _ = writeln!(out, "  default: {}", num(o.default));
    let _ = writeln!(out, "  lock-previous: {}", o.lock_previous);
    for t in &ov.terms {
        write_term(&mut out, t);
    }
    for b in engine.blocks() {
        let _ = writeln!(out, "RuleBlock: {}", b.name);
        if !b.description.is_empty() {
            let _ = writeln!(out, "  description: {}", b.description);
        }
        let _ = writeln!(out, "  enabled: {}", b.enabled);
        let _ = writeln!(out, "  conjunction: {}", b.conjunction.name());
        let _ = writeln!(out, "  disjunction: {}", b.disjunction.name());
        let _ = writeln!(out, "  implication: {}", b.implication.map_or("none", TNorm::name));
        let _ = writeln!(out, "  activation: General");
        for r in &b.rules {
            out.push_str("  rule: if ");
            write_expr(&mut out, &r.antecedent, engine, None);
            out.push_str(" then ");
            let cons =
                r.consequents.iter().map(|&t| format!("{} is {}", ov.name, ov.terms[t].name)).collect::<Vec<_>>();
            out.push_str(&cons.join(" and "));
            if r.weight != 1.0 {
                let _ = write!(out, " with {}", num(r.weight));
            }
            out.push('\n');
        }
    }
    out
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
pub(crate) mod tests {
    use super::*;
    use std::path::PathBuf;

    /// The shared fuzzy references, relative to the crate directory.
    const FUZZY_REL: &str = "../../../shared/reference/fuzzy";

    pub(crate) fn reference(name: &str) -> String {
        std::fs::read_to_string(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(FUZZY_REL).join(name)).unwrap()
    }

    /// Numbers of `"key": [[...], ...]` in the expected JSON, without a JSON dependency.
    pub(crate) fn matrix(json: &str, key: &str) -> Vec<Vec<f64>> {
        let start = json.find(&format!("\"{key}\"")).unwrap();
        let open = start + json[start..].find('[').unwrap();
        let mut depth = 0;
        let mut end = open;
        for (i, c) in json[open..].char_indices() {
            match c {
                '[' => depth += 1,
                ']' => {
                    depth -= 1;
                    if depth == 0 {
                        end = open + i;
                        break;
                    }
                }
                _ => {}
            }
        }
        let body = &json[open + 1..end];
        body.split(']')
            .filter_map(|row| {
                let row = row.trim_start_matches([',', ' ', '\n', '[']).trim();
                let row = row.trim_start_matches('[');
                (!row.trim().is_empty()).then(|| row.split(',').map(|v| v.trim().parse::<f64>().unwrap()).collect())
            })
            .collect()
    }

    fn strings(json: &str, key: &str) -> Vec<String> {
        let start = json.find(&format!("\"{key}\"")).unwrap();
        let open = start + json[start..].find('[').unwrap();
        let end = open + json[open..].find(']').unwrap();
        json[open + 1..end].split(',').map(|s| s.trim().trim_matches('"').to_string()).collect()
    }

    fn with_pt_rule(fll: &str) -> String {
        fll.replacen("  rule: ", "  rule: if PA is any then BH is PT with 0.5\n  rule: ", 1)
    }

    #[test]
    fn peer_check_reproduces_the_reference() {
        let json = reference("peer-check-expected.json");
        let fll = reference("peer-check.fll");
        let engine = from_fll(&fll).unwrap();
        let inputs: Vec<Vec<f64>> = [matrix(&json, "random"), matrix(&json, "edge")].concat();
        let rules = matrix(&json, "rule_strengths");
        let terms = matrix(&json, "term_strengths");
        let selected = strings(&json, "selected");
        assert_eq!(inputs.len(), 28);
        assert_eq!((rules.len(), terms.len(), selected.len()), (28, 28, 28));
        let pt = from_fll(&with_pt_rule(&fll)).unwrap();
        let names: Vec<&str> = pt.output().variable.terms.iter().map(|t| t.name.as_str()).collect();
        for (i, x) in inputs.iter().enumerate() {
            let e = engine.evaluate(x).unwrap();
            for (got, want) in e.rule_strengths.iter().zip(&rules[i]) {
                assert!((got - want).abs() <= 1e-12, "input {i}: rule {got} vs {want}");
            }
            assert_eq!(e.term_degrees.len(), terms[i].len());
            for (got, want) in e.term_degrees.iter().zip(&terms[i]) {
                assert!((got - want).abs() <= 1e-12, "input {i}: term {got} vs {want}");
            }
            let d = pt.evaluate(x).unwrap();
            assert_eq!(d.rule_strengths[0], 0.5);
            assert_eq!(names[d.decision], selected[i], "input {i}");
        }
    }

    #[test]
    fn write_then_read_is_the_identity() {
        let fll = reference("peer-check.fll");
        for text in [fll.clone(), with_pt_rule(&fll)] {
            let engine = from_fll(&text).unwrap();
            let written = to_fll(&engine);
            assert_eq!(from_fll(&written).unwrap(), engine, "{written}");
        }
        let rich =
            "Engine: rich\nInputVariable: A\n  range: -1 2.5\n  lock-range: true\n  term: G Gaussian 0.5 0.1 0.75\n\
                    term: R Ramp 2 -1\n  term: T Triangle 0 0.1 0.2\nInputVariable: B\n  enabled: false\n  range: 0 1\n\
                    term: Z Trapezoid 0 0 0.5 1\nOutputVariable: Y\n  range: 0 1\n  aggregation: AlgebraicSum\n\
                    defuzzifier: Centroid 200\n  default: 0.25\n  lock-previous: true\n  term: P Constant 0.1\n\
                    term: Q Constant 0.9\nRuleBlock: r\n  conjunction: AlgebraicProduct\n  disjunction: AlgebraicSum\n\
                    implication: Minimum\n  activation: General\n\
                    rule: if (A is G or A is not R) and B is Z then Y is P and Y is Q with 0.25\n\
                    rule: if A is T or (B is Z and A is any) then Y is Q\n\
                    rule: if A is G and B is Z and A is R then Y is P\n";
        let engine = from_fll(rich).unwrap();
        assert_eq!(from_fll(&to_fll(&engine)).unwrap(), engine, "{}", to_fll(&engine));
        assert_eq!(engine.inputs()[0].terms[0].height, 0.75);
        assert_eq!(engine.blocks()[0].rules[0].consequents, vec![0, 1]);
    }

    #[test]
    fn every_shipped_rulebase_reads_back_identical() {
        let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../python/fuzzynav/rulebases");
        let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "fll"))
            .collect();
        files.sort();
        assert_eq!(files.len(), 4, "{files:?}");
        for path in files {
            let engine = from_fll(&std::fs::read_to_string(&path).unwrap()).unwrap();
            assert_eq!(from_fll(&to_fll(&engine)).unwrap(), engine, "{}", path.display());
            assert_eq!(Some(engine.name.as_str()), path.file_stem().and_then(|s| s.to_str()));
        }
    }

    #[test]
    fn malformed_text_names_the_line_and_what_was_expected() {
        let fll = reference("peer-check.fll");
        let err = |text: &str| from_fll(text).unwrap_err().to_string();
        let e = err(&fll.replacen("term: L Triangle 0.100 0.300 0.500", "term: L Triangle 0.100 0.300", 1));
        assert!(e.starts_with("line 12 = ") && e.contains("expected Triangle with 3 parameters"), "{e}");
        let e = err(&fll.replacen("rule: if PA is VL and SI is H", "rule: if PX is VL and SI is H", 1));
        assert!(e.contains("= PX: unknown input variable PX"), "{e}");
        let e = err(&fll.replacen("rule: if PA is VL and SI is H", "rule: if PA is VX and SI is H", 1));
        assert!(e.contains("unknown term VX of PA"), "{e}");
        let e = err(&fll.replacen("then BH is OA", "then BH is ZZ", 1));
        assert!(e.contains("unknown term ZZ of BH"), "{e}");
        let e = err(&fll.replacen("lock-range: false", "lock-range: 1", 1));
        assert!(e.starts_with("line 10 = 1: expected true or false"), "{e}");
        let e = err(&fll.replacen("and SI is H then", "and SI is H or SD is M then", 1));
        assert!(e.contains("expected parentheses"), "{e}");
        let e = err("Engine: e\nInputVariable: A\n  bogus line\n");
        assert!(e.starts_with("line 3 = bogus line: expected `key: value`"), "{e}");
        let e = err("Engine: e\nInputVariable: A\n  term: X Spike 0 1\n");
        assert!(e.contains("expected a term class"), "{e}");
        let e = err(&fll.replacen(
            "rule: if PA is VL and SI is H then BH is OA",
            "rule: if PA is VL and SI is H then BH is OA with 2",
            1,
        ));
        assert!(e.contains("expected a weight in [0, 1]"), "{e}");
    }
}
