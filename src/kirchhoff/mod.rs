//! Kirchhoff lighting models (the paper's §3 and appendix): eq. 5 evaluated for a microsurface,
//! tabulated over hemisphere cells of incident × outgoing directions.
//!
//! - [`fresnel`]: the Fresnel models (physical unpolarized, the paper's A1, conductors).
//! - [`quadrature`]: eq. 5 summed directly with per-point Fresnel (the reference).
//! - [`lattice`]: the FFT + Taylor-series method over the diffraction orders of a periodic patch.
//! - [`table`]: the tables (lobes over s = wi_xy + wo_xy per incident node), filled by
//!   [`tabulate`]; [`incident`] and [`lobe_axes`] place their nodes.
//! - [`uniform`] and [`cells`]: the earlier uniform-cell tables, kept as the measured baseline.

pub mod cache;
pub mod cells;
pub mod fresnel;
pub mod geometric;
pub mod incident;
pub mod lattice;
pub mod lobe_axes;
pub mod quadrature;
pub mod table;
pub mod tabulate;
pub mod uniform;
