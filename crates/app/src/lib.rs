//! meshseg: look at, cut, repair and animate decomposed meshes.
//!
//! The library holds what the GUI and the batch CLI share; [`render`] draws a [`render::Scene`]
//! with wgpu, on screen (inside egui) or headless.

pub mod cli;
pub mod export;
pub mod gui;
pub mod render;
