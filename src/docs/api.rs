//! The global Lua API tables (the batch API) in the generated docs: their part of the
//! `lustre plugins` listing, `lustre plugins batch.job`, `docs/lua-api.md` and
//! `types/lustre.lua`, all from their declarations ([`crate::params::Api`]).

use super::catalog;
use super::{anchor, capitalize, indent, luals_class, md_example, md_table, md_type, text_params};
use crate::params::{Api, Function, Param, Schema, Signature, Type};
use std::fmt::Write;

/// Every name `lustre plugins NAME` knows in the APIs: functions, fields and tables.
pub fn names() -> Vec<String> {
    let mut v = Vec::new();
    for api in catalog::apis() {
        v.extend(api.functions.iter().map(|f| f.name.to_string()));
        v.extend(
            api.fields
                .iter()
                .map(|p| format!("{}.{}", api.name, p.name)),
        );
        v.extend(api.tables.iter().map(|t| t.name.to_string()));
    }
    v
}

/// The APIs' part of the `lustre plugins` listing.
pub fn listing(out: &mut String) {
    for api in catalog::apis() {
        let _ = writeln!(out, "\n{} API, {}:", api.name, api.doc);
        for p in api.fields {
            let _ = writeln!(out, "  {:<18}{}", format!("{}.{}", api.name, p.name), p.doc);
        }
        for f in api.functions {
            let _ = writeln!(out, "  {:<18}{}", f.name, f.doc);
        }
    }
}

fn text_function(f: &Function) -> String {
    let mut out = format!("function {}: {}\n\n", f.synopsis(), f.doc);
    text_params(&mut out, &f.args.iter().collect::<Vec<_>>());
    for a in f.args {
        if let Type::Table(s) = &a.ty {
            let _ = writeln!(out, "\n{} (table {}): {}", a.name, s.name, s.doc);
            text_params(&mut out, &s.params.iter().collect::<Vec<_>>());
        }
    }
    if !f.returns.is_empty() {
        out.push_str("\nreturns:\n");
        text_params(&mut out, &f.returns.iter().collect::<Vec<_>>());
    }
    let _ = writeln!(out, "\nexample:\n{}", indent(f.example));
    out
}

fn text_table(t: &Schema) -> String {
    let mut out = format!("table {}: {}\n\n", t.name, t.doc);
    text_params(&mut out, &t.params.iter().collect::<Vec<_>>());
    let _ = writeln!(out, "\nexample:\n{}", indent(t.example));
    out
}

/// `lustre plugins NAME` for an API function (`batch.job`), field (`batch.args`) or table
/// (`batch_job`), if `name` is one.
pub fn describe(name: &str) -> Option<String> {
    for api in catalog::apis() {
        if let Some(f) = api.functions.iter().find(|f| f.name == name) {
            return Some(text_function(f));
        }
        if let Some(p) = api
            .fields
            .iter()
            .find(|p| format!("{}.{}", api.name, p.name) == name)
        {
            let mut out = format!("field {name}: {}\n\n", p.doc);
            text_params(&mut out, &[p]);
            return Some(out);
        }
        if let Some(t) = api.tables.iter().find(|t| t.name == name) {
            return Some(text_table(t));
        }
    }
    None
}

/// The contents line of each API in `docs/lua-api.md`.
pub fn md_contents(out: &mut String) {
    for api in catalog::apis() {
        let links: Vec<String> = api
            .functions
            .iter()
            .map(|f| format!("[`{}`](#{})", f.name, anchor(f.name)))
            .collect();
        let _ = writeln!(
            out,
            "- [{}](#{}): {}",
            api.title,
            anchor(api.title),
            links.join(", ")
        );
    }
}

fn md_function(out: &mut String, f: &Function) {
    let _ = writeln!(out, "### {}\n", f.name);
    let _ = writeln!(out, "`{}`: {}.\n", f.synopsis(), f.doc);
    if !f.args.is_empty() {
        md_table(out, &f.args.iter().collect::<Vec<_>>());
        out.push('\n');
    }
    for r in f.returns {
        let _ = writeln!(out, "Returns {}: {}.\n", md_type(&r.ty), r.doc);
    }
    md_example(out, "none", f.example);
    out.push('\n');
}

/// The APIs' sections of `docs/lua-api.md`: a summary, each function and each table.
pub fn markdown(out: &mut String) {
    for api in catalog::apis() {
        let _ = writeln!(out, "## {}\n\n{}.\n", api.title, capitalize(api.doc));
        out.push_str("| call | does |\n| --- | --- |\n");
        for f in api.functions {
            let _ = writeln!(
                out,
                "| [`{}`](#{}) | {} |",
                f.synopsis(),
                anchor(f.name),
                f.doc
            );
        }
        for p in api.fields {
            let _ = writeln!(out, "| `{}.{}` | {} |", api.name, p.name, p.doc);
        }
        out.push('\n');
        for f in api.functions {
            md_function(out, f);
        }
        for t in api.tables {
            let _ = writeln!(out, "### {}\n\n{}.\n", t.title, capitalize(t.doc));
            md_table(out, &t.params.iter().collect::<Vec<_>>());
            out.push('\n');
            md_example(out, "none", t.example);
            out.push('\n');
        }
    }
}

/// The signatures of the Lua functions the APIs' tables and functions take.
pub fn signatures(out: &mut Vec<&'static Signature>) {
    for api in catalog::apis() {
        for t in api.tables {
            t.params.iter().for_each(|p| p.ty.signatures(out));
        }
        for f in api.functions {
            f.args.iter().for_each(|p| p.ty.signatures(out));
        }
    }
}

fn luals_param(out: &mut String, p: &Param) {
    let optional = if p.default.is_optional() { "?" } else { "" };
    let _ = writeln!(
        out,
        "---@param {}{optional} {} {}",
        p.name,
        p.ty.luals(),
        p.doc
    );
}

fn luals_api(out: &mut String, api: &Api) {
    let class = format!("lustre.{}", capitalize(api.name));
    let _ = writeln!(out, "---{}.\n---@class {class}", capitalize(api.doc));
    for p in api.fields {
        let _ = writeln!(out, "---@field {} {} {}", p.name, p.ty.luals(), p.doc);
    }
    let _ = writeln!(out, "{} = {{}}\n", api.name);
    for f in api.functions {
        let _ = writeln!(out, "---{}.", capitalize(f.doc));
        f.args.iter().for_each(|a| luals_param(out, a));
        for r in f.returns {
            let _ = writeln!(out, "---@return {} {} # {}", r.ty.luals(), r.name, r.doc);
        }
        let args: Vec<&str> = f.args.iter().map(|a| a.name).collect();
        let _ = writeln!(out, "function {}({}) end\n", f.name, args.join(", "));
    }
}

/// The APIs' part of `types/lustre.lua`: a class per table, the global and its functions.
pub fn luals(out: &mut String) {
    for api in catalog::apis() {
        for t in api.tables {
            let fields: Vec<&Param> = t.params.iter().collect();
            luals_class(out, &t.class(), None, t.doc, &fields, None);
        }
        luals_api(out, api);
    }
}
