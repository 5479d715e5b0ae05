//! Weaving drafts: the draft model and the weaving rule ([`draft`]), the WIF reader ([`wif`] over
//! the INI layer [`ini`]) and the cloth's cell layout from yarn spacing and thickness ([`cloth`]).
//! Plain data and arithmetic: the `weave` frame map, the CLI's `draft` command and the loaders
//! build on it.

pub mod cloth;
pub mod draft;
pub mod ini;
pub mod wif;

pub use draft::{Draft, Drawdown, Lift, Yarns};
