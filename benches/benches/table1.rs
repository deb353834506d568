//! `cargo bench -p segshade-benches --bench table1`: the paper's Table 1 as
//! criterion benchmarks (`<figure>/<n>/<method>/<backend>`). `report`
//! runs the same benchmarks and turns them into `results/table1.*`.

use criterion::Criterion;
use segshade_benches::table1::{Plan, register};

fn main() {
    let plan = Plan::full();
    let mut c: Criterion = plan.criterion().configure_from_args();
    register(&mut c, &plan);
    c.final_summary();
}
