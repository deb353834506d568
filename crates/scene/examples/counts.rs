fn main() {
    for f in segshade_scene::Figure::ALL {
        for n in [50, 500, 1000, 10000, 100000] {
            print!("{f} {n}: {}  ", f.mesh(n).triangles.len());
        }
        println!();
    }
}
