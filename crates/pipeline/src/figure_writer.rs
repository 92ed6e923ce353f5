//! The figures of a run: SVG files under its `plots/`, each listed with its caption in the order
//! written (the report page shows them in that order).

use anyhow::Result;

use crate::layout::RunDir;

/// A written figure: its path relative to the run folder and its caption.
pub struct Figure {
    pub path: String,
    pub caption: String,
}

/// Writes figures under a run's `plots/` and lists them in the order written.
pub struct FigureWriter<'a> {
    dir: &'a RunDir,
    pub figures: Vec<Figure>,
}

impl<'a> FigureWriter<'a> {
    pub fn new(dir: &'a RunDir) -> Self {
        Self { dir, figures: Vec::new() }
    }

    /// Writes `plots/{name}.svg` atomically and records its caption.
    pub fn save(&mut self, name: &str, svg: String, caption: String) -> Result<()> {
        tsl_artifacts::write_atomic(&self.dir.plot(name), svg.as_bytes())?;
        self.figures.push(Figure { path: format!("plots/{name}.svg"), caption });
        Ok(())
    }
}
