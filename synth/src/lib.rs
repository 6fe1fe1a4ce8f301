#![warn(missing_docs)]
//! weft-synth: texture synthesis (filled in by the synthesis issues).
