//! `adaptive` end to end: at its default budget the 8-bit frame is within
//! 1 level of `exact` on every figure (docs/method.md §3.10), on both
//! backends, at the default and at a high shininess; small frames (128²),
//! so that the debug build stays fast.

use segshade::metrics::compare;
use segshade::{Backend, Figure, Method, RenderOptions, Scene, render};

#[test]
fn adaptive_is_within_one_level_of_exact_on_the_figures() {
    let o = RenderOptions::default();
    let mut worst_loose = 0;
    for fig in Figure::ALL {
        for shininess in [32.0, 1024.0] {
            let scene = Scene::new(&fig.mesh(1000), 128, shininess).unwrap();
            let exact = render(&scene, Method::Exact, Backend::Scalar, &o).unwrap();
            for backend in Backend::ALL {
                if !backend.supports(Method::Adaptive(segshade::DEFAULT_BUDGET)) {
                    continue;
                }
                let m = Method::Adaptive(segshade::DEFAULT_BUDGET);
                let f = render(&scene, m, backend, &o).unwrap();
                let e = compare(&f, &exact).unwrap();
                assert!(e.pixels > 1000, "{fig} {shininess} {backend}: {e:?}");
                assert!(e.max_err <= 1, "{fig} {shininess} {backend}: {e:?}");
            }
            // A budget of 8 levels stays within its own 9.
            let f = render(&scene, Method::Adaptive(800), Backend::Scalar, &o).unwrap();
            let loose = compare(&f, &exact).unwrap().max_err;
            assert!(loose <= 9, "{fig} {shininess}: {loose}");
            worst_loose = worst_loose.max(loose);
        }
    }
    // ... and uses more than 1 of them somewhere: the 1-level check can fail.
    assert!(worst_loose > 1, "{worst_loose}");
}

/// The placement bounds a triangle's spans by strip of rows, and the
/// pipeline's bands hold whole strips: the frame is the same for every
/// band height (thread count, intensity capture), on both backends. At
/// 200² with 3 threads a band would be 9 rows without the rounding to
/// whole strips.
#[test]
fn adaptive_frames_do_not_depend_on_bands_or_threads() {
    let m = Method::Adaptive(segshade::DEFAULT_BUDGET);
    for fig in [Figure::Sphere, Figure::Teapot] {
        let scene = Scene::new(&fig.mesh(200), 200, 32.0).unwrap();
        for backend in Backend::ALL {
            let one = render(&scene, m, backend, &RenderOptions::default()).unwrap();
            for threads in [2, 3, 7] {
                for intensity in [false, true] {
                    let o = RenderOptions { threads, intensity };
                    let f = render(&scene, m, backend, &o).unwrap();
                    assert!(
                        f.color == one.color,
                        "{fig} {backend}: {threads} threads, intensity {intensity}"
                    );
                }
            }
        }
    }
}
