//! The protocol's closed-form count of lit points (`protocol::lit_points`,
//! `⌈(w − 1)/L⌉ + 1` per span) against the placement the methods use
//! (`segshade::seam::Segments`), so that the cost model counts what the
//! hybrid shaders light.

use segshade::seam::Segments;
use segshade_benches::protocol::lit_points;

#[test]
fn lit_points_count_the_placements_endpoints() {
    for l in [1, 2, 3, 4, 8, 16, 64] {
        // One span of each width, then a histogram of several.
        for w in 0..300usize {
            let mut widths = vec![0u64; w + 1];
            widths[w] = 1;
            let want = Segments::new(w, l as usize).endpoints() as u64;
            assert_eq!(lit_points(&widths, l), want, "w {w}, L {l}");
        }
        let widths: Vec<u64> = (0..100).map(|w| (w * 7 % 13) as u64).collect();
        let want: u64 = widths
            .iter()
            .enumerate()
            .map(|(w, &k)| k * Segments::new(w, l as usize).endpoints() as u64)
            .sum();
        assert_eq!(lit_points(&widths, l), want, "L {l}");
    }
}
