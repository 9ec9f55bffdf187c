//! Figures (plotters; PNG and SVG, DejaVu Sans embedded from the `dejavu` crate so text
//! renders without system fonts): the paper's Fig. 6 and Fig. 7 analogues and MAE
//! against look-ahead. Every file is written atomically.

mod figures;

pub(crate) use figures::range;
pub use figures::{draw_fig6, draw_fig7, draw_mae_lookahead};

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::{Error, Result};
use crate::offline::{PlotTrace, Table1Result, Table1Run};

/// Figure size in pixels (PNG) / user units (SVG).
pub const SIZE: (u32, u32) = (1000, 900);

/// File stems written by [`write_table1_plots`].
pub const FIG6: &str = "fig6_lookahead";
/// Phase and phase-velocity figure.
pub const FIG7: &str = "fig7_phase";
/// MAE against look-ahead figure.
pub const MAE_LOOKAHEAD: &str = "mae_lookahead";

static FONTS: Once = Once::new();

/// Registers DejaVu Sans as plotters' "sans-serif" (idempotent).
pub fn register_fonts() {
    FONTS.call_once(|| {
        // The bytes are a valid TrueType font shipped by the crate; a failure would only
        // leave text unrendered, which the figure tests would catch.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
        let _ = plotters::style::register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold());
    });
}

/// A plotting failure on `path`.
pub(crate) fn plot_err(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::invalid(path, "plot", e.to_string())
}

/// One figure, drawable on any plotters backend.
pub enum Figure<'a> {
    /// Fig. 6 analogue.
    Fig6(&'a PlotTrace),
    /// Fig. 7 analogue.
    Fig7(&'a PlotTrace),
    /// MAE against look-ahead per variant.
    MaeLookahead(&'a Table1Result),
}

impl Figure<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        match self {
            Figure::Fig6(t) => draw_fig6(area, t),
            Figure::Fig7(t) => draw_fig7(area, t),
            Figure::MaeLookahead(r) => draw_mae_lookahead(area, r),
        }
    }
}

/// Draws `fig` into `OUT/<stem>.png` and `OUT/<stem>.svg` (each via a temporary file in
/// `OUT` renamed into place); returns both paths.
pub fn write_figure(out: &Path, stem: &str, fig: &Figure<'_>) -> Result<Vec<PathBuf>> {
    register_fonts();
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, "create directory", e))?;
    let png = out.join(format!("{stem}.png"));
    let svg = out.join(format!("{stem}.svg"));
    // The bitmap backend picks the encoder from the extension, so the temporary ends in .png.
    let tmp = out.join(format!(".{stem}.tmp.png"));
    {
        let root = BitMapBackend::new(&tmp, SIZE).into_drawing_area();
        fig.draw(&root).map_err(|e| plot_err(&png, e))?;
        root.present().map_err(|e| plot_err(&png, e))?;
    }
    std::fs::rename(&tmp, &png).map_err(|e| Error::io(&png, "rename to", e))?;
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, SIZE).into_drawing_area();
        fig.draw(&root).map_err(|e| plot_err(&svg, e))?;
        root.present().map_err(|e| plot_err(&svg, e))?;
    }
    crate::io::write_atomic(&svg, text.as_bytes())?;
    Ok(vec![png, svg])
}

/// Writes Fig. 6, Fig. 7 and the MAE-vs-look-ahead figure for a Table I run into `out`.
pub fn write_table1_plots(run: &Table1Run, out: &Path) -> Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    files.extend(write_figure(out, FIG6, &Figure::Fig6(&run.plot))?);
    files.extend(write_figure(out, FIG7, &Figure::Fig7(&run.plot))?);
    files.extend(write_figure(
        out,
        MAE_LOOKAHEAD,
        &Figure::MaeLookahead(&run.result),
    )?);
    Ok(files)
}

/// Just the MAE-vs-look-ahead figure (e.g. from a stored `table1.json`).
pub fn write_mae_plot(result: &Table1Result, out: &Path) -> Result<Vec<PathBuf>> {
    write_figure(out, MAE_LOOKAHEAD, &Figure::MaeLookahead(result))
}
