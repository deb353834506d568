//! Golden images: small PNGs of each figure by a few scalar methods, compared
//! byte for byte. They change only on purpose: run with `SEGSHADE_BLESS=1`
//! to rewrite them, then look at them before committing.

use std::path::PathBuf;

use segshade::{Backend, Figure, Method, Scene, render};

fn decode(path: &PathBuf) -> Option<(u32, u32, Vec<u8>)> {
    let file = std::fs::File::open(path).ok()?;
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .ok()?;
    let mut buf = vec![0; reader.output_buffer_size()?];
    let info = reader.next_frame(&mut buf).ok()?;
    buf.truncate(info.buffer_size());
    Some((info.width, info.height, buf))
}

fn encode(path: &PathBuf, w: u32, h: u32, rgba: &[u8]) {
    let file = std::fs::File::create(path).unwrap();
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w, h);
    enc.set_color(png::ColorType::Rgba);
    enc.set_depth(png::BitDepth::Eight);
    enc.write_header().unwrap().write_image_data(rgba).unwrap();
}

#[test]
fn golden_images() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/golden");
    let bless = std::env::var_os("SEGSHADE_BLESS").is_some();
    let mut failures = Vec::new();
    for fig in Figure::ALL {
        let scene = Scene::new(&fig.mesh(500), 64, 32.0).unwrap();
        for m in [Method::Phong, Method::Gouraud, Method::Hybrid(8)] {
            let f = render(
                &scene,
                m,
                Backend::Scalar,
                &segshade::RenderOptions::default(),
            )
            .unwrap();
            let path = dir.join(format!("{fig}-{}.png", m.to_string().replace(':', "")));
            if bless {
                encode(&path, f.width, f.height, &f.rgba8());
                continue;
            }
            match decode(&path) {
                Some((w, h, px)) if (w, h) == (f.width, f.height) && px == f.rgba8() => {}
                Some(_) => failures.push(format!("{} differs", path.display())),
                None => failures.push(format!("{} is missing or unreadable", path.display())),
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{failures:#?}\n(SEGSHADE_BLESS=1 rewrites them)"
    );
}
