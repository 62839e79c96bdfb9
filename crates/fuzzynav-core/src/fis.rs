//! Reading MATLAB Fuzzy Logic Toolbox `.fis` files into the engines of [`crate::fuzzy`].
//!
//! Written from the format's description, not from fuzzylite's (GPL) code. A `.fis` file is
//! INI-like: `[System]`, `[Input1]` … `[InputN]`, `[Output1]` and `[Rules]` sections of
//! `Key=Value` lines, strings in single quotes, `#` or `%` comment lines.
//!
//! - `[System]`: `Name`, `Type` (`'mamdani'`, or `'sugeno'` with `constant` output terms only:
//!   a zero-order Sugeno system is Mamdani with singleton outputs, implication `none` and the
//!   weighted average), `Version`, `NumInputs`, `NumOutputs` (1: one output), `NumRules`,
//!   `AndMethod` (min | prod), `OrMethod` (max | probor), `ImpMethod` (min | prod),
//!   `AggMethod` (max | probor), `DefuzzMethod` (centroid and mom over 100 samples, wtaver;
//!   bisector, som, lom and wtsum, which the engine lacks, read as no defuzzifier).
//! - `[InputK]` / `[Output1]`: `Name`, `Range=[lo hi]`, `NumMFs`, `MFj='name':'type',[params]`
//!   with `trimf [a b c]`, `trapmf [a b c d]`, `gaussmf [sigma mean]` and, for the output only,
//!   `constant [c]`. The output's term order is the MF order.
//! - `[Rules]`: `i1 … iN, o (weight) : connective`, 1-based MF indices (written `1.000` by
//!   some tools), 0 = the input is not in the rule, a negative index = NOT, connective 1 = AND,
//!   2 = OR. A rule without any antecedent (all zeros) is always true (`is any`).
//!
//! Anything else is an [`Error::Config`] whose field is the line (`line 12`) and whose reason
//! says what was expected.
//!
//! # Examples
//! ```
//! let text = "[System]\nName='e'\nType='mamdani'\nNumInputs=1\nNumOutputs=1\nNumRules=1\n\
//!             [Input1]\nName='A'\nRange=[0 1]\nNumMFs=1\nMF1='L':'trimf',[0 0 1]\n\
//!             [Output1]\nName='Y'\nRange=[0 1]\nNumMFs=1\nMF1='P':'constant',[0.5]\n\
//!             [Rules]\n1, 1 (1) : 1\n";
//! let engine = fuzzynav_core::fis::from_fis(text).unwrap();
//! assert_eq!(engine.evaluate(&[0.25]).unwrap().term_degrees, vec![0.75]);
//! ```

use crate::error::{Error, Result};
use crate::fuzzy::{Defuzzifier, Engine, Expr, OutputVariable, Rule, RuleBlock, SNorm, Shape, TNorm, Term, Variable};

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

/// An `[InputK]` or `[OutputK]` section as read.
struct RawVar {
    line: usize,
    header: String,
    name: Option<String>,
    range: Option<(f64, f64)>,
    num_mfs: Option<(usize, usize)>,
    terms: Vec<Term>,
}

impl RawVar {
    fn new(line: usize, header: &str) -> Self {
        RawVar { line, header: header.to_string(), name: None, range: None, num_mfs: None, terms: Vec::new() }
    }

    fn finish(self) -> Result<Variable> {
        let name = self.name.ok_or_else(|| at(self.line, &self.header, "expected a `Name=` in the section"))?;
        let (min, max) = self.range.ok_or_else(|| at(self.line, &self.header, "expected a `Range=` in the section"))?;
        if let Some((line, n)) = self.num_mfs {
            if n != self.terms.len() {
                return Err(at(line, &n.to_string(), format!("NumMFs, but {} MFs follow", self.terms.len())));
            }
        }
        Ok(Variable::new(name, min, max, self.terms))
    }
}

enum Section {
    None,
    System,
    Input,
    Output,
    Rules,
}

/// The `[System]` keys as read, with the line of each count (for mismatch errors).
struct System {
    name: String,
    sugeno: bool,
    num_inputs: Option<(usize, usize)>,
    num_outputs: Option<(usize, usize)>,
    num_rules: Option<(usize, usize)>,
    and: TNorm,
    or: SNorm,
    implication: Option<TNorm>,
    aggregation: SNorm,
    defuzzifier: Option<Defuzzifier>,
    defuzz_line: Option<(usize, String)>,
}

/// Parses `.fis` text into an engine with exactly one output variable.
pub fn from_fis(text: &str) -> Result<Engine> {
    let mut sys = System {
        name: String::new(),
        sugeno: false,
        num_inputs: None,
        num_outputs: None,
        num_rules: None,
        and: TNorm::Minimum,
        or: SNorm::Maximum,
        implication: Some(TNorm::Minimum),
        aggregation: SNorm::Maximum,
        defuzzifier: Some(Defuzzifier::Centroid { resolution: 100 }),
        defuzz_line: None,
    };
    let mut seen_system = false;
    let mut inputs: Vec<RawVar> = Vec::new();
    let mut outputs: Vec<RawVar> = Vec::new();
    let mut rules: Vec<(usize, String)> = Vec::new();
    let mut section = Section::None;
    for (i, raw_line) in text.lines().enumerate() {
        let line = i + 1;
        let content = raw_line.trim();
        if content.is_empty() || content.starts_with('#') || content.starts_with('%') {
            continue;
        }
        if content.starts_with('[') && content.ends_with(']') {
            let header = &content[1..content.len() - 1];
            section = if header == "System" {
                if seen_system {
                    return Err(at(line, content, "expected one [System] section"));
                }
                seen_system = true;
                Section::System
            } else if header == "Rules" {
                Section::Rules
            } else if let Some(k) = header.strip_prefix("Input") {
                if k.parse::<usize>().ok() != Some(inputs.len() + 1) {
                    return Err(at(line, content, format!("expected [Input{}]", inputs.len() + 1)));
                }
                inputs.push(RawVar::new(line, content));
                Section::Input
            } else if let Some(k) = header.strip_prefix("Output") {
                if k.parse::<usize>().ok() != Some(outputs.len() + 1) {
                    return Err(at(line, content, format!("expected [Output{}]", outputs.len() + 1)));
                }
                outputs.push(RawVar::new(line, content));
                Section::Output
            } else {
                return Err(at(line, content, "expected [System], [InputK], [OutputK] or [Rules]"));
            };
            continue;
        }
        match section {
            Section::None => return Err(at(line, content, "expected a section header such as [System]")),
            Section::Rules => rules.push((line, content.to_string())),
            Section::System => {
                let (key, value) = key_value(line, content)?;
                system_key(&mut sys, line, key, value)?;
            }
            Section::Input | Section::Output => {
                let is_output = matches!(section, Section::Output);
                let var = if is_output { outputs.last_mut() } else { inputs.last_mut() };
                let Some(var) = var else { return Err(at(line, content, "no variable section open")) };
                let (key, value) = key_value(line, content)?;
                variable_key(var, line, key, value, is_output)?;
            }
        }
    }
    let last = text.lines().count().max(1);
    if !seen_system {
        return Err(at(last, "end of text", "expected a [System] section"));
    }
    if let Some((line, n)) = sys.num_inputs {
        if n != inputs.len() {
            return Err(at(line, &n.to_string(), format!("NumInputs, but {} [InputK] sections follow", inputs.len())));
        }
    }
    if let Some((line, n)) = sys.num_outputs {
        if n != outputs.len() {
            return Err(at(
                line,
                &n.to_string(),
                format!("NumOutputs, but {} [OutputK] sections follow", outputs.len()),
            ));
        }
    }
    match outputs.len() {
        1 => {}
        0 => return Err(at(last, "end of text", "expected one [Output1] section, found none")),
        _ => return Err(at(outputs[1].line, &outputs[1].header, "expected exactly one output (MISO engine)")),
    }
    if let Some((line, n)) = sys.num_rules {
        if n != rules.len() {
            return Err(at(line, &n.to_string(), format!("NumRules, but {} rules follow", rules.len())));
        }
    }
    let out_raw = outputs.remove(0);
    if sys.sugeno {
        if let Some(t) = out_raw.terms.iter().find(|t| !matches!(t.shape, Shape::Constant { .. })) {
            return Err(at(
                out_raw.line,
                &t.name,
                "expected only `constant` output MFs in a sugeno system (zero-order Sugeno)",
            ));
        }
    }
    let out_var = out_raw.finish()?;
    let inputs = inputs.into_iter().map(RawVar::finish).collect::<Result<Vec<_>>>()?;
    if let (Some((line, value)), Some(Defuzzifier::WeightedAverage)) = (&sys.defuzz_line, sys.defuzzifier) {
        if let Some(t) = out_var.terms.iter().find(|t| !matches!(t.shape, Shape::Constant { .. })) {
            return Err(at(*line, value, format!("wtaver needs `constant` output MFs ({} is not)", t.name)));
        }
    }
    let mut output = OutputVariable::new(out_var.name.clone(), out_var.min, out_var.max, Vec::new());
    output.variable = out_var;
    output.aggregation = sys.aggregation;
    output.defuzzifier = sys.defuzzifier;
    let parsed = rules
        .iter()
        .map(|(line, text)| rule(*line, text, &inputs, output.variable.terms.len()))
        .collect::<Result<Vec<_>>>()?;
    let mut block = RuleBlock::new("rules", Vec::new());
    block.conjunction = sys.and;
    block.disjunction = sys.or;
    block.implication = if sys.sugeno { None } else { sys.implication };
    block.rules = parsed;
    Engine::new(sys.name, inputs, output, vec![block])
}

/// `Key=Value`, both trimmed.
fn key_value(line: usize, content: &str) -> Result<(&str, &str)> {
    let Some((key, value)) = content.split_once('=') else {
        return Err(at(line, content, "expected `Key=Value`"));
    };
    Ok((key.trim(), value.trim()))
}

/// A single-quoted string `'...'`.
fn quoted(line: usize, value: &str) -> Result<String> {
    let inner = value.strip_prefix('\'').and_then(|v| v.strip_suffix('\''));
    match inner {
        Some(s) if !s.contains('\'') => Ok(s.to_string()),
        _ => Err(at(line, value, "expected a string in single quotes")),
    }
}

/// A name in single quotes, not empty.
fn name(line: usize, value: &str) -> Result<String> {
    let s = quoted(line, value)?;
    if s.trim().is_empty() {
        return Err(at(line, value, "expected a non-empty name"));
    }
    Ok(s)
}

fn number(line: usize, value: &str) -> Result<f64> {
    value.trim().parse::<f64>().map_err(|_| at(line, value, "expected a number"))
}

fn count(line: usize, value: &str) -> Result<(usize, usize)> {
    value.parse::<usize>().map(|n| (line, n)).map_err(|_| at(line, value, "expected a non-negative integer"))
}

/// `[p1 p2 ...]`, separated by spaces or commas.
fn vector(line: usize, value: &str) -> Result<Vec<f64>> {
    let Some(inner) = value.strip_prefix('[').and_then(|v| v.strip_suffix(']')) else {
        return Err(at(line, value, "expected `[numbers]`"));
    };
    inner.split(|c: char| c.is_whitespace() || c == ',').filter(|s| !s.is_empty()).map(|s| number(line, s)).collect()
}

fn system_key(sys: &mut System, line: usize, key: &str, value: &str) -> Result<()> {
    match key {
        "Name" => sys.name = quoted(line, value)?,
        "Type" => match quoted(line, value)?.as_str() {
            "mamdani" => sys.sugeno = false,
            "sugeno" => sys.sugeno = true,
            _ => return Err(at(line, value, "expected Type='mamdani' or 'sugeno' (constant outputs only)")),
        },
        "Version" => {}
        "NumInputs" => sys.num_inputs = Some(count(line, value)?),
        "NumOutputs" => sys.num_outputs = Some(count(line, value)?),
        "NumRules" => sys.num_rules = Some(count(line, value)?),
        "AndMethod" => {
            sys.and =
                tnorm(&quoted(line, value)?).ok_or_else(|| at(line, value, "expected AndMethod 'min' or 'prod'"))?
        }
        "OrMethod" => {
            sys.or =
                snorm(&quoted(line, value)?).ok_or_else(|| at(line, value, "expected OrMethod 'max' or 'probor'"))?
        }
        "ImpMethod" => {
            sys.implication = Some(
                tnorm(&quoted(line, value)?).ok_or_else(|| at(line, value, "expected ImpMethod 'min' or 'prod'"))?,
            )
        }
        "AggMethod" => {
            sys.aggregation =
                snorm(&quoted(line, value)?).ok_or_else(|| at(line, value, "expected AggMethod 'max' or 'probor'"))?
        }
        "DefuzzMethod" => {
            sys.defuzzifier = match quoted(line, value)?.as_str() {
                "centroid" => Some(Defuzzifier::Centroid { resolution: 100 }),
                "mom" => Some(Defuzzifier::MeanOfMaximum { resolution: 100 }),
                "wtaver" => Some(Defuzzifier::WeightedAverage),
                "bisector" | "som" | "lom" | "wtsum" => None,
                _ => {
                    return Err(at(
                        line,
                        value,
                        "expected DefuzzMethod 'centroid', 'bisector', 'mom', 'som', 'lom', 'wtaver' or 'wtsum'",
                    ))
                }
            };
            sys.defuzz_line = Some((line, value.to_string()));
        }
        _ => {
            return Err(at(
                line,
                key,
                "expected one of Name, Type, Version, NumInputs, NumOutputs, NumRules, AndMethod, OrMethod, \
                 ImpMethod, AggMethod, DefuzzMethod in [System]",
            ))
        }
    }
    Ok(())
}

fn tnorm(value: &str) -> Option<TNorm> {
    match value {
        "min" => Some(TNorm::Minimum),
        "prod" => Some(TNorm::AlgebraicProduct),
        _ => None,
    }
}

fn snorm(value: &str) -> Option<SNorm> {
    match value {
        "max" => Some(SNorm::Maximum),
        "probor" => Some(SNorm::AlgebraicSum),
        _ => None,
    }
}

fn variable_key(var: &mut RawVar, line: usize, key: &str, value: &str, is_output: bool) -> Result<()> {
    match key {
        "Name" => var.name = Some(name(line, value)?),
        "Range" => match vector(line, value)?[..] {
            [lo, hi] => var.range = Some((lo, hi)),
            _ => return Err(at(line, value, "expected `Range=[min max]`")),
        },
        "NumMFs" => var.num_mfs = Some(count(line, value)?),
        _ if key.starts_with("MF") => {
            let k = var.terms.len() + 1;
            if key[2..].parse::<usize>().ok() != Some(k) {
                return Err(at(line, key, format!("expected MF{k} (MFs in order)")));
            }
            var.terms.push(membership(line, value, is_output)?);
        }
        _ => return Err(at(line, key, format!("expected one of Name, Range, NumMFs, MFk in {}", var.header))),
    }
    Ok(())
}

/// `'name':'type',[params]`.
fn membership(line: usize, value: &str, is_output: bool) -> Result<Term> {
    let expected = "expected `MFk='name':'type',[params]`";
    // The label is quoted first, so it may hold `:` or `,`.
    let close = value.strip_prefix('\'').and_then(|v| v.find('\'')).map(|i| i + 2);
    let Some(close) = close else { return Err(at(line, value, expected)) };
    let (label, rest) = value.split_at(close);
    let Some(rest) = rest.trim_start().strip_prefix(':') else { return Err(at(line, value, expected)) };
    let Some((kind, params)) = rest.split_once(',') else { return Err(at(line, value, expected)) };
    let label = name(line, label.trim())?;
    let kind = quoted(line, kind.trim())?;
    let p = vector(line, params.trim())?;
    let arity = match kind.as_str() {
        "trimf" => 3,
        "trapmf" => 4,
        "gaussmf" => 2,
        "constant" if is_output => 1,
        "constant" => return Err(at(line, &kind, "expected an input MF type: trimf, trapmf or gaussmf")),
        _ => {
            let outputs = if is_output { ", constant" } else { "" };
            return Err(at(line, &kind, format!("expected an MF type: trimf, trapmf, gaussmf{outputs}")));
        }
    };
    if p.len() != arity {
        return Err(at(line, params.trim(), format!("expected {kind} with {arity} parameters")));
    }
    let shape = match kind.as_str() {
        "trimf" => Shape::Triangle { a: p[0], b: p[1], c: p[2] },
        "trapmf" => Shape::Trapezoid { a: p[0], b: p[1], c: p[2], d: p[3] },
        // MATLAB's gaussmf is [sigma mean].
        "gaussmf" => Shape::Gaussian { mean: p[1], sigma: p[0] },
        _ => Shape::Constant { value: p[0] },
    };
    shape.validate(&format!("line {line}"))?;
    Ok(Term::new(label, shape))
}

/// An MF index written as a float (`2.000`), integral, within `limit` in magnitude.
fn index(line: usize, token: &str, limit: usize, what: &str) -> Result<i64> {
    let v = number(line, token)?;
    if v.fract() != 0.0 {
        return Err(at(line, token, format!("expected an integer {what} index (hedges are not supported)")));
    }
    if v.abs() > limit as f64 {
        return Err(at(line, token, format!("expected a {what} index within ±{limit}")));
    }
    Ok(v as i64)
}

/// `i1 ... iN, o (weight) : connective`.
fn rule(line: usize, text: &str, inputs: &[Variable], n_out_terms: usize) -> Result<Rule> {
    let expected = "expected `i1 ... iN, o (weight) : connective`";
    let Some((body, conn)) = text.rsplit_once(':') else { return Err(at(line, text, expected)) };
    let c = number(line, conn)?;
    if c != 1.0 && c != 2.0 {
        return Err(at(line, conn.trim(), "expected connective 1 (AND) or 2 (OR)"));
    }
    let conjunction = c == 1.0;
    let Some((head, weight)) = body.split_once('(') else { return Err(at(line, text, expected)) };
    let Some(weight) = weight.trim().strip_suffix(')') else { return Err(at(line, text, expected)) };
    let weight_value = number(line, weight)?;
    if !(0.0..=1.0).contains(&weight_value) {
        return Err(at(line, weight.trim(), "expected a weight in [0, 1]"));
    }
    let Some((ants, cons)) = head.split_once(',') else { return Err(at(line, text, expected)) };
    let ants: Vec<&str> = ants.split_whitespace().collect();
    if ants.len() != inputs.len() {
        return Err(at(line, text, format!("expected {} antecedent indices, one per input", inputs.len())));
    }
    let cons: Vec<&str> = cons.split_whitespace().collect();
    let [out] = cons[..] else {
        return Err(at(line, text, "expected one consequent index (one output)"));
    };
    let o = index(line, out, n_out_terms, "output MF")?;
    if o <= 0 {
        return Err(at(line, out, format!("expected an output MF index in 1..={n_out_terms} (no NOT, not 0)")));
    }
    let mut antecedent: Option<Expr> = None;
    for (var, tok) in ants.iter().enumerate() {
        let k = index(line, tok, inputs[var].terms.len(), &format!("{} MF", inputs[var].name))?;
        if k == 0 {
            continue;
        }
        let is = Expr::Is { var, term: k.unsigned_abs() as usize - 1, negated: k < 0 };
        antecedent = Some(match antecedent {
            None => is,
            Some(left) if conjunction => Expr::And(Box::new(left), Box::new(is)),
            Some(left) => Expr::Or(Box::new(left), Box::new(is)),
        });
    }
    let antecedent = match antecedent {
        Some(e) => e,
        None if !inputs.is_empty() => Expr::Any { var: 0 },
        None => return Err(at(line, text, "expected an engine with at least one input")),
    };
    Ok(Rule::new(antecedent, vec![o as usize - 1], weight_value))
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::fll::from_fll;
    use crate::fll::tests::{matrix, reference};

    #[test]
    fn fis_peer_check_reproduces_the_reference_and_the_fll_engine() {
        let json = reference("peer-check-expected.json");
        let engine = from_fis(&reference("peer-check.fis")).unwrap();
        let fll = from_fll(&reference("peer-check.fll")).unwrap();
        let inputs: Vec<Vec<f64>> = [matrix(&json, "random"), matrix(&json, "edge")].concat();
        let rules = matrix(&json, "rule_strengths");
        let terms = matrix(&json, "term_strengths");
        assert_eq!((inputs.len(), rules.len(), terms.len()), (28, 28, 28));
        let names: Vec<&str> = engine.output().variable.terms.iter().map(|t| t.name.as_str()).collect();
        assert_eq!(names, ["PT", "OA", "RP", "LO"]);
        assert_eq!(engine.name, "fuzzynav");
        assert_eq!(engine.output().defuzzifier, Some(Defuzzifier::WeightedAverage));
        assert_eq!(engine.blocks()[0].implication, None);
        for (i, x) in inputs.iter().enumerate() {
            let e = engine.evaluate(x).unwrap();
            assert_eq!((e.rule_strengths.len(), e.term_degrees.len()), (rules[i].len(), terms[i].len()));
            for (got, want) in e.rule_strengths.iter().zip(&rules[i]) {
                assert!((got - want).abs() <= 1e-12, "input {i}: rule {got} vs {want}");
            }
            for (got, want) in e.term_degrees.iter().zip(&terms[i]) {
                assert!((got - want).abs() <= 1e-12, "input {i}: term {got} vs {want}");
            }
            assert_eq!(e, fll.evaluate(x).unwrap(), "input {i}");
            assert_eq!(
                engine.defuzzify(&e.term_degrees).unwrap().to_bits(),
                fll.defuzzify(&e.term_degrees).unwrap().to_bits()
            );
        }
        // Same variables and terms as the FLL file (descriptions aside).
        for (a, b) in engine.inputs().iter().zip(fll.inputs()) {
            assert_eq!((&a.name, a.min, a.max, &a.terms), (&b.name, b.min, b.max, &b.terms));
        }
    }

    const SMALL: &str = "[System]\nName='s'\nType='mamdani'\nNumInputs=2\nNumOutputs=1\nNumRules=2\n\
        AndMethod='prod'\nOrMethod='probor'\nImpMethod='prod'\nAggMethod='probor'\nDefuzzMethod='mom'\n\n\
        [Input1]\nName='A'\nRange=[0 1]\nNumMFs=2\nMF1='lo':'trapmf',[0 0 0.2 0.8]\nMF2='hi':'gaussmf',[0.25 1]\n\n\
        [Input2]\nName='B'\nRange=[0 1]\nNumMFs=1\nMF1='mid':'trimf',[0 0.5 1]\n\n\
        [Output1]\nName='Y'\nRange=[0 1]\nNumMFs=2\nMF1='p':'trimf',[0 0 0.5]\nMF2='q':'trimf',[0.5 1 1]\n\n\
        [Rules]\n1 -1, 2 (0.5) : 2\n-2 0, 1 (1) : 1\n";

    #[test]
    fn operators_negation_weights_and_gaussmf_order() {
        let engine = from_fis(SMALL).unwrap();
        let b = &engine.blocks()[0];
        assert_eq!(
            (b.conjunction, b.disjunction, b.implication),
            (TNorm::AlgebraicProduct, SNorm::AlgebraicSum, Some(TNorm::AlgebraicProduct))
        );
        assert_eq!(engine.output().aggregation, SNorm::AlgebraicSum);
        assert_eq!(engine.output().defuzzifier, Some(Defuzzifier::MeanOfMaximum { resolution: 100 }));
        assert_eq!(engine.inputs()[0].terms[1].shape, Shape::Gaussian { mean: 1.0, sigma: 0.25 });
        let is = |var, term, negated| Box::new(Expr::Is { var, term, negated });
        assert_eq!(b.rules[0], Rule::new(Expr::Or(is(0, 0, false), is(1, 0, true)), vec![1], 0.5));
        assert_eq!(b.rules[1], Rule::new(Expr::Is { var: 0, term: 1, negated: true }, vec![0], 1.0));
        let x = [0.5, 0.25];
        let e = engine.evaluate(&x).unwrap();
        let lo = 0.5f64; // (0.8 - 0.5) / 0.6
        let not_mid = 0.5; // 1 - 0.5
        assert!((e.rule_strengths[0] - 0.5 * (lo + not_mid - lo * not_mid)).abs() < 1e-15);
        let hi = (-(0.5f64 * 0.5) / (2.0 * 0.25 * 0.25)).exp();
        assert!((e.rule_strengths[1] - (1.0 - hi)).abs() < 1e-15);
        // An all-zero antecedent is always true.
        let always = SMALL.replace("-2 0, 1 (1) : 1", "0 0, 1 (0.5) : 1");
        let e = from_fis(&always).unwrap().evaluate(&x).unwrap();
        assert_eq!(e.rule_strengths[1], 0.5);
    }

    #[test]
    fn malformed_text_names_the_line_and_what_was_expected() {
        let fis = reference("peer-check.fis");
        let err = |text: &str| from_fis(text).unwrap_err().to_string();
        let e = err(&fis.replacen("MF2='L':'trimf',[0.100 0.300 0.500]", "MF2='L':'trimf',[0.100 0.300]", 1));
        assert!(e.starts_with("line 21 = [0.100 0.300]: expected trimf with 3 parameters"), "{e}");
        let e = err(&fis.replacen("Type='sugeno'", "Type='tsukamoto'", 1));
        assert!(e.starts_with("line 5 = 'tsukamoto': expected Type="), "{e}");
        let e = err(&fis.replacen("MF1='PT':'constant',[0.200]", "MF1='PT':'linear',[0 0 0 0 0 0.2]", 1));
        assert!(e.contains("expected an MF type"), "{e}");
        let e = err(&fis.replacen("AndMethod='min'", "AndMethod='einstein'", 1));
        assert!(e.starts_with("line 10 = ") && e.contains("expected AndMethod 'min' or 'prod'"), "{e}");
        let e = err(&fis.replacen("1.000 4.000 0.000 0.000 0.000 , 2.000 (1.000) : 1", "1 4 0 0, 2 (1) : 1", 1));
        assert!(e.contains("expected 5 antecedent indices"), "{e}");
        let e = err(&fis.replacen("1.000 4.000 0.000 0.000 0.000 , 2.000", "1.000 9.000 0.000 0.000 0.000 , 2.000", 1));
        assert!(e.contains("= 9.000: expected a SI MF index within ±5"), "{e}");
        let e = err(&fis.replacen("1.000 4.000 0.000 0.000 0.000 , 2.000 (1.000) : 1", "1 4 0 0 0 , 2 (1) : 3", 1));
        assert!(e.contains("expected connective 1 (AND) or 2 (OR)"), "{e}");
        let e = err(&fis.replacen("1.000 4.000 0.000 0.000 0.000 , 2.000 (1.000)", "1 4 0 0 0 , 2 (1.5)", 1));
        assert!(e.contains("expected a weight in [0, 1]"), "{e}");
        let e = err(&fis.replacen("NumRules=7", "NumRules=8", 1));
        assert!(e.starts_with("line 9 = 8: NumRules, but 7 rules follow"), "{e}");
        let e = err(&fis.replacen("NumMFs=4", "NumMFs=5", 1));
        assert!(e.contains("NumMFs, but 4 MFs follow"), "{e}");
        let e = err(&fis.replacen("[Input2]", "[Input3]", 1));
        assert!(e.contains("expected [Input2]"), "{e}");
        let odd = from_fis(&SMALL.replace("MF1='p':", "MF1='p: a, b':")).unwrap();
        assert_eq!(odd.output().variable.terms[0].name, "p: a, b");
        let e = err(&SMALL.replace("MF1='p':'trimf'", "MF1='p' 'trimf'"));
        assert!(e.contains("expected `MFk='name':'type',[params]`"), "{e}");
        let e = err("[System]\nName='e'\nbogus\n");
        assert!(e.starts_with("line 3 = bogus: expected `Key=Value`"), "{e}");
        let e = err("Name='e'\n");
        assert!(e.starts_with("line 1 = "), "{e}");
        let e = err(&SMALL.replace("MF1='mid':'trimf',[0 0.5 1]", "MF1='mid':'trimf',[0 1 0.5]"));
        assert!(e.contains("non-decreasing"), "{e}");
        let e = err(&SMALL.replace("Type='mamdani'", "Type='sugeno'"));
        assert!(e.contains("expected only `constant` output MFs in a sugeno system"), "{e}");
    }
}
