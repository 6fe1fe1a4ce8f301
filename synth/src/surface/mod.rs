//! Synthesis on surfaces: textures made directly in a mesh's texture atlas, so that they cover
//! the surface without chart seams or distortion (Zhou et al. 2005, "Decorating surfaces with
//! bidirectional texture functions", §III–IV; Lefebvre & Hoppe 2006 for atlas gutters).
//!
//! The flow: a [`mesh::SurfaceMesh`] with an atlas (its own uvs, checked by
//! [`atlas::atlas_problem`], or one from [`atlas::generate`]) is sampled into a
//! [`mcgim::Mcgim`], whose charts are zipped along their seams; a method fills every sample
//! with a source in the exemplar ([`indirection::Indirection`]), values are read through it, and
//! [`gutter`] fills the texels outside charts from across their seams. [`seams`] measures how
//! visible the seams are.

pub mod atlas;
pub mod bleed;
pub mod charts;
pub mod exemplar;
pub mod field;
pub mod graph;
pub mod graphcut;
pub mod gutter;
pub mod indirection;
pub mod lscm;
pub mod mcgim;
pub mod mesh;
pub mod pack;
pub mod paint;
pub mod pixel;
pub mod plane;
pub mod seams;
pub mod similarity;
pub mod solid;
pub mod walk;
