//! The bag's typed getters: numbers, integers, booleans, strings and choices, number lists and
//! vectors, colors, Lua functions and file paths, each checked against its declaration (type,
//! range, default) and reported with the key path and the declared meaning.

use super::Params;
use crate::math::{Rgb, Vec2, Vec3};
use crate::params::value::{show_number, Value};
use crate::params::{suggest, Default, Range, Type};
use anyhow::Result;
use std::path::PathBuf;

impl Params {
    /// A number (in its declared range), if present.
    pub fn number_opt(&mut self, key: &str) -> Result<Option<f64>> {
        let range = self.typed(key, |t| match t {
            Type::Number(r) | Type::Integer(r) => Some(*r),
            _ => None,
        })?;
        match self.take(key) {
            None => Ok(None),
            Some(Value::Number(x)) if x.is_finite() && range.contains(x) => Ok(Some(x)),
            Some(v) => Err(self.invalid(key, &v.show())),
        }
    }

    /// A number in its declared range, with its declared default (or required).
    pub fn number(&mut self, key: &str) -> Result<f64> {
        match self.number_opt(key)? {
            Some(x) => Ok(x),
            None => self.default_of(key, |d| match d {
                Default::Number(x) => Some(*x),
                Default::Integer(i) => Some(*i as f64),
                _ => None,
            }),
        }
    }

    /// A whole number (in its declared range), if present.
    pub fn integer_opt(&mut self, key: &str) -> Result<Option<i64>> {
        let range = self.typed(key, |t| match t {
            Type::Integer(r) => Some(*r),
            _ => None,
        })?;
        match self.take(key) {
            None => Ok(None),
            Some(Value::Number(x)) if x == x.trunc() && x.abs() < 9.1e15 && range.contains(x) => {
                Ok(Some(x as i64))
            }
            Some(v) => Err(self.invalid(key, &v.show())),
        }
    }

    /// A whole number in its declared range, with its declared default (or required).
    pub fn integer(&mut self, key: &str) -> Result<i64> {
        match self.integer_opt(key)? {
            Some(x) => Ok(x),
            None => self.default_of(key, |d| match d {
                Default::Integer(i) => Some(*i),
                _ => None,
            }),
        }
    }

    /// A boolean, if present.
    pub fn bool_opt(&mut self, key: &str) -> Result<Option<bool>> {
        self.typed(key, |t| matches!(t, Type::Bool).then_some(()))?;
        match self.take(key) {
            None => Ok(None),
            Some(Value::Bool(b)) => Ok(Some(b)),
            Some(v) => Err(self.invalid(key, &v.show())),
        }
    }

    /// A boolean with its declared default (or required).
    pub fn bool(&mut self, key: &str) -> Result<bool> {
        match self.bool_opt(key)? {
            Some(b) => Ok(b),
            None => self.default_of(key, |d| match d {
                Default::Bool(b) => Some(*b),
                _ => None,
            }),
        }
    }

    /// A string (free text, a file name or a choice), if present; a choice must be one of the
    /// declared values.
    pub fn string_opt(&mut self, key: &str) -> Result<Option<String>> {
        let choices = self.typed(key, |t| match t {
            Type::Str | Type::File => Some(None),
            Type::Choice(c) => Some(Some(*c)),
            _ => None,
        })?;
        match self.take(key) {
            None => Ok(None),
            Some(Value::Str(s)) => match choices {
                Some(c) if !c.contains(&s.as_str()) => Err(self.error_at(
                    key,
                    &format!(
                        "{}; got {s:?}{}",
                        self.expects(key),
                        suggest(&s, c).split(" (known").next().unwrap_or_default()
                    ),
                )),
                _ => Ok(Some(s)),
            },
            Some(v) => Err(self.invalid(key, &v.show())),
        }
    }

    /// A string with its declared default (or required).
    pub fn string(&mut self, key: &str) -> Result<String> {
        match self.string_opt(key)? {
            Some(s) => Ok(s),
            None => self.default_of(key, |d| match d {
                Default::Str(s) => Some(s.to_string()),
                _ => None,
            }),
        }
    }

    /// One of the declared choices (the declared default when absent).
    pub fn choice(&mut self, key: &str) -> Result<String> {
        self.string(key)
    }

    /// One of the declared choices, if present.
    pub fn choice_opt(&mut self, key: &str) -> Result<Option<String>> {
        self.string_opt(key)
    }

    /// A list of exactly the declared count of finite numbers, if present.
    pub fn numbers(&mut self, key: &str) -> Result<Option<Vec<f64>>> {
        let n = self.typed(key, |t| match t {
            Type::Numbers(n, _) => Some(*n),
            Type::Vec3 => Some(3),
            _ => None,
        })?;
        let Some(v) = self.take(key) else {
            return Ok(None);
        };
        match &v {
            Value::List(items) if items.len() == n => {
                let mut out = Vec::with_capacity(n);
                for it in items {
                    match it {
                        Value::Number(x) if x.is_finite() => out.push(*x),
                        _ => return Err(self.invalid(key, &v.show())),
                    }
                }
                Ok(Some(out))
            }
            _ => Err(self.invalid(key, &v.show())),
        }
    }

    /// The declared list default of `key`.
    pub fn numbers_default(&self, key: &str) -> Result<Vec<f64>> {
        self.default_of(key, |d| match d {
            Default::Numbers(v) => Some(v.to_vec()),
            Default::Number(x) => Some(vec![*x; 3]),
            _ => None,
        })
    }

    /// A list of the declared count of numbers, or the declared default.
    pub fn numbers_or_default(&mut self, key: &str) -> Result<Vec<f64>> {
        match self.numbers(key)? {
            Some(v) => Ok(v),
            None => self.numbers_default(key),
        }
    }

    /// A 3-vector `{x, y, z}`, if present.
    pub fn vec3_opt(&mut self, key: &str) -> Result<Option<Vec3>> {
        Ok(self
            .numbers(key)?
            .map(|v| Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32)))
    }

    /// A 3-vector `{x, y, z}` with its declared default (or required).
    pub fn vec3(&mut self, key: &str) -> Result<Vec3> {
        match self.vec3_opt(key)? {
            Some(v) => Ok(v),
            None => {
                let v = self.numbers_default(key)?;
                Ok(Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32))
            }
        }
    }

    /// A 3-vector `{x, y, z}` or a single number for all three, if present.
    pub fn vec3_or_number(&mut self, key: &str) -> Result<Option<Vec3>> {
        if let Some(Value::Number(_)) = self.peek(key) {
            return Ok(self.number_opt(key)?.map(|x| Vec3::splat(x as f32)));
        }
        self.vec3_opt(key)
    }

    /// A pair `{a, b}` or one number for both, each in the declared number range, with the
    /// declared default (a number or a pair).
    pub fn pair(&mut self, key: &str) -> Result<Vec2> {
        let range = self.typed(key, |t| match t {
            Type::Number(r) => Some(*r),
            _ => None,
        })?;
        let v = match self.peek(key) {
            Some(Value::List(_)) => self.numbers(key)?.unwrap_or_default(),
            Some(_) => vec![self.number(key)?; 2],
            None => {
                self.take(key);
                self.default_of(key, |d| match d {
                    Default::Number(x) => Some(vec![*x; 2]),
                    Default::Numbers(v) => Some(v.to_vec()),
                    _ => None,
                })?
            }
        };
        if !v.iter().all(|x| range.contains(*x)) {
            let shown: Vec<String> = v.iter().map(|x| show_number(*x)).collect();
            return Err(self.invalid(key, &format!("{{{}}}", shown.join(", "))));
        }
        Ok(Vec2::new(v[0] as f32, v[1] as f32))
    }

    /// A constant color (`{r, g, b}` or a grey number) with components in the declared range,
    /// and the declared default.
    pub fn color(&mut self, key: &str) -> Result<Rgb> {
        let range = self.typed(key, |t| match t {
            Type::Color(r) | Type::Texture(r) => Some(*r),
            _ => None,
        })?;
        let c = match self.take(key) {
            None => {
                let v = self.numbers_default(key)?;
                return Ok(Rgb::new(v[0] as f32, v[1] as f32, v[2] as f32));
            }
            Some(Value::Number(x)) => vec![x; 3],
            Some(Value::List(items)) if items.len() == 3 => {
                let xs: Vec<f64> = items
                    .iter()
                    .filter_map(|v| match v {
                        Value::Number(x) => Some(*x),
                        _ => None,
                    })
                    .collect();
                if xs.len() != 3 {
                    return Err(self.invalid(key, &Value::List(items).show()));
                }
                xs
            }
            Some(v) => return Err(self.invalid(key, &v.show())),
        };
        if !c.iter().all(|x| x.is_finite() && range.contains(*x)) {
            let shown: Vec<String> = c.iter().map(|x| show_number(*x)).collect();
            return Err(self.invalid(key, &format!("{{{}}}", shown.join(", "))));
        }
        Ok(Rgb::new(c[0] as f32, c[1] as f32, c[2] as f32))
    }

    /// The upper bound on `key`'s color components (from its declared range).
    pub fn color_range(&self, key: &str) -> Result<Range> {
        self.typed(key, |t| match t {
            Type::Color(r) | Type::Texture(r) => Some(*r),
            _ => None,
        })
    }

    /// A Lua function, if present.
    pub fn function_opt(&mut self, key: &str) -> Result<Option<mlua::Function>> {
        self.typed(key, |t| matches!(t, Type::Function(_)).then_some(()))?;
        match self.take(key) {
            None => Ok(None),
            Some(Value::Function(f)) => Ok(Some(f)),
            Some(v) => Err(self.invalid(key, &v.show())),
        }
    }

    /// A required Lua function.
    pub fn function(&mut self, key: &str) -> Result<mlua::Function> {
        self.function_opt(key)?.ok_or_else(|| self.missing(key))
    }

    /// A file parameter resolved against the scene's folder; it must exist.
    pub fn file_path(&mut self, key: &str) -> Result<PathBuf> {
        let name = self.string_opt(key)?.ok_or_else(|| self.missing(key))?;
        let path = self.dir.join(&name);
        if !path.is_file() {
            return Err(self.error_at(
                key,
                &format!("file {name:?} not found (looked in {})", self.dir.display()),
            ));
        }
        if let Some(lua) = &self.lua {
            lua.record_file(&path);
        }
        Ok(path)
    }
}
