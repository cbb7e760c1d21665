//! PCA of glove signals: explained-variance ratios per object and overall,
//! printed, and an SVG bar chart.
//!
//! `cargo run -p telehand-glove --release --example pca -- --svg docs/glove-pca.svg`

use std::fmt::Write as _;

use telehand_glove::{DatasetSpec, ObjectSpec, Shape, pca_explained_variance};

fn svg(groups: &[(String, Vec<f64>)]) -> String {
    let (w, h, left, top, bottom) = (900.0, 420.0, 60.0, 40.0, 60.0);
    let plot_h = h - top - bottom;
    let n = 11usize;
    let gw = (w - left - 20.0) / n as f64;
    let bw = gw / (groups.len() as f64 + 1.0);
    let colours = ["#4C72B0", "#DD8452", "#55A868", "#C44E52"];
    let mut s = String::new();
    let _ = write!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12">
<rect width="100%" height="100%" fill="white"/>
<text x="{}" y="22" text-anchor="middle" font-size="15">Explained-variance ratio of glove signals per principal component</text>
"#,
        w / 2.0
    );
    for k in 0..=5 {
        let v = k as f64 * 0.2;
        let y = top + plot_h * (1.0 - v);
        let _ = writeln!(
            s,
            r##"<line x1="{left}" y1="{y}" x2="{}" y2="{y}" stroke="#ddd"/><text x="{}" y="{}" text-anchor="end">{v:.1}</text>"##,
            w - 20.0,
            left - 6.0,
            y + 4.0
        );
    }
    for c in 0..n {
        let x0 = left + c as f64 * gw;
        for (g, (_, r)) in groups.iter().enumerate() {
            let bh = plot_h * r[c];
            let _ = writeln!(
                s,
                r#"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="{}"/>"#,
                x0 + bw * (g as f64 + 0.5),
                top + plot_h - bh,
                bw,
                bh,
                colours[g % colours.len()]
            );
        }
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{}" text-anchor="middle">PC{}</text>"#,
            x0 + gw / 2.0,
            h - bottom + 16.0,
            c + 1
        );
    }
    let _ = writeln!(
        s,
        r##"<line x1="{left}" y1="{}" x2="{}" y2="{}" stroke="#333"/>"##,
        top + plot_h,
        w - 20.0,
        top + plot_h
    );
    for (g, (name, _)) in groups.iter().enumerate() {
        let x = left + 10.0 + 170.0 * g as f64;
        let y = h - 18.0;
        let _ = writeln!(
            s,
            r#"<rect x="{x}" y="{}" width="12" height="12" fill="{}"/><text x="{}" y="{y}">{name}</text>"#,
            y - 10.0,
            colours[g % colours.len()],
            x + 16.0
        );
    }
    s.push_str("</svg>\n");
    s
}

fn main() {
    let mut svg_out = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--svg" => svg_out = args.next(),
            _ => {
                eprintln!("usage: pca [--svg FILE.svg]");
                std::process::exit(2);
            }
        }
    }
    // The training split of the default dataset: every operator profile,
    // every axis, objects of the three shapes.
    let spec = DatasetSpec::default();
    let seqs = spec.generate(|s| s == telehand_glove::Split::Train).expect("generate");
    let objects = ObjectSpec::catalogue();
    let mut groups = Vec::new();
    for shape in [Shape::Cube, Shape::Cylinder, Shape::Sphere] {
        let rows: Vec<[f64; 11]> =
            seqs.iter().filter(|q| objects[q.object].shape == shape).flat_map(|q| q.encoders()).collect();
        groups.push((shape.name().to_string(), pca_explained_variance(&rows)));
    }
    let all: Vec<[f64; 11]> = seqs.iter().flat_map(|q| q.encoders()).collect();
    groups.push(("all objects".to_string(), pca_explained_variance(&all)));
    println!("explained-variance ratio per component ({} sequences, {} samples)", seqs.len(), all.len());
    print!("{:<12}", "group");
    for c in 1..=11 {
        print!(" {:>6}", format!("PC{c}"));
    }
    println!("  {:>6} {:>6}", "cum3", "cum6");
    for (name, r) in &groups {
        print!("{name:<12}");
        for x in r {
            print!(" {x:>6.4}");
        }
        println!("  {:>6.4} {:>6.4}", r[..3].iter().sum::<f64>(), r[..6].iter().sum::<f64>());
    }
    if let Some(p) = svg_out {
        std::fs::write(&p, svg(&groups)).expect("write svg");
        eprintln!("wrote {p}");
    }
}
