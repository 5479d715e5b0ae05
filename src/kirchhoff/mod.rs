//! Kirchhoff lighting models (the paper's §3 and appendix): eq. 5 evaluated for a microsurface,
//! tabulated over hemisphere cells of incident × outgoing directions.
//!
//! - [`fresnel`]: the Fresnel models (physical unpolarized, the paper's A1, conductors).
//! - [`quadrature`]: eq. 5 summed directly with per-point Fresnel (the reference).
//! - [`lattice`]: the FFT + Taylor-series method over the diffraction orders of a periodic patch.
//! - [`cells`]: the hemisphere cells of the tables.

pub mod cache;
pub mod cells;
pub mod fresnel;
pub mod geometric;
pub mod lattice;
pub mod quadrature;
pub mod table;
