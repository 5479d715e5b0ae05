//! Parameter declarations: what a plugin (or a plain scene table) accepts, written once as data.
//!
//! A [`Param`] names a key, its [`Type`], its [`Default`] and a one-line meaning. The params bag
//! ([`crate::params::Params`]) looks the declaration up by name on every read, so the
//! validation, the error messages (`meaning, expectation; got value`), `lustre plugins`, the
//! generated `docs/lua-api.md` and the LuaLS annotations in `types/lustre.lua` all come from it.

use crate::params::value::show_number;

/// One end of a numeric range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bound {
    /// No limit on this side.
    Unbounded,
    /// The value itself is allowed.
    Closed(f64),
    /// The value itself is excluded.
    Open(f64),
}

/// An interval of accepted numbers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    /// Lower end.
    pub lo: Bound,
    /// Upper end.
    pub hi: Bound,
}

impl Range {
    /// Any finite number.
    pub const ANY: Range = Range {
        lo: Bound::Unbounded,
        hi: Bound::Unbounded,
    };
    /// Numbers > 0.
    pub const POSITIVE: Range = Range {
        lo: Bound::Open(0.0),
        hi: Bound::Unbounded,
    };
    /// Numbers ≥ 0.
    pub const NON_NEGATIVE: Range = Range::at_least(0.0);
    /// [0, 1].
    pub const UNIT: Range = Range::closed(0.0, 1.0);

    /// [lo, hi].
    pub const fn closed(lo: f64, hi: f64) -> Range {
        Range {
            lo: Bound::Closed(lo),
            hi: Bound::Closed(hi),
        }
    }

    /// (lo, hi).
    pub const fn open(lo: f64, hi: f64) -> Range {
        Range {
            lo: Bound::Open(lo),
            hi: Bound::Open(hi),
        }
    }

    /// (lo, hi].
    pub const fn left_open(lo: f64, hi: f64) -> Range {
        Range {
            lo: Bound::Open(lo),
            hi: Bound::Closed(hi),
        }
    }

    /// [lo, ∞).
    pub const fn at_least(lo: f64) -> Range {
        Range {
            lo: Bound::Closed(lo),
            hi: Bound::Unbounded,
        }
    }

    /// Whether `x` lies in the range (NaN never does).
    pub fn contains(&self, x: f64) -> bool {
        let lo = match self.lo {
            Bound::Unbounded => !x.is_nan(),
            Bound::Closed(a) => x >= a,
            Bound::Open(a) => x > a,
        };
        let hi = match self.hi {
            Bound::Unbounded => !x.is_nan(),
            Bound::Closed(b) => x <= b,
            Bound::Open(b) => x < b,
        };
        lo && hi
    }

    /// `" in [a, b]"`, `" > 0"`, `" ≥ 1"`, … or `""` for any number.
    pub fn describe(&self) -> String {
        let n = |x: f64| show_number(x);
        match (self.lo, self.hi) {
            (Bound::Unbounded, Bound::Unbounded) => String::new(),
            (Bound::Open(a), Bound::Unbounded) => format!(" > {}", n(a)),
            (Bound::Closed(a), Bound::Unbounded) => format!(" ≥ {}", n(a)),
            (Bound::Unbounded, Bound::Open(b)) => format!(" < {}", n(b)),
            (Bound::Unbounded, Bound::Closed(b)) => format!(" ≤ {}", n(b)),
            (lo, hi) => {
                let (l, a) = match lo {
                    Bound::Open(a) => ('(', a),
                    Bound::Closed(a) => ('[', a),
                    Bound::Unbounded => unreachable!(),
                };
                let (h, b) = match hi {
                    Bound::Open(b) => (')', b),
                    Bound::Closed(b) => (']', b),
                    Bound::Unbounded => unreachable!(),
                };
                format!(" in {l}{}, {}{h}", n(a), n(b))
            }
        }
    }
}

/// A Lua function's calling convention: how people write it and how LuaLS types it.
#[derive(Debug)]
pub struct Signature {
    /// As written in the docs: `function(u, v) → r, g, b`.
    pub human: &'static str,
    /// The LuaLS alias the annotations define for it (`lustre.ColorFunction`).
    pub alias: &'static str,
    /// The LuaLS function type (`fun(u: number, v: number): number, number, number`).
    pub luals: &'static str,
}

/// The kinds of registered plugins (each has a registry and a `type = "…"` key).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// BRDFs (`materials`).
    Material,
    /// Geometry (`shapes`).
    Shape,
    /// Emitters (`lights`).
    Light,
    /// Light transport (`integrator`).
    Integrator,
    /// Shading-frame perturbations (`frame_map`, `tangent`).
    FrameMap,
    /// Colors over (u, v), for every color parameter.
    ColorMap,
    /// Height fields for Kirchhoff lighting models.
    Microsurface,
}

impl Kind {
    /// Every kind, in documentation order.
    pub const ALL: [Kind; 7] = [
        Kind::Material,
        Kind::Shape,
        Kind::Light,
        Kind::Integrator,
        Kind::FrameMap,
        Kind::ColorMap,
        Kind::Microsurface,
    ];

    /// The word used in messages and headings ("material", "frame map").
    pub fn word(self) -> &'static str {
        match self {
            Kind::Material => "material",
            Kind::Shape => "shape",
            Kind::Light => "light",
            Kind::Integrator => "integrator",
            Kind::FrameMap => "frame map",
            Kind::ColorMap => "color map",
            Kind::Microsurface => "microsurface",
        }
    }

    /// The identifier form ("material", "frame_map"), for `lustre plugins KIND.NAME` and LuaLS.
    pub fn slug(self) -> &'static str {
        match self {
            Kind::FrameMap => "frame_map",
            Kind::ColorMap => "color_map",
            k => k.word(),
        }
    }

    /// The plural heading ("Materials", "Frame maps").
    pub fn plural(self) -> &'static str {
        match self {
            Kind::Material => "Materials",
            Kind::Shape => "Shapes",
            Kind::Light => "Lights",
            Kind::Integrator => "Integrators",
            Kind::FrameMap => "Frame maps",
            Kind::ColorMap => "Color maps",
            Kind::Microsurface => "Microsurfaces",
        }
    }

    /// The LuaLS alias for any plugin of this kind (`lustre.Material`).
    pub fn alias(self) -> &'static str {
        match self {
            Kind::Material => "lustre.Material",
            Kind::Shape => "lustre.Shape",
            Kind::Light => "lustre.Light",
            Kind::Integrator => "lustre.Integrator",
            Kind::FrameMap => "lustre.FrameMapPlugin",
            Kind::ColorMap => "lustre.ColorMapPlugin",
            Kind::Microsurface => "lustre.MicrosurfacePlugin",
        }
    }
}

/// What values a parameter accepts.
#[derive(Debug)]
pub enum Type {
    /// A finite number in the range.
    Number(Range),
    /// A whole number in the range.
    Integer(Range),
    /// `true` or `false`.
    Bool,
    /// Any string.
    Str,
    /// A file name, relative to the scene's folder; it must exist.
    File,
    /// One of these strings.
    Choice(&'static [&'static str]),
    /// A vector `{x, y, z}`.
    Vec3,
    /// A list of exactly this many numbers, written as shown (`{theta, phi}`).
    Numbers(usize, &'static str),
    /// A list of values of one type.
    List(&'static Type),
    /// A constant color: `{r, g, b}` or one grey number, each component in the range.
    Color(Range),
    /// A color as above or a color map (built-in table, Lua function or `{ fn = … }` table).
    Texture(Range),
    /// A Lua function.
    Function(&'static Signature),
    /// A plain (non-plugin) table with its own declaration.
    Table(&'static Schema),
    /// A plugin table `{ type = "…", … }` of this kind.
    Plugin(Kind),
    /// A table from names to values of one type.
    Dict(&'static Type),
    /// Any of these types.
    OneOf(&'static [Type]),
    /// Plain data: a number, string, boolean or a table of them (no functions).
    Data,
}

fn quoted(choices: &[&str], sep: &str) -> String {
    choices
        .iter()
        .map(|c| format!("\"{c}\""))
        .collect::<Vec<_>>()
        .join(sep)
}

impl Type {
    /// The type, and the types inside a [`Type::OneOf`], depth first.
    pub fn alternatives(&self) -> Vec<&Type> {
        match self {
            Type::OneOf(ts) => ts.iter().flat_map(Type::alternatives).collect(),
            t => vec![t],
        }
    }

    /// What a value must be, for error messages: "a number in [0.0001, 1]".
    pub fn describe(&self) -> String {
        match self {
            Type::Number(r) => format!("a number{}", r.describe()),
            Type::Integer(r) => format!("an integer{}", r.describe()),
            Type::Bool => "true or false".into(),
            Type::Str => "a string".into(),
            Type::File => "a file name (relative to the scene's folder)".into(),
            Type::Choice(c) if c.len() == 1 => quoted(c, ""),
            Type::Choice(c) => format!("one of {}", quoted(c, ", ")),
            Type::Vec3 => "a vector {x, y, z}".into(),
            Type::Numbers(n, form) => format!("a list {form} of {n} numbers"),
            Type::List(t) => format!("a list, each item {}", t.describe()),
            Type::Color(r) => format!(
                "a color ({{r, g, b}} or one grey number, components{})",
                r.describe()
            ),
            Type::Texture(r) => format!(
                "a color ({{r, g, b}} or one grey number, components{}) or a color map",
                r.describe()
            ),
            Type::Function(s) => format!("a Lua {}", s.human),
            Type::Table(s) if s.name.starts_with("lua_") => "a { fn = … } table".into(),
            Type::Table(s) if s.name == "to_world_step" => "a to_world step".into(),
            Type::Table(s) => format!("a {} table", s.name),
            Type::Plugin(k) => {
                let article = if k.word().starts_with(['a', 'e', 'i', 'o', 'u']) {
                    "an"
                } else {
                    "a"
                };
                format!("{article} {} table {{ type = \"…\", … }}", k.word())
            }
            Type::Dict(t) => format!("a table of named entries, each {}", t.describe()),
            Type::OneOf(ts) => ts
                .iter()
                .map(Type::describe)
                .collect::<Vec<_>>()
                .join(", or "),
            Type::Data => "a number, string, boolean or a table of them".into(),
        }
    }

    /// A short form for reference tables: "number in [0.0001, 1]", "`\"ggx\" | \"beckmann\"`".
    pub fn short(&self) -> String {
        match self {
            Type::Number(r) => format!("number{}", r.describe()),
            Type::Integer(r) => format!("integer{}", r.describe()),
            Type::Bool => "boolean".into(),
            Type::Str => "string".into(),
            Type::File => "file name".into(),
            Type::Choice(c) => quoted(c, " | "),
            Type::Vec3 => "{x, y, z}".into(),
            Type::Numbers(_, form) => (*form).into(),
            Type::List(t) => format!("list of {}", t.short()),
            Type::Color(r) => format!("color{}", r.describe()),
            Type::Texture(r) => format!("color{} or color map", r.describe()),
            Type::Function(s) => s.human.into(),
            Type::Table(s) => format!("{} table", s.name),
            Type::Plugin(k) => format!("{} table", k.word()),
            Type::Dict(t) => format!("{{name = {}, …}}", t.short()),
            Type::OneOf(ts) => ts.iter().map(Type::short).collect::<Vec<_>>().join(" or "),
            Type::Data => "number, string, boolean or table".into(),
        }
    }

    /// The LuaLS type expression.
    pub fn luals(&self) -> String {
        match self {
            Type::Number(_) => "number".into(),
            Type::Integer(_) => "integer".into(),
            Type::Bool => "boolean".into(),
            Type::Str | Type::File => "string".into(),
            Type::Choice(c) => quoted(c, "|"),
            Type::Vec3 => "lustre.Vec3".into(),
            Type::Numbers(..) => "number[]".into(),
            Type::List(t) => {
                let inner = t.luals();
                if inner.contains('|') {
                    format!("({inner})[]")
                } else {
                    format!("{inner}[]")
                }
            }
            Type::Color(_) => "lustre.Color".into(),
            Type::Texture(_) => "lustre.ColorParam".into(),
            Type::Function(s) => s.alias.into(),
            Type::Table(s) => s.class(),
            Type::Plugin(k) => k.alias().into(),
            Type::Dict(t) => format!("table<string, {}>", t.luals()),
            Type::OneOf(ts) => ts.iter().map(Type::luals).collect::<Vec<_>>().join("|"),
            Type::Data => "lustre.Data".into(),
        }
    }

    /// The signatures of every Lua function type inside.
    pub fn signatures(&self, out: &mut Vec<&'static Signature>) {
        match self {
            Type::Function(s) => out.push(s),
            Type::List(t) | Type::Dict(t) => t.signatures(out),
            Type::OneOf(ts) => ts.iter().for_each(|t| t.signatures(out)),
            _ => {}
        }
    }
}

/// What a parameter takes when it is left out.
#[derive(Debug)]
pub enum Default {
    /// It must be given.
    Required,
    /// No value: leaving it out has a meaning of its own (the parameter's meaning says which).
    Absent,
    /// Worked out from other parameters or the input; the text says how.
    Computed(&'static str),
    /// A number.
    Number(f64),
    /// A whole number.
    Integer(i64),
    /// A boolean.
    Bool(bool),
    /// A string (or a choice).
    Str(&'static str),
    /// A list of numbers (vectors, colors, pairs).
    Numbers(&'static [f64]),
}

impl Default {
    /// The default as a Lua value, or a short text (`required`, `—`, the computed rule).
    pub fn show(&self) -> String {
        match self {
            Default::Required => "required".into(),
            Default::Absent => "—".into(),
            Default::Computed(text) => (*text).into(),
            Default::Number(x) => show_number(*x),
            Default::Integer(i) => i.to_string(),
            Default::Bool(b) => b.to_string(),
            Default::Str(s) => format!("\"{s}\""),
            Default::Numbers(v) => {
                let items: Vec<String> = v.iter().map(|x| show_number(*x)).collect();
                format!("{{{}}}", items.join(", "))
            }
        }
    }

    /// Whether the key may be left out.
    pub fn is_optional(&self) -> bool {
        !matches!(self, Default::Required)
    }
}

/// One declared parameter.
#[derive(Debug)]
pub struct Param {
    /// The key in the scene table.
    pub name: &'static str,
    /// The accepted values.
    pub ty: Type,
    /// The value when the key is left out.
    pub default: Default,
    /// What it means, in one line (quoted in error messages).
    pub doc: &'static str,
}

impl Param {
    /// A parameter of any type.
    pub const fn new(name: &'static str, ty: Type, default: Default, doc: &'static str) -> Param {
        Param {
            name,
            ty,
            default,
            doc,
        }
    }

    /// A number in `range` with a default.
    pub const fn number(
        name: &'static str,
        range: Range,
        default: f64,
        doc: &'static str,
    ) -> Param {
        Param::new(name, Type::Number(range), Default::Number(default), doc)
    }

    /// A whole number in `range` with a default.
    pub const fn integer(
        name: &'static str,
        range: Range,
        default: i64,
        doc: &'static str,
    ) -> Param {
        Param::new(name, Type::Integer(range), Default::Integer(default), doc)
    }

    /// A boolean with a default.
    pub const fn bool(name: &'static str, default: bool, doc: &'static str) -> Param {
        Param::new(name, Type::Bool, Default::Bool(default), doc)
    }

    /// One of `choices`; the first is the default.
    pub const fn choice(
        name: &'static str,
        choices: &'static [&'static str],
        doc: &'static str,
    ) -> Param {
        Param::new(name, Type::Choice(choices), Default::Str(choices[0]), doc)
    }

    /// A color or color map with components in [0, 1] and a constant default.
    pub const fn reflectance(
        name: &'static str,
        default: &'static [f64],
        doc: &'static str,
    ) -> Param {
        Param::new(
            name,
            Type::Texture(Range::UNIT),
            Default::Numbers(default),
            doc,
        )
    }

    /// A parameter that must be given.
    pub const fn required(name: &'static str, ty: Type, doc: &'static str) -> Param {
        Param::new(name, ty, Default::Required, doc)
    }

    /// A parameter without a default value (leaving it out means what `doc` says).
    pub const fn optional(name: &'static str, ty: Type, doc: &'static str) -> Param {
        Param::new(name, ty, Default::Absent, doc)
    }

    /// "meaning, expectation": what error messages say before `; got …`.
    pub fn expects(&self) -> String {
        format!("{}, {}", self.doc, self.ty.describe())
    }
}

/// A plain scene table (not a plugin): the scene itself, `film`, `camera`, the keys every shape
/// takes, `to_world` steps, the `{ fn = … }` tables of Lua maps.
#[derive(Debug)]
pub struct Schema {
    /// Identifier (`film`, `lua_color_map`), for `lustre plugins NAME` and anchors.
    pub name: &'static str,
    /// Heading ("the `film` table").
    pub title: &'static str,
    /// One-line description.
    pub doc: &'static str,
    /// The keys.
    pub params: &'static [Param],
    /// A Lua expression of the table, shown in the docs and run by the tests.
    pub example: &'static str,
}

impl Schema {
    /// The LuaLS class name: `lustre.` and the name in CamelCase (`lustre.LuaColorMap`).
    pub fn class(&self) -> String {
        let mut out = String::from("lustre.");
        for part in self.name.split('_') {
            let mut c = part.chars();
            if let Some(f) = c.next() {
                out.extend(f.to_uppercase());
                out.push_str(c.as_str());
            }
        }
        out
    }
}

/// A function of a Lua API table (`batch.sweep`): its positional arguments and what it returns,
/// declared as parameters (a function taking one table has one argument of [`Type::Table`]).
#[derive(Debug)]
pub struct Function {
    /// The full name (`batch.sweep`).
    pub name: &'static str,
    /// One-line description.
    pub doc: &'static str,
    /// The arguments, in order.
    pub args: &'static [Param],
    /// What it returns (empty: nothing).
    pub returns: &'static [Param],
    /// A Lua example of a call.
    pub example: &'static str,
}

impl Function {
    /// The call as written in the docs: `batch.sweep(base, key, values [, param])`.
    pub fn synopsis(&self) -> String {
        let mut out = format!("{}(", self.name);
        for (i, a) in self.args.iter().enumerate() {
            let sep = if i == 0 { "" } else { ", " };
            if a.default.is_optional() {
                out.push_str(&format!(
                    "{}[{sep}{}]",
                    if i == 0 { "" } else { " " },
                    a.name
                ));
            } else {
                out.push_str(&format!("{sep}{}", a.name));
            }
        }
        out + ")"
    }
}

/// A global table of Lua functions (`batch`) with its plain fields and the tables its functions
/// take and return, for `lustre plugins` and the generated docs.
#[derive(Debug)]
pub struct Api {
    /// The global's name (`batch`).
    pub name: &'static str,
    /// Heading ("The batch API").
    pub title: &'static str,
    /// One-line description.
    pub doc: &'static str,
    /// Plain fields (`batch.args`).
    pub fields: &'static [Param],
    /// The functions, in documentation order.
    pub functions: &'static [&'static Function],
    /// The tables the functions take and return.
    pub tables: &'static [&'static Schema],
}

/// The declaration of `name` in `params`, if any.
pub fn find<'a>(params: &'a [Param], name: &str) -> Option<&'a Param> {
    params.iter().find(|p| p.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_describe_and_contain() {
        assert_eq!(Range::closed(1e-4, 1.0).describe(), " in [0.0001, 1]");
        assert_eq!(Range::open(0.0, 6.0).describe(), " in (0, 6)");
        assert_eq!(Range::left_open(0.0, 1.0).describe(), " in (0, 1]");
        assert_eq!(Range::POSITIVE.describe(), " > 0");
        assert_eq!(Range::NON_NEGATIVE.describe(), " ≥ 0");
        assert_eq!(Range::ANY.describe(), "");
        assert!(Range::open(0.0, 6.0).contains(3.0));
        assert!(!Range::open(0.0, 6.0).contains(6.0));
        assert!(Range::closed(0.0, 6.0).contains(6.0));
        assert!(!Range::ANY.contains(f64::NAN));
        assert!(!Range::POSITIVE.contains(0.0));
    }

    #[test]
    fn types_describe_themselves() {
        static T: Type = Type::OneOf(&[Type::Number(Range::POSITIVE), Type::Numbers(2, "{n, k}")]);
        assert_eq!(T.describe(), "a number > 0, or a list {n, k} of 2 numbers");
        assert_eq!(T.luals(), "number|number[]");
        assert_eq!(
            Type::Choice(&["ggx", "beckmann"]).describe(),
            "one of \"ggx\", \"beckmann\""
        );
        assert_eq!(Default::Numbers(&[0.5, 0.5, 0.5]).show(), "{0.5, 0.5, 0.5}");
    }
}
