//! Per-filter lookup statistics for `weft render --stats`: texels read, probes, clamping.

/// Counters accumulated by lookups (merged across threads by addition).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FilterStats {
    /// Lookups made.
    pub lookups: u64,
    /// Texels read, all lookups.
    pub texels: u64,
    /// Largest texel count of a single lookup.
    pub max_texels: u64,
    /// Probes (trilinear sub-lookups for `aniso`, levels for the others), all lookups.
    pub probes: u64,
    /// Lookups whose eccentricity exceeded `max_anisotropy` and was clamped.
    pub clamped: u64,
}

impl FilterStats {
    /// Records one lookup that read `texels` texels in `probes` probes.
    #[inline]
    pub fn record(&mut self, texels: u64, probes: u64, clamped: bool) {
        self.lookups += 1;
        self.texels += texels;
        self.max_texels = self.max_texels.max(texels);
        self.probes += probes;
        self.clamped += clamped as u64;
    }

    /// Adds another set of counters.
    pub fn merge(&mut self, o: &FilterStats) {
        self.lookups += o.lookups;
        self.texels += o.texels;
        self.max_texels = self.max_texels.max(o.max_texels);
        self.probes += o.probes;
        self.clamped += o.clamped;
    }

    /// Mean texels per lookup.
    pub fn texels_per_lookup(&self) -> f64 {
        self.texels as f64 / self.lookups.max(1) as f64
    }
}
