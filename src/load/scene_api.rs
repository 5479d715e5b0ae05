//! The declaration of the scene API (`lustre.params`, see [`crate::script::scene_params`]) for
//! `lustre plugins`, docs/lua-api.md and types/lustre.lua.

use crate::params::{Api, Function, Param, Range, Schema, Type};

/// One declaration of `lustre.params`.
pub static DECLARATION: Schema = Schema {
    name: "scene_param",
    title: "a `lustre.params` declaration",
    doc: "one scene parameter: its default, range and meaning",
    params: &[
        Param::required(
            "default",
            Type::OneOf(&[
                Type::Number(Range::ANY),
                Type::Bool,
                Type::Str,
                Type::List(&Type::Number(Range::ANY)),
            ]),
            "the value without --param; a given value must have its type (a list: its length)",
        ),
        Param::optional(
            "min",
            Type::Number(Range::ANY),
            "the smallest value allowed (numbers and each entry of a list)",
        ),
        Param::optional("max", Type::Number(Range::ANY), "the largest value allowed"),
        Param::optional(
            "doc",
            Type::Str,
            "what it means (shown by lustre params SCENE)",
        ),
    ],
    example: r#"{ default = 8, min = 1, max = 200, doc = "weave repeats per unit of u" }"#,
};

/// `lustre.params(decls)`.
pub static PARAMS_FN: Function = Function {
    name: "lustre.params",
    doc: "declares the scene's own parameters and returns their values (--param NAME=VALUE, a batch job's params, else the defaults)",
    args: &[Param::required(
        "decls",
        Type::Dict(&Type::Table(&DECLARATION)),
        "the parameters by name",
    )],
    returns: &[Param::required(
        "values",
        Type::Dict(&Type::Data),
        "each parameter's value, by name",
    )],
    example: r#"local P = lustre.params { tiles = { default = 8, min = 1, max = 200, doc = "weave repeats" } }"#,
};

/// The global `lustre` of scene scripts.
pub static LUSTRE: Api = Api {
    name: "lustre",
    title: "The scene API",
    doc: "the global `lustre` of scene scripts: the scene's own parameters",
    fields: &[],
    functions: &[&PARAMS_FN],
    tables: &[&DECLARATION],
};
