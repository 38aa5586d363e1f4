//! meshseg: look at, cut, repair and animate decomposed meshes.
//!
//! The library holds what the GUI and the batch CLI share: [`render`] draws a
//! [`render::Scene`] with wgpu, on screen (inside egui) or headless, and [`export`] writes
//! a segmentation's files the same way for both, [`words`] puts counts into words for
//! both, and [`threads`] gives their decompositions the same thread pools. [`cli`] is the `segment` tool; `gui` the window, built with the `gui` feature (on by
//! default).

pub mod cli;
pub mod export;
#[cfg(feature = "gui")]
pub mod gui;
pub mod render;
pub mod threads;
pub mod words;
