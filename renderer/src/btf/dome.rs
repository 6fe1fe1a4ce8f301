//! Direction sets ("domes") on which a BTF is sampled: Bonn's UBO2014 layout, a coarse set
//! for tests and previews, and user sets read from a text file.
//!
//! Directions point away from the surface: θ from the normal (+z), φ from the tile's +x
//! towards +y; x = sinθ cosφ, y = sinθ sinφ, z = cosθ.

use glam::Vec3;
use std::path::Path;

/// One sampled direction of a dome, in radians, with its unit vector.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Direction {
    /// Angle from the normal, radians, in [0, π/2].
    pub theta: f32,
    /// Azimuth from +x towards +y, radians, in [0, 2π).
    pub phi: f32,
}

impl Direction {
    /// The direction at (θ, φ) in radians, with φ wrapped into [0, 2π).
    pub fn new(theta: f32, phi: f32) -> Self {
        Direction {
            theta,
            phi: phi.rem_euclid(std::f32::consts::TAU),
        }
    }

    /// The direction at (θ, φ) in degrees.
    pub fn degrees(theta: f32, phi: f32) -> Self {
        Self::new(theta.to_radians(), phi.to_radians())
    }

    /// The unit vector (x, y, z).
    pub fn vector(&self) -> Vec3 {
        let (st, ct) = self.theta.sin_cos();
        let (sp, cp) = self.phi.sin_cos();
        Vec3::new(st * cp, st * sp, ct)
    }

    /// The direction of a unit vector with z ≥ 0.
    pub fn of_vector(v: Vec3) -> Self {
        Self::new(v.z.clamp(-1.0, 1.0).acos(), v.y.atan2(v.x))
    }
}

/// A named or user-given set of directions: the light or the view sampling of a BTF.
#[derive(Clone, Debug, PartialEq)]
pub struct Dome {
    /// What the set is called (`ubo2014`, `coarse`, a file name, or `imported`).
    pub name: String,
    /// The directions, in their storage order.
    pub directions: Vec<Direction>,
}

/// The built-in dome names `--dome` and `[btf] dome` accept besides a file.
pub const BUILTIN_DOMES: [&str; 2] = ["ubo2014", "coarse"];

/// Rings (θ in degrees, count, φ offset in degrees) of Bonn's UBO2014 sampling: 151 directions.
const UBO2014_RINGS: [(f32, usize, f32); 10] = [
    (0.0, 1, 0.0),
    (11.0, 6, 15.0),
    (23.5, 12, 0.0),
    (30.0, 12, 15.0),
    (37.5, 12, 0.0),
    (45.0, 18, 0.0),
    (52.5, 18, 7.5),
    (60.0, 24, 0.0),
    (67.5, 24, 7.5),
    (75.0, 24, 0.0),
];

/// Rings of the `coarse` dome: 41 directions, every 15° in θ, ring sizes growing with sinθ so
/// that neighbours are about 15–25° apart, offsets staggered by half a step between rings.
const COARSE_RINGS: [(f32, usize, f32); 6] = [
    (0.0, 1, 0.0),
    (15.0, 4, 45.0),
    (30.0, 6, 0.0),
    (45.0, 8, 22.5),
    (60.0, 10, 0.0),
    (75.0, 12, 15.0),
];

impl Dome {
    fn from_rings(name: &str, rings: &[(f32, usize, f32)]) -> Self {
        let directions = rings
            .iter()
            .flat_map(|&(theta, count, offset)| {
                (0..count).map(move |k| {
                    Direction::degrees(theta, offset + 360.0 * k as f32 / count as f32)
                })
            })
            .collect();
        Dome {
            name: name.to_owned(),
            directions,
        }
    }

    /// Bonn's UBO2014 sampling: 151 directions on ten rings up to θ = 75°.
    pub fn ubo2014() -> Self {
        Self::from_rings("ubo2014", &UBO2014_RINGS)
    }

    /// weft's 41-direction set for fast captures, tests and previews.
    pub fn coarse() -> Self {
        Self::from_rings("coarse", &COARSE_RINGS)
    }

    /// A built-in dome by name, or a user dome read from the file `name` (see [`Dome::parse`]).
    pub fn by_name(name: &str, base: &Path) -> Result<Self, String> {
        match name {
            "ubo2014" => Ok(Self::ubo2014()),
            "coarse" => Ok(Self::coarse()),
            file => {
                let path = base.join(file);
                let text = std::fs::read_to_string(&path).map_err(|e| {
                    format!(
                        "dome `{file}` is neither {} nor a readable file: {e}",
                        BUILTIN_DOMES.join(" nor ")
                    )
                })?;
                Self::parse(&text, file).map_err(|e| format!("{}: {e}", path.display()))
            }
        }
    }

    /// Parses a user dome: one direction per line as `θ φ` in degrees (space, tab or comma
    /// separated), `#` starts a comment. θ in [0, 90], at least three directions, no repeats.
    pub fn parse(text: &str, name: &str) -> Result<Self, String> {
        Self::parse_in(text, name, 90.0, Direction::degrees)
    }

    /// Parses the exact form weft's BTF files store: `θ φ` per line in radians, as
    /// [`Dome::to_radians_text`] writes them (bit-exact round trip).
    pub fn parse_radians(text: &str, name: &str) -> Result<Self, String> {
        Self::parse_in(text, name, std::f32::consts::FRAC_PI_2, Direction::new)
    }

    fn parse_in(
        text: &str,
        name: &str,
        max_theta: f32,
        make: fn(f32, f32) -> Direction,
    ) -> Result<Self, String> {
        let mut directions = Vec::new();
        for (i, line) in text.lines().enumerate() {
            let line = line.split('#').next().unwrap_or("").trim();
            if line.is_empty() {
                continue;
            }
            let fields: Vec<&str> = line
                .split(|c: char| c == ',' || c.is_whitespace())
                .filter(|s| !s.is_empty())
                .collect();
            let [t, p] = fields[..] else {
                return Err(format!("line {}: expected `theta phi` in degrees", i + 1));
            };
            let parse = |s: &str| {
                s.parse::<f32>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| format!("line {}: `{s}` is not a number", i + 1))
            };
            let (theta, phi) = (parse(t)?, parse(p)?);
            if !(0.0..=max_theta).contains(&theta) {
                return Err(format!(
                    "line {}: theta {theta} is outside [0, {max_theta}]",
                    i + 1
                ));
            }
            directions.push(make(theta, phi));
        }
        let dome = Dome {
            name: name.to_owned(),
            directions,
        };
        dome.validate()?;
        Ok(dome)
    }

    /// Checks what every dome must satisfy: at least three directions, all in the upper
    /// hemisphere, no two closer than 0.01°.
    pub fn validate(&self) -> Result<(), String> {
        if self.directions.len() < 3 {
            return Err(format!(
                "dome has {} directions, at least 3 are needed",
                self.directions.len()
            ));
        }
        let v: Vec<Vec3> = self.directions.iter().map(|d| d.vector()).collect();
        for (i, d) in self.directions.iter().enumerate() {
            let upper = (0.0..=std::f32::consts::FRAC_PI_2 + 1e-4).contains(&d.theta);
            if !(d.phi.is_finite() && upper) {
                return Err(format!(
                    "direction {i} (theta {} rad) is not in the upper hemisphere",
                    d.theta
                ));
            }
            // 0.01° apart is 1.75e-4 in chord length.
            if let Some(j) = (0..i).find(|&j| v[i].distance(v[j]) < 1.75e-4) {
                return Err(format!("directions {j} and {i} coincide"));
            }
        }
        Ok(())
    }

    /// How many directions the dome holds.
    pub fn len(&self) -> usize {
        self.directions.len()
    }

    /// True for a dome without directions (never the case after [`Dome::validate`]).
    pub fn is_empty(&self) -> bool {
        self.directions.is_empty()
    }

    /// The unit vectors of all directions, in storage order.
    pub fn vectors(&self) -> Vec<Vec3> {
        self.directions.iter().map(|d| d.vector()).collect()
    }

    /// The dome as text in [`Dome::parse`]'s format (degrees).
    pub fn to_text(&self) -> String {
        self.directions
            .iter()
            .map(|d| format!("{} {}\n", d.theta.to_degrees(), d.phi.to_degrees()))
            .collect()
    }

    /// The dome in radians with every bit kept (what weft's BTF files store).
    pub fn to_radians_text(&self) -> String {
        self.directions
            .iter()
            .map(|d| format!("{:?} {:?}\n", d.theta, d.phi))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ubo2014_has_151_directions_on_its_rings() {
        let d = Dome::ubo2014();
        assert_eq!(d.len(), 151);
        assert_eq!(d.len() * d.len(), 22_801);
        d.validate().unwrap();
        // Ring 1 (θ = 11°) starts at φ = 15°; the last ring at θ = 75°, φ = 0, 15, ….
        assert!((d.directions[1].theta.to_degrees() - 11.0).abs() < 1e-4);
        assert!((d.directions[1].phi.to_degrees() - 15.0).abs() < 1e-4);
        let last = d.directions[150];
        assert!((last.theta.to_degrees() - 75.0).abs() < 1e-4);
        assert!((last.phi.to_degrees() - 345.0).abs() < 1e-3);
    }

    #[test]
    fn coarse_is_about_forty_and_valid() {
        let d = Dome::coarse();
        assert_eq!(d.len(), 41);
        d.validate().unwrap();
    }

    #[test]
    fn user_dome_round_trips_and_rejects_bad_lines() {
        let d = Dome::coarse();
        let back = Dome::parse(&d.to_text(), "coarse").unwrap();
        for (a, b) in d.directions.iter().zip(&back.directions) {
            assert!((a.vector() - b.vector()).length() < 1e-5);
        }
        assert!(Dome::parse("0 0\n10 0\n", "x")
            .unwrap_err()
            .contains("at least 3"));
        assert!(Dome::parse("0 0\n95 0\n10 0\n", "x")
            .unwrap_err()
            .contains("line 2"));
        assert!(Dome::parse("0 0\n10 zero\n", "x")
            .unwrap_err()
            .contains("not a number"));
        assert!(Dome::parse("0 0\n10 0\n10 360\n", "x")
            .unwrap_err()
            .contains("coincide"));
    }

    #[test]
    fn vector_and_direction_agree() {
        for d in Dome::ubo2014().directions {
            let back = Direction::of_vector(d.vector());
            assert!((back.vector() - d.vector()).length() < 1e-5);
        }
    }
}
