//! `rodilc plot RUN_DIR`: SVG and PNG figures of a finished run (docs/method.md §5.7), read
//! from its result files only (see [`data`]) and drawn with plotters (see [`draw`]).

pub mod data;
pub mod draw;

use anyhow::{Context, Result};
use clap::Args;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Options of `rodilc plot`.
#[derive(Args, Debug)]
pub struct PlotArgs {
    /// The output folder of a `rodilc run` (holding summary.json, metrics.csv, ...)
    run_dir: PathBuf,
    /// Write the figures here instead of into RUN_DIR
    #[arg(long, value_name = "DIR")]
    output: Option<PathBuf>,
}

/// Runs `rodilc plot`.
pub fn plot(args: &PlotArgs) -> Result<()> {
    let run = data::read_run(&args.run_dir)?;
    let folder = args.output.as_deref().unwrap_or(&args.run_dir);
    std::fs::create_dir_all(folder).map_err(|e| {
        anyhow::anyhow!(
            "cannot create the folder {}: {}",
            folder.display(),
            robot::diagnostic::io_reason(&e)
        )
    })?;
    let written = write_figures(&run, folder)?;
    outln!(
        "figures of {} in {}",
        args.run_dir.display(),
        folder.display()
    );
    for path in written {
        outln!("  {}", path.display());
    }
    Ok(())
}

/// Writes every figure of `run` into `folder` as `<name>.svg` and `<name>.png`; returns
/// the paths written.
pub fn write_figures(run: &data::RunData, folder: &Path) -> Result<Vec<PathBuf>> {
    draw::register_font().map_err(anyhow::Error::msg)?;
    let mut written = Vec::new();
    for figure in draw::Figure::all(run) {
        let stem = figure.stem(run);
        let svg = folder.join(format!("{stem}.svg"));
        write_file(&svg, render_svg(figure, run).as_bytes())?;
        let png = folder.join(format!("{stem}.png"));
        write_file(&png, &render_png(figure, run)?)?;
        written.extend([svg, png]);
    }
    Ok(written)
}

/// The figure as an SVG document.
fn render_svg(figure: draw::Figure, run: &data::RunData) -> String {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, figure.size(run)).into_drawing_area();
        // the SVG backend writes into a string: it cannot fail
        figure
            .draw(run, &root)
            .expect("drawing into a string cannot fail");
    }
    svg
}

/// The figure as a PNG file (8-bit RGB).
fn render_png(figure: draw::Figure, run: &data::RunData) -> Result<Vec<u8>> {
    let (width, height) = figure.size(run);
    let mut pixels = vec![0u8; width as usize * height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, (width, height)).into_drawing_area();
        figure
            .draw(run, &root)
            .map_err(|e| anyhow::anyhow!("cannot draw {}: {e}", figure.stem(run)))?;
    }
    let mut file = Vec::new();
    let mut encoder = png::Encoder::new(&mut file, width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header().context("cannot encode the png")?;
    writer
        .write_image_data(&pixels)
        .context("cannot encode the png")?;
    writer.finish().context("cannot encode the png")?;
    Ok(file)
}

/// Writes `bytes` to `path` under a temporary name first, so that no reader sees half a figure.
fn write_file(path: &Path, bytes: &[u8]) -> Result<()> {
    let temporary = runtime::output::temporary_sibling(path);
    std::fs::write(&temporary, bytes)
        .and_then(|()| std::fs::rename(&temporary, path))
        .map_err(|e| {
            let _ = std::fs::remove_file(&temporary);
            anyhow::anyhow!(
                "cannot write {}: {}",
                path.display(),
                robot::diagnostic::io_reason(&e)
            )
        })
}
