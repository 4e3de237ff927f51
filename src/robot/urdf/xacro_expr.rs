//! The arithmetic inside xacro's `${...}`: numbers, property names, `pi`, `+ - * /`, unary signs
//! and parentheses, evaluated in f64.
//!
//! xacro itself hands the text to Python's `eval`, so anything Python is allowed there; qnav takes
//! only what robot descriptions use for dimensions (`${wheel_separation/2}`, `${-pi/2}`) and names
//! whatever else it meets, so that a user learns why instead of getting a wrong number.

/// How deeply parentheses may nest. Real descriptions nest two or three; the bound keeps the
/// recursive descent below (one call chain per level) far from the end of the stack whatever the
/// file holds.
pub(super) const MAX_PARENS: usize = 64;

const EXPECTED: &str = "expected + - * / and parentheses on numbers, properties and pi";

#[derive(Debug, Clone, Copy, PartialEq)]
enum Token<'e> {
    Num(f64),
    Name(&'e str),
    Op(char),
    Open,
    Close,
}

/// Splits `expr` into tokens, rejecting what qnav does not evaluate with the reason.
fn tokens(expr: &str) -> Result<Vec<Token<'_>>, String> {
    let bytes = expr.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while let Some(&b) = bytes.get(i) {
        let c = char::from(b);
        match c {
            _ if c.is_ascii_whitespace() => i += 1,
            '0'..='9' | '.' => {
                let start = i;
                while bytes.get(i).is_some_and(u8::is_ascii_digit) || bytes.get(i) == Some(&b'.') {
                    i += 1;
                }
                if matches!(bytes.get(i), Some(b'e' | b'E')) {
                    let mut j = i + 1;
                    if matches!(bytes.get(j), Some(b'+' | b'-')) {
                        j += 1;
                    }
                    if bytes.get(j).is_some_and(u8::is_ascii_digit) {
                        i = j;
                        while bytes.get(i).is_some_and(u8::is_ascii_digit) {
                            i += 1;
                        }
                    }
                }
                while bytes
                    .get(i)
                    .is_some_and(|b| b.is_ascii_alphanumeric() || *b == b'_')
                {
                    i += 1;
                }
                let text = &expr[start..i];
                match text.parse::<f64>() {
                    Ok(v) if v.is_finite() => out.push(Token::Num(v)),
                    _ => return Err(format!("`{text}` is not a number")),
                }
            }
            'a'..='z' | 'A'..='Z' | '_' => {
                let start = i;
                while bytes
                    .get(i)
                    .is_some_and(|b| b.is_ascii_alphanumeric() || *b == b'_')
                {
                    i += 1;
                }
                let name = &expr[start..i];
                let next = expr[i..].trim_start().chars().next();
                if next == Some('(') {
                    return Err(format!(
                        "`{name}(...)` calls a function, which is not supported; {EXPECTED}"
                    ));
                }
                if next == Some('.') || next == Some('[') {
                    return Err(format!(
                        "`{name}{}` reads a Python attribute or item, which is not supported; \
                         {EXPECTED}",
                        next.unwrap_or('.')
                    ));
                }
                out.push(Token::Name(name));
            }
            '+' | '-' | '*' | '/' => {
                if bytes.get(i + 1) == Some(&b) && (c == '*' || c == '/') {
                    return Err(format!(
                        "the operator `{c}{c}` is not supported; {EXPECTED}"
                    ));
                }
                out.push(Token::Op(c));
                i += 1;
            }
            '(' => {
                out.push(Token::Open);
                i += 1;
            }
            ')' => {
                out.push(Token::Close);
                i += 1;
            }
            '"' | '\'' => {
                return Err(format!(
                    "string literals and string operations are not supported; {EXPECTED}"
                ));
            }
            _ => {
                let c = expr[i..].chars().next().unwrap_or(c);
                return Err(format!("`{c}` is not supported; {EXPECTED}"));
            }
        }
    }
    Ok(out)
}

struct Parser<'e, 'l> {
    tokens: Vec<Token<'e>>,
    at: usize,
    lookup: &'l dyn Fn(&str) -> Option<&'l str>,
}

impl<'e> Parser<'e, '_> {
    fn peek(&self) -> Option<Token<'e>> {
        self.tokens.get(self.at).copied()
    }

    fn sum(&mut self, depth: usize) -> Result<f64, String> {
        let mut v = self.product(depth)?;
        while let Some(Token::Op(op @ ('+' | '-'))) = self.peek() {
            self.at += 1;
            let r = self.product(depth)?;
            v = if op == '+' { v + r } else { v - r };
        }
        Ok(v)
    }

    fn product(&mut self, depth: usize) -> Result<f64, String> {
        let mut v = self.signed(depth)?;
        while let Some(Token::Op(op @ ('*' | '/'))) = self.peek() {
            self.at += 1;
            let r = self.signed(depth)?;
            if op == '/' && r == 0.0 {
                return Err("division by zero".to_string());
            }
            v = if op == '*' { v * r } else { v / r };
        }
        Ok(v)
    }

    /// Unary signs are counted in a loop, not by recursion, so `- - - ... 1` costs no stack.
    fn signed(&mut self, depth: usize) -> Result<f64, String> {
        let mut negative = false;
        while let Some(Token::Op(op @ ('+' | '-'))) = self.peek() {
            self.at += 1;
            negative ^= op == '-';
        }
        let v = self.atom(depth)?;
        Ok(if negative { -v } else { v })
    }

    fn atom(&mut self, depth: usize) -> Result<f64, String> {
        let token = self.peek();
        self.at += 1;
        match token {
            Some(Token::Num(v)) => Ok(v),
            Some(Token::Name(name)) => self.value_of(name),
            Some(Token::Open) => {
                if depth >= MAX_PARENS {
                    return Err(format!(
                        "parentheses nest deeper than {MAX_PARENS} levels; expected a simpler \
                         expression"
                    ));
                }
                let v = self.sum(depth + 1)?;
                match self.peek() {
                    Some(Token::Close) => {
                        self.at += 1;
                        Ok(v)
                    }
                    _ => Err("a `(` is never closed with `)`".to_string()),
                }
            }
            Some(Token::Close) => Err(format!("unexpected `)`; {EXPECTED}")),
            Some(Token::Op(op)) => Err(format!("unexpected `{op}`; {EXPECTED}")),
            None => Err(format!("the expression ends too early; {EXPECTED}")),
        }
    }

    fn value_of(&self, name: &str) -> Result<f64, String> {
        match (self.lookup)(name) {
            Some(text) => match text.trim().parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(format!(
                    "property `{name}` is \"{text}\", not a number; string operations are not \
                     supported"
                )),
            },
            None if name == "pi" => Ok(std::f64::consts::PI),
            None => Err(format!(
                "undefined property `{name}`; expected a <xacro:property name=\"{name}\"> \
                 before its use"
            )),
        }
    }
}

/// Evaluates `expr`, the text between `${` and `}`, looking names up with `lookup`.
pub(super) fn eval<'l>(
    expr: &str,
    lookup: &'l dyn Fn(&str) -> Option<&'l str>,
) -> Result<f64, String> {
    let mut p = Parser {
        tokens: tokens(expr)?,
        at: 0,
        lookup,
    };
    if p.tokens.is_empty() {
        return Err(format!("the expression is empty; {EXPECTED}"));
    }
    let v = p.sum(0)?;
    match p.peek() {
        None if v.is_finite() => Ok(v),
        None => Err("the result is not a finite number".to_string()),
        Some(Token::Close) => Err("a `)` closes no `(`".to_string()),
        Some(Token::Num(n)) => Err(format!("unexpected number `{}`; {EXPECTED}", format(n))),
        Some(Token::Name(n)) => Err(format!("unexpected `{n}`; {EXPECTED}")),
        Some(_) => Err(format!("unexpected `(`; {EXPECTED}")),
    }
}

/// A result as xacro writes it: whole numbers without a fraction (`0.16/2*100` is `8`), the rest
/// in the shortest form that reads back to the same f64.
pub(super) fn format(v: f64) -> String {
    // 2^53: beyond it not every integer is an f64, and the cast below would be meaningless.
    const EXACT_INTEGERS: f64 = 9_007_199_254_740_992.0;
    if v.fract() == 0.0 && v.abs() < EXACT_INTEGERS {
        (v as i64).to_string()
    } else {
        v.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ev(expr: &str) -> Result<f64, String> {
        let lookup = |n: &str| match n {
            "r" => Some("0.033"),
            "sep" => Some("0.160"),
            "ns" => Some("tb3_"),
            _ => None,
        };
        eval(expr, &lookup)
    }

    #[test]
    fn arithmetic() {
        assert_eq!(ev("1 + 2 * 3").unwrap(), 7.0);
        assert_eq!(ev("(1 + 2) * 3").unwrap(), 9.0);
        assert_eq!(ev("-sep/2").unwrap(), -0.08);
        assert_eq!(ev("- -2").unwrap(), 2.0);
        assert_eq!(ev("2*r").unwrap(), 0.066);
        assert_eq!(ev("1.5e-3*2").unwrap(), 0.003);
        assert_eq!(ev("10 - 4 - 3").unwrap(), 3.0);
        assert_eq!(ev("8 / 4 / 2").unwrap(), 1.0);
        assert_eq!(ev("-pi/2").unwrap(), -std::f64::consts::FRAC_PI_2);
        assert_eq!(format(ev("0.160/2*100").unwrap()), "8");
        assert_eq!(format(-0.0), "0");
        assert_eq!(format(0.08), "0.08");
    }

    #[test]
    fn rejections() {
        for (expr, part) in [
            ("radians(90)", "calls a function"),
            ("math.pi", "Python attribute"),
            ("ns + 'x'", "string"),
            ("ns * 2", "not a number"),
            ("2 ** 3", "`**`"),
            ("7 % 2", "`%`"),
            ("nope", "undefined property `nope`"),
            ("1 / 0", "division by zero"),
            ("(1", "never closed"),
            ("1)", "closes no"),
            ("1 2", "unexpected number"),
            ("", "empty"),
            ("1 +", "ends too early"),
            ("1x", "not a number"),
        ] {
            let e = ev(expr).unwrap_err();
            assert!(e.contains(part), "{expr}: {e}");
        }
        let deep = format!("{}1{}", "(".repeat(100), ")".repeat(100));
        assert!(ev(&deep).unwrap_err().contains("deeper than 64"));
        let ok = format!("{}1{}", "(".repeat(64), ")".repeat(64));
        assert_eq!(ev(&ok).unwrap(), 1.0);
    }
}
