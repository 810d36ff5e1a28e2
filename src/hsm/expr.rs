//! The expression language of guards, assignments and computed values: `evalexpr`.
//!
//! Why `evalexpr` (13): it is maintained, pure Rust, has no I/O, loops or host access (an
//! expression can only read the variables and call the functions the interpreter hands it,
//! and always terminates), it parses once into a tree that evaluates without allocation for
//! the common cases, and its syntax (`a + 1 >= b && !done`) is what chart authors expect.
//! Scripting engines (rhai, mlua) are larger and let authors write loops, which a guard
//! evaluated inside a run-to-completion step must not have.
//!
//! On top of it: single-quoted strings (`In('grasp')`, as in SCXML's ECMAScript charts) are
//! read as double-quoted ones; `In(ID)` is true when state ID is active; `event.name` and
//! `event.data` (and `event.data.FIELD` for an object payload) are the current event.

use super::diagnostic::Pos;
use super::skill_catalogue::FieldType;
use evalexpr::{Context, DefaultNumericTypes, EvalexprError, EvalexprResult, Node};
use std::collections::HashMap;
use std::sync::Arc;
type EvalexprResultValue<N> = EvalexprResult<evalexpr::Value<N>, N>;

pub type Value = evalexpr::Value<DefaultNumericTypes>;

/// FNV-1a: variable names are short and not attacker-chosen keys of a long-lived server map,
/// and SipHash's cost showed up in every guard and assignment.
#[derive(Default, Clone, Copy)]
pub struct Fnv(u64);
impl std::hash::Hasher for Fnv {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        let mut h = if self.0 == 0 { 0xcbf2_9ce4_8422_2325 } else { self.0 };
        for b in bytes {
            h ^= u64::from(*b);
            h = h.wrapping_mul(0x100_0000_01b3);
        }
        self.0 = h;
    }
}

/// Variables by name.
pub type Vars = HashMap<String, Value, std::hash::BuildHasherDefault<Fnv>>;

/// A parsed expression together with its source text and position.
#[derive(Clone, Debug)]
pub struct Expr {
    pub source: String,
    pub pos: Pos,
    node: Arc<Node<DefaultNumericTypes>>,
    fast: Option<Arc<Fast>>,
}

#[derive(Debug, Clone, Copy)]
enum FastOp {
    Add,
    Sub,
    Mul,
    Eq,
    Neq,
    Lt,
    Leq,
    Gt,
    Geq,
}

/// `VAR OP CONST` on numbers, the commonest guard and counter shape, evaluated without
/// evalexpr's per-node argument vectors. Anything else (or an overflow) takes the full path,
/// so results are evalexpr's.
#[derive(Debug)]
struct Fast {
    var: String,
    op: FastOp,
    constant: Value,
}

impl Fast {
    fn from_node(node: &Node<DefaultNumericTypes>) -> Option<Fast> {
        use evalexpr::Operator as O;
        let n = match node.operator() {
            O::RootNode if node.children().len() == 1 => &node.children()[0],
            _ => return None,
        };
        let op = match n.operator() {
            O::Add => FastOp::Add,
            O::Sub => FastOp::Sub,
            O::Mul => FastOp::Mul,
            O::Eq => FastOp::Eq,
            O::Neq => FastOp::Neq,
            O::Lt => FastOp::Lt,
            O::Leq => FastOp::Leq,
            O::Gt => FastOp::Gt,
            O::Geq => FastOp::Geq,
            _ => return None,
        };
        let [a, b] = n.children() else { return None };
        match (a.operator(), b.operator()) {
            (
                O::VariableIdentifierRead { identifier },
                O::Const { value: c @ (Value::Int(_) | Value::Float(_)) },
            ) => Some(Fast { var: identifier.clone(), op, constant: c.clone() }),
            _ => None,
        }
    }

    fn eval(&self, scope: &Scope<'_>) -> Option<Value> {
        let x = scope.get_value(&self.var)?;
        if let (Value::Int(a), Value::Int(b)) = (x, &self.constant) {
            let (a, b) = (*a, *b);
            return Some(match self.op {
                FastOp::Add => Value::Int(a.checked_add(b)?),
                FastOp::Sub => Value::Int(a.checked_sub(b)?),
                FastOp::Mul => Value::Int(a.checked_mul(b)?),
                FastOp::Eq => Value::Boolean(a == b),
                FastOp::Neq => Value::Boolean(a != b),
                FastOp::Lt => Value::Boolean(a < b),
                FastOp::Leq => Value::Boolean(a <= b),
                FastOp::Gt => Value::Boolean(a > b),
                FastOp::Geq => Value::Boolean(a >= b),
            });
        }
        let num = |v: &Value| match v {
            Value::Int(i) => Some(*i as f64),
            Value::Float(f) => Some(*f),
            _ => None,
        };
        let (a, b) = (num(x)?, num(&self.constant)?);
        Some(match self.op {
            FastOp::Add => Value::Float(a + b),
            FastOp::Sub => Value::Float(a - b),
            FastOp::Mul => Value::Float(a * b),
            // evalexpr compares Int/Float mixes as numbers; equality of mixed types is false.
            FastOp::Eq | FastOp::Neq => return None,
            FastOp::Lt => Value::Boolean(a < b),
            FastOp::Leq => Value::Boolean(a <= b),
            FastOp::Gt => Value::Boolean(a > b),
            FastOp::Geq => Value::Boolean(a >= b),
        })
    }
}

impl Expr {
    /// Parses `source`; the error is evalexpr's message.
    pub fn parse(source: &str, pos: Pos) -> Result<Expr, String> {
        let text = normalise_quotes(source);
        let mut depth = 0usize;
        for c in text.chars() {
            match c {
                '(' => depth += 1,
                ')' => depth = depth.saturating_sub(1),
                _ => {}
            }
            if depth > 32 {
                return Err("parentheses nested deeper than 32 levels".into());
            }
        }
        if text.len() > 4096 {
            return Err("expression longer than 4096 characters".into());
        }
        let node = evalexpr::build_operator_tree::<DefaultNumericTypes>(&text).map_err(|e| e.to_string())?;
        if text.trim().is_empty() {
            return Err("empty expression".into());
        }
        check_shape(&node)?;
        Ok(Expr {
            source: source.to_string(),
            pos,
            fast: Fast::from_node(&node).map(Arc::new),
            node: Arc::new(node),
        })
    }

    /// Variables the expression reads (for the checker).
    pub fn variables(&self) -> Vec<String> {
        self.node.iter_variable_identifiers().map(|s| s.to_string()).collect()
    }

    /// Names of the functions it calls (for the checker).
    pub fn functions(&self) -> Vec<String> {
        self.node.iter_function_identifiers().map(|s| s.to_string()).collect()
    }

    /// Constant string arguments of `In(...)` calls, for checking state names.
    pub fn in_arguments(&self) -> Vec<String> {
        let mut out = Vec::new();
        let text = normalise_quotes(&self.source);
        let mut rest = text.as_str();
        while let Some(i) = rest.find("In(") {
            let before_ok =
                i == 0 || !rest.as_bytes()[i - 1].is_ascii_alphanumeric() && rest.as_bytes()[i - 1] != b'_';
            rest = &rest[i + 3..];
            if !before_ok {
                continue;
            }
            let arg = rest.trim_start();
            if let Some(s) = arg.strip_prefix('"') {
                if let Some(end) = s.find('"') {
                    out.push(s[..end].to_string());
                }
            }
        }
        out
    }

    /// The type the expression evaluates to, where it can be told without running it (`Any`
    /// where it cannot). `var` gives a variable's type.
    pub fn static_type(&self, var: &dyn Fn(&str) -> FieldType) -> FieldType {
        static_type(&self.node, var)
    }

    pub fn eval(&self, scope: &Scope<'_>) -> EvalexprResultValue<DefaultNumericTypes> {
        if let Some(v) = self.fast.as_ref().and_then(|f| f.eval(scope)) {
            return Ok(v);
        }
        self.node.eval_with_context(scope)
    }

    pub fn eval_bool(&self, scope: &Scope<'_>) -> Result<bool, String> {
        match self.eval(scope) {
            Ok(Value::Boolean(b)) => Ok(b),
            Ok(v) => {
                Err(format!("guard `{}` gave {} instead of true or false", self.source, value_to_json(&v)))
            }
            Err(e) => Err(format!("`{}`: {e}", self.source)),
        }
    }
}

/// The JSON type of a value (`Any` for null).
pub fn json_type(v: &serde_json::Value) -> FieldType {
    match v {
        serde_json::Value::Null => FieldType::Any,
        serde_json::Value::Bool(_) => FieldType::Boolean,
        serde_json::Value::Number(n) if n.is_i64() || n.is_u64() => FieldType::Integer,
        serde_json::Value::Number(_) => FieldType::Number,
        serde_json::Value::String(_) => FieldType::String,
        serde_json::Value::Array(_) => FieldType::Array,
        serde_json::Value::Object(_) => FieldType::Object,
    }
}

/// evalexpr's typing: integers stay integers under `+ - * / %` and become floats with a float
/// operand; `+` of strings concatenates; `^` gives a float; comparisons and logic give booleans.
fn static_type(node: &Node<DefaultNumericTypes>, var: &dyn Fn(&str) -> FieldType) -> FieldType {
    use evalexpr::Operator as O;
    use FieldType as T;
    let child = |i: usize| node.children().get(i).map_or(T::Any, |c| static_type(c, var));
    match node.operator() {
        O::RootNode if node.children().len() == 1 => child(0),
        O::Const { value } => match value {
            Value::Int(_) => T::Integer,
            Value::Float(_) => T::Number,
            Value::String(_) => T::String,
            Value::Boolean(_) => T::Boolean,
            Value::Tuple(_) => T::Array,
            Value::Empty => T::Any,
        },
        O::VariableIdentifierRead { identifier } => var(identifier),
        O::Add | O::Sub | O::Mul | O::Div | O::Mod => match (child(0), child(1)) {
            (T::Integer, T::Integer) => T::Integer,
            (T::String, T::String) if matches!(node.operator(), O::Add) => T::String,
            (T::Integer | T::Number, T::Integer | T::Number) => T::Number,
            _ => T::Any,
        },
        O::Exp => T::Number,
        O::Neg => match child(0) {
            t @ (T::Integer | T::Number) => t,
            _ => T::Any,
        },
        O::Eq | O::Neq | O::Gt | O::Lt | O::Geq | O::Leq | O::And | O::Or | O::Not => T::Boolean,
        O::Tuple => T::Array,
        _ => T::Any,
    }
}

/// evalexpr builds trees with missing operands (`n >`) and allows assignment; both are
/// rejected here so that the checker reports them before the chart runs.
fn check_shape(node: &Node<DefaultNumericTypes>) -> Result<(), String> {
    use evalexpr::Operator as O;
    for n in node.iter() {
        let (want, name) = match n.operator() {
            O::Add
            | O::Sub
            | O::Mul
            | O::Div
            | O::Mod
            | O::Exp
            | O::Eq
            | O::Neq
            | O::Gt
            | O::Lt
            | O::Geq
            | O::Leq
            | O::And
            | O::Or => (2, "operator"),
            O::Not | O::Neg => (1, "operator"),
            O::FunctionIdentifier { .. } => (1, "function call"),
            O::Assign
            | O::AddAssign
            | O::SubAssign
            | O::MulAssign
            | O::DivAssign
            | O::ModAssign
            | O::ExpAssign
            | O::AndAssign
            | O::OrAssign
            | O::Chain => {
                return Err(
                    "assignment and `;` are not allowed in expressions; use an `assign:` action".into()
                )
            }
            _ => continue,
        };
        if n.children().len() != want {
            return Err(format!("`{}` {name} is missing an operand", n.operator()));
        }
    }
    Ok(())
}

/// Rewrites 'single-quoted' strings as "double-quoted" ones, leaving double-quoted text alone.
fn normalise_quotes(src: &str) -> String {
    let mut out = String::with_capacity(src.len());
    let mut in_double = false;
    let mut in_single = false;
    let mut escaped = false;
    for c in src.chars() {
        if escaped {
            out.push(c);
            escaped = false;
            continue;
        }
        match c {
            '\\' if in_double || in_single => {
                out.push(c);
                escaped = true;
            }
            '"' if in_single => out.push_str("\\\""),
            '"' => {
                in_double = !in_double;
                out.push(c);
            }
            '\'' if !in_double => {
                in_single = !in_single;
                out.push('"');
            }
            _ => out.push(c),
        }
    }
    out
}

/// What an expression sees: the context data, the current event and the active states.
pub struct Scope<'a> {
    pub data: &'a Vars,
    pub event: &'a Vars,
    pub in_state: &'a dyn Fn(&str) -> bool,
}

impl Context for Scope<'_> {
    type NumericTypes = DefaultNumericTypes;
    fn get_value(&self, id: &str) -> Option<&Value> {
        if id.starts_with("event.") {
            self.event.get(id)
        } else {
            self.data.get(id)
        }
    }
    fn call_function(&self, id: &str, arg: &Value) -> EvalexprResultValue<DefaultNumericTypes> {
        if id == "In" {
            return match arg {
                Value::String(s) => Ok(Value::Boolean((self.in_state)(s))),
                _ => Err(EvalexprError::CustomMessage(
                    "In() takes a state id as a string, e.g. In('grasp')".into(),
                )),
            };
        }
        Err(EvalexprError::FunctionIdentifierNotFound(id.to_string()))
    }
    fn are_builtin_functions_disabled(&self) -> bool {
        false
    }
    fn set_builtin_functions_disabled(&mut self, d: bool) -> EvalexprResult<(), DefaultNumericTypes> {
        if d {
            Err(EvalexprError::CustomMessage("builtins cannot be disabled".into()))
        } else {
            Ok(())
        }
    }
}

pub fn json_to_value(v: &serde_json::Value) -> Value {
    match v {
        serde_json::Value::Null => Value::Empty,
        serde_json::Value::Bool(b) => Value::Boolean(*b),
        serde_json::Value::Number(n) => match n.as_i64() {
            Some(i) => Value::Int(i),
            None => Value::Float(n.as_f64().unwrap_or(f64::NAN)),
        },
        serde_json::Value::String(s) => Value::String(s.clone()),
        serde_json::Value::Array(a) => Value::Tuple(a.iter().map(json_to_value).collect()),
        // Objects have no evalexpr value; they are reachable through flattened names.
        serde_json::Value::Object(_) => Value::String(v.to_string()),
    }
}

pub fn value_to_json(v: &Value) -> serde_json::Value {
    match v {
        Value::Empty => serde_json::Value::Null,
        Value::Boolean(b) => serde_json::Value::Bool(*b),
        Value::Int(i) => serde_json::Value::from(*i),
        Value::Float(f) => {
            serde_json::Number::from_f64(*f).map(serde_json::Value::Number).unwrap_or(serde_json::Value::Null)
        }
        Value::String(s) => serde_json::Value::String(s.clone()),
        Value::Tuple(t) => serde_json::Value::Array(t.iter().map(value_to_json).collect()),
    }
}

/// Inserts `name` = `v`, and for an object `name.key` = ... recursively.
pub fn flatten_into(name: &str, v: &serde_json::Value, out: &mut Vars) {
    match out.get_mut(name) {
        Some(slot) => *slot = json_to_value(v),
        None => {
            out.insert(name.to_string(), json_to_value(v));
        }
    }
    if let serde_json::Value::Object(m) = v {
        for (k, x) in m {
            flatten_into(&format!("{name}.{k}"), x, out);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scope_eval(src: &str, data: &[(&str, Value)], active: &[&str]) -> Value {
        let data: Vars = data.iter().map(|(k, v)| (k.to_string(), v.clone())).collect();
        let mut ev = Vars::default();
        flatten_into("event.data", &serde_json::json!({"force_n": 2.5, "ok": true}), &mut ev);
        ev.insert("event.name".into(), Value::String("hand.contact".into()));
        let active: Vec<String> = active.iter().map(|s| s.to_string()).collect();
        let f = |s: &str| active.iter().any(|a| a == s);
        let scope = Scope { data: &data, event: &ev, in_state: &f };
        Expr::parse(src, Pos::default()).unwrap().eval(&scope).unwrap()
    }

    #[test]
    fn guards_see_data_event_and_in() {
        assert_eq!(
            scope_eval(
                "turns + 1 >= max_turns",
                &[("turns", Value::Int(5)), ("max_turns", Value::Int(6))],
                &[]
            ),
            Value::Boolean(true)
        );
        assert_eq!(scope_eval("In('grasp') && !In('lift')", &[], &["grasp"]), Value::Boolean(true));
        assert_eq!(scope_eval("event.name == 'hand.contact'", &[], &[]), Value::Boolean(true));
        assert_eq!(scope_eval("event.data.force_n > 2.0 && event.data.ok", &[], &[]), Value::Boolean(true));
    }

    #[test]
    fn fast_path_agrees_with_evalexpr() {
        let vals = [
            Value::Int(3),
            Value::Int(i64::MAX),
            Value::Float(2.5),
            Value::String("s".into()),
            Value::Boolean(true),
        ];
        for src in [
            "n + 1", "n - 2", "n * 3", "n == 3", "n != 3", "n < 3", "n <= 3", "n > 2.5", "n >= 3", "n + 0.5",
            "n == 2.5",
        ] {
            let e = Expr::parse(src, Pos::default()).unwrap();
            assert!(e.fast.is_some(), "{src}");
            for v in &vals {
                let mut data = Vars::default();
                data.insert("n".into(), v.clone());
                let ev = Vars::default();
                let f = |_: &str| false;
                let scope = Scope { data: &data, event: &ev, in_state: &f };
                let full = e.node.eval_with_context(&scope).ok();
                assert_eq!(e.eval(&scope).ok(), full, "{src} with {v:?}");
            }
        }
    }

    #[test]
    fn static_types_follow_evalexpr() {
        use FieldType as T;
        let ty = |src: &str| {
            let var = |v: &str| match v {
                "n" => T::Integer,
                "r" => T::Number,
                "s" => T::String,
                _ => T::Any,
            };
            Expr::parse(src, Pos::default()).unwrap().static_type(&var)
        };
        assert_eq!(ty("n + 1"), T::Integer);
        assert_eq!(ty("n / 2"), T::Integer);
        assert_eq!(ty("r * 2"), T::Number);
        assert_eq!(ty("n + 0.5"), T::Number);
        assert_eq!(ty("s + 'x'"), T::String);
        assert_eq!(ty("n > r && true"), T::Boolean);
        assert_eq!(ty("-r"), T::Number);
        assert_eq!(ty("u + 1"), T::Any);
        assert_eq!(ty("floor(r)"), T::Any);
    }

    #[test]
    fn syntax_errors_are_reported() {
        assert!(Expr::parse("turns +", Pos::default()).is_err());
        assert!(Expr::parse("(a", Pos::default()).is_err());
        assert!(Expr::parse("", Pos::default()).is_err());
    }

    #[test]
    fn in_arguments_are_found() {
        let e = Expr::parse("In('a') || In(\"b\") || xIn(1)", Pos::default()).unwrap();
        assert_eq!(e.in_arguments(), vec!["a".to_string(), "b".to_string()]);
    }
}
