//! Exporting weft scenes to other renderers, so their images can be compared pixel by pixel.

pub mod mitsuba;
