//! Import plus repair and topology of a 1,000,000-triangle binary STL: a
//! finely tessellated curved panel made here, in memory, so the benchmark
//! needs no large file. Run: `cargo bench --bench load`.

mod common;

use mft::mesh::{load_bytes, LoadOptions};

fn main() {
    let stl = common::panel_stl(1000, 500);
    let options = LoadOptions::default();
    let part = load_bytes(&stl, "panel.stl", &options).expect("the panel loads");
    assert_eq!(part.mesh.face_count(), 1_000_000);
    assert_eq!(part.boundary.edges.len(), 4);
    common::bench("load 1M-triangle binary STL (import+topology)", 7, || {
        load_bytes(&stl, "panel.stl", &options).unwrap()
    });
}
