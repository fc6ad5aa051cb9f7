//! Reproduces the seed's Figs. 2 and 3: sigma_min(M(h)) and the sign of the largest
//! zero real part on the unit beam for N = 3 and N = 4, and the optimal placement.
//! Prints the paper's claims beside ours and writes target/paper/fig2.svg, fig3.svg.
//!
//! Run: `cargo run --release --example paper_placement`

use dynfts::beam;
use dynfts::design::DesignSetup;
use dynfts::error::format_intervals;
use dynfts::io::plot;

fn main() -> dynfts::Result<()> {
    let out = std::path::Path::new("target/paper");
    std::fs::create_dir_all(out).map_err(|e| dynfts::Error::Io(e.to_string()))?;
    let p = beam::unit();
    let mut lefts = Vec::new();
    for (n, fig) in [(3, "fig2"), (4, "fig3")] {
        let d = DesignSetup::new(p.beam, p.strain_per_curvature, n)?;
        let sweep = d.sweep(200)?;
        let grid: Vec<(f64, bool)> = sweep.iter().map(|q| (q.h, q.admissible)).collect();
        let iv = d.admissible_intervals(&grid)?;
        let opt = d.optimal_placement(&sweep, &iv, 0.05)?;
        lefts.push(iv.last().map_or(f64::NAN, |i| i.0));
        let at_half = d.point(0.5)?;
        println!("N = {n} ({fig}):");
        println!("  admissible region       ours: {}", format_intervals(&iv));
        match n {
            3 => println!(
                "  h* with 5 % tolerance   paper: 0.5 L      ours: {:.4} L",
                opt.map_or(f64::NAN, |o| o.h)
            ),
            _ => println!(
                "  h = 0.5 L admissible?   paper: no         ours: {}",
                if at_half.admissible { "yes" } else { "no" }
            ),
        }
        let first = sweep[0].sigma_min;
        let last = sweep[sweep.len() - 1].sigma_min;
        println!("  sigma_min clamp -> tip  paper: falls to 0 ours: {first:.3} -> {last:.2e}");
        let title = format!("Fig. {}: sigma_min(M(h)), N = {n}, unit beam", &fig[3..]);
        let panels = plot::design_figure(&title, &sweep, &iv, opt.map(|o| o.h));
        let path = out.join(format!("{fig}.svg"));
        std::fs::write(&path, plot::render(&panels))
            .map_err(|e| dynfts::Error::Io(e.to_string()))?;
        println!("  wrote {}", path.display());
    }
    println!(
        "admissible region shrinks with N   paper: yes   ours: left end {:.4} L (N = 3) -> {:.4} L (N = 4)",
        lefts[0], lefts[1]
    );
    Ok(())
}
