//! What drives the system and how its response is weighed: road-roughness spectra (ISO 8608 or a
//! measured PSD), ground profiles, a client's routes and the course a chair is laid on, the
//! ISO 2631-1 / BS 6841 frequency weightings, and the band quadrature used by every spectral
//! integral.

pub mod course;
pub mod profile;
pub mod quadrature;
pub mod road;
pub mod route;
pub mod weighting;
