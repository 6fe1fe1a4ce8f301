//! Every exemplar-based synthesis method by name: the one table scene files and the command
//! line both build methods from. Adding a method is its file, one line here, and its docs.

use crate::params::Params;
use crate::{Error, Result, Synthesizer};

/// A method's constructor: reads the method's own keys (with their defaults) from parameters.
pub type Build = fn(&mut Params) -> Result<Box<dyn Synthesizer>>;

/// The methods, by the name scene files (`method = "…"`) and `weft synth NAME` use.
pub const METHODS: &[(&str, Build)] = &[
    ("quilt", |p| {
        Ok(Box::new(crate::quilt::Quilt::from_params(p)?))
    }),
    ("graphcut", |p| {
        Ok(Box::new(crate::graphcut::Graphcut::from_params(p)?))
    }),
    ("transfer", |p| {
        Ok(Box::new(crate::transfer::Transfer::from_params(p)?))
    }),
    ("tile-blend", |p| {
        Ok(Box::new(crate::tile_blend::TileBlend::from_params(p)?))
    }),
    ("optimize", |p| {
        Ok(Box::new(crate::optimize::Optimize::from_params(p)?))
    }),
    ("pixel", |p| {
        Ok(Box::new(crate::pixel::Pixel::from_params(p)?))
    }),
    ("inverse", |p| {
        Ok(Box::new(crate::inverse::Inverse::from_params(p)?))
    }),
];

/// The method names, comma-separated, for messages.
pub fn names() -> String {
    METHODS
        .iter()
        .map(|(n, _)| *n)
        .collect::<Vec<_>>()
        .join(", ")
}

/// Builds method `name` from `params`.
pub fn build(name: &str, params: &mut Params) -> Result<Box<dyn Synthesizer>> {
    let (_, build) = METHODS.iter().find(|(n, _)| *n == name).ok_or_else(|| {
        Error::Param(format!(
            "unknown synthesis method `{name}`, expected {}",
            names()
        ))
    })?;
    build(params)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::TextSource;

    #[test]
    fn every_method_builds_under_its_own_name() {
        for (name, _) in METHODS {
            if *name == "transfer" {
                continue; // needs a target image; built in the transfer tests
            }
            let mut s = TextSource::default();
            let m = build(name, &mut Params::new(&mut s)).unwrap();
            assert_eq!(m.name(), *name);
        }
        let mut s = TextSource::default();
        let e = build("quilting", &mut Params::new(&mut s)).err().unwrap();
        assert!(e.to_string().contains("quilt, graphcut"), "{e}");
    }

    #[test]
    fn given_values_override_defaults() {
        let mut s = TextSource {
            values: vec![
                ("patch".into(), "40".into()),
                ("tolerance".into(), "0.3".into()),
            ],
            read: vec![],
        };
        let q = crate::quilt::Quilt::from_params(&mut Params::new(&mut s)).unwrap();
        assert_eq!((q.patch, q.tolerance), (40, 0.3));
        assert!(s.unread().is_empty());
    }
}
