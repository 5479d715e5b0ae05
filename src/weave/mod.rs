//! Weaving drafts: the draft model and the weaving rule ([`draft`]), the WIF reader ([`wif`] over
//! the INI layer [`ini`]), the draft table of scenes ([`table`]), the cloth's cell layout from
//! yarn spacing and thickness and what is seen at a point ([`cloth`]), and the weave keys every
//! plugin that lays out a weave reads ([`keys`]). The `weave` frame map, the `yarn` color map,
//! the `yarns` material and the CLI's `draft` command build on it.

pub mod cloth;
pub mod draft;
pub mod ini;
pub mod keys;
pub mod table;
pub mod wif;

pub use draft::{Draft, Drawdown, Lift, Yarns};
