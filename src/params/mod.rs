//! The parameter layer every plugin builds on: plain scene [`Value`]s, the [`Params`] bag that
//! validates reads against declarations, the declarations themselves ([`Param`], [`Type`],
//! ranges, defaults), the name → factory [`Registry`] with "did you mean" suggestions, and the
//! handles to Lua functions (baked or exact, [`lua_fn`]) and the state one session's loads share
//! ([`Shared`]).
//!
//! It depends only on [`crate::math`] and [`crate::script`] (the sandboxed VM), so plugins can
//! depend on it without depending on the loader above them.

pub mod bag;
pub mod decl;
pub mod lua_field;
pub mod lua_fn;
pub mod overrides;
pub mod registry;
pub mod shared;
pub mod value;

pub use bag::Params;
pub use decl::{Api, Bound, Default, Function, Kind, Param, Range, Schema, Signature, Type};
pub use registry::{suggest, Entry, Factory, Info, Registry, TYPE_KEY};
pub use shared::Shared;
pub use value::Value;
