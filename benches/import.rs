//! Import benchmark: our readers against the crates `stl_io` and `ply-rs-bw`
//! on a generated, finely tessellated 1,000,000-triangle panel (binary STL
//! and binary PLY), plus ASCII STL, ASCII PLY and OBJ. Run: `cargo bench --bench import`.

mod common;

use common::bench;
use mft::mesh::import::{read_bytes_as, read_file, Format, RawMesh};
use std::io::Cursor;

/// A cambered, twisted 1.6 m x 1.0 m panel of `2·nx·ny` triangles, mm, f32-exact.
fn panel(nx: u32, ny: u32) -> RawMesh {
    let mut positions = Vec::with_capacity(((nx + 1) * (ny + 1)) as usize);
    for j in 0..=ny {
        for i in 0..=nx {
            let (u, v) = (i as f64 / nx as f64, j as f64 / ny as f64);
            let (x, y) = (1600.0 * u, 1000.0 * v);
            let z = 60.0 * (std::f64::consts::PI * u).sin() + 40.0 * (u - 0.5) * (v - 0.5);
            positions.push(glam::DVec3::new(x as f32 as f64, y as f32 as f64, z as f32 as f64));
        }
    }
    let mut triangles = Vec::with_capacity((2 * nx * ny) as usize);
    let at = |i: u32, j: u32| j * (nx + 1) + i;
    for j in 0..ny {
        for i in 0..nx {
            triangles.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
            triangles.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
        }
    }
    RawMesh { positions, triangles }
}

fn binary_stl(mesh: &RawMesh, header: &str) -> Vec<u8> {
    let mut bytes = Vec::with_capacity(84 + 50 * mesh.triangles.len());
    bytes.extend(format!("{header:<80}").bytes());
    bytes.extend((mesh.triangles.len() as u32).to_le_bytes());
    for t in &mesh.triangles {
        bytes.extend([0u8; 12]);
        for &i in t {
            for c in mesh.positions[i as usize].to_array() {
                bytes.extend((c as f32).to_le_bytes());
            }
        }
        bytes.extend([0u8; 2]);
    }
    bytes
}

fn ascii_stl(mesh: &RawMesh) -> Vec<u8> {
    use std::fmt::Write;
    let mut s = String::from("solid panel\n");
    for t in &mesh.triangles {
        s.push_str("  facet normal 0 0 1\n    outer loop\n");
        for &i in t {
            let p = mesh.positions[i as usize];
            writeln!(s, "      vertex {:e} {:e} {:e}", p.x as f32, p.y as f32, p.z as f32).unwrap();
        }
        s.push_str("    endloop\n  endfacet\n");
    }
    s.push_str("endsolid panel\n");
    s.into_bytes()
}

fn ply(mesh: &RawMesh, ascii: bool) -> Vec<u8> {
    let format = if ascii { "ascii" } else { "binary_little_endian" };
    let mut bytes = format!(
        "ply\nformat {format} 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n",
        mesh.positions.len(),
        mesh.triangles.len()
    )
    .into_bytes();
    for p in &mesh.positions {
        if ascii {
            bytes.extend(format!("{} {} {}\n", p.x as f32, p.y as f32, p.z as f32).bytes());
        } else {
            for c in p.to_array() {
                bytes.extend((c as f32).to_le_bytes());
            }
        }
    }
    for t in &mesh.triangles {
        if ascii {
            bytes.extend(format!("3 {} {} {}\n", t[0], t[1], t[2]).bytes());
        } else {
            bytes.push(3);
            for &i in t {
                bytes.extend((i as i32).to_le_bytes());
            }
        }
    }
    bytes
}

fn obj(mesh: &RawMesh) -> Vec<u8> {
    use std::fmt::Write;
    let mut s = String::new();
    for p in &mesh.positions {
        writeln!(s, "v {} {} {}", p.x as f32, p.y as f32, p.z as f32).unwrap();
    }
    for t in &mesh.triangles {
        writeln!(s, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1).unwrap();
    }
    s.into_bytes()
}

/// stl_io's triangle iterator collected into our layout (3 fresh vertices
/// per facet, no welding): the same work as our reader.
fn stl_io_raw(bytes: &[u8]) -> RawMesh {
    let mut cursor = Cursor::new(bytes);
    let reader = stl_io::create_stl_reader(&mut cursor).expect("stl_io reader");
    let mut mesh = RawMesh::default();
    for triangle in reader {
        let triangle = triangle.expect("stl_io triangle");
        let first = mesh.positions.len() as u32;
        for v in triangle.vertices {
            mesh.positions.push(glam::DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64));
        }
        mesh.triangles.push([first, first + 1, first + 2]);
    }
    mesh
}

/// ply-rs-bw's generic reader (one property map per element), converted to our layout.
fn ply_rs_raw(bytes: &[u8]) -> RawMesh {
    use ply_rs_bw::ply::Property;
    let parser = ply_rs_bw::parser::Parser::<ply_rs_bw::ply::DefaultElement>::new();
    let ply = parser.read_ply(&mut Cursor::new(bytes)).expect("ply-rs-bw");
    let float = |p: Option<&Property>| match p {
        Some(Property::Float(v)) => *v as f64,
        Some(Property::Double(v)) => *v,
        _ => panic!("unexpected coordinate type"),
    };
    let positions = ply.payload["vertex"]
        .iter()
        .map(|e| glam::DVec3::new(float(e.get("x")), float(e.get("y")), float(e.get("z"))))
        .collect();
    let mut triangles = Vec::new();
    for face in &ply.payload["face"] {
        let Some(Property::ListInt(list)) = face.get("vertex_indices") else { panic!("unexpected index type") };
        for k in 1..list.len().saturating_sub(1) {
            triangles.push([list[0] as u32, list[k] as u32, list[k + 1] as u32]);
        }
    }
    RawMesh { positions, triangles }
}

/// Same triangles and positions within `tol` (ASCII STL text is read as f64
/// by us, as f32 by stl_io). Prints no meshes.
fn same(a: &RawMesh, b: &RawMesh, tol: f64) -> bool {
    a.triangles == b.triangles
        && a.positions.len() == b.positions.len()
        && a.positions
            .iter()
            .zip(&b.positions)
            .all(|(p, q)| (*p - *q).abs().max_element() <= tol * p.abs().max_element().max(1.0))
}

fn ours(bytes: &[u8], format: Format) -> RawMesh {
    read_bytes_as(bytes, "panel", format).expect("our reader")
}

fn main() {
    let runs = 7;
    let big = panel(1000, 500);
    let small = panel(250, 200);
    println!(
        "panel: {} triangles / {} vertices; small: {} triangles",
        big.triangles.len(),
        big.positions.len(),
        small.triangles.len()
    );

    let stl = binary_stl(&big, "binary STL of a panel");
    let expected = ours(&stl, Format::Stl);
    assert!(same(&stl_io_raw(&stl), &expected, 0.0), "binary STL: stl_io and ours disagree");
    bench("binary STL 1M tri: ours (read_bytes_as)", runs, || ours(&stl, Format::Stl));
    bench("binary STL 1M tri: floor (fill 3M DVec3 + 1M tri)", runs, || {
        let positions = vec![glam::DVec3::ONE; 3 * expected.triangles.len()];
        let triangles: Vec<[u32; 3]> =
            (0..expected.triangles.len() as u32).map(|f| [3 * f, 3 * f + 1, 3 * f + 2]).collect();
        RawMesh { positions, triangles }
    });
    bench("binary STL 1M tri: stl_io iterator", runs, || stl_io_raw(&stl));
    let mut cursor = Cursor::new(&stl[..]);
    let indexed = runs.min(3);
    bench("binary STL 1M tri: stl_io read_stl (welds)", indexed, || {
        cursor.set_position(0);
        stl_io::read_stl(&mut cursor).expect("read_stl")
    });
    let dir = std::env::temp_dir().join(format!("mft-bench-import-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("panel.stl");
    std::fs::write(&path, &stl).expect("write panel.stl");
    bench("binary STL 1M tri: ours read_file (page cache)", runs, || read_file(&path).unwrap());
    std::fs::remove_dir_all(&dir).ok();
    drop(stl);

    // stl_io takes a file for ASCII when its first line (up to the first 0x0A
    // byte) starts with "solid " and is valid UTF-8: here the facet count
    // 266 = 0x10A puts that byte right after the 80-byte header.
    let solid = binary_stl(&panel(7, 19), "solid panel (a binary STL whose header starts with solid)");
    let stl_io_verdict = stl_io::create_stl_reader(&mut Cursor::new(&solid[..]))
        .map(|r| r.collect::<Result<Vec<_>, _>>().map(|t| t.len()));
    println!(
        "binary STL, `solid ` header, 266 facets: ours {:?} triangles, stl_io {stl_io_verdict:?}",
        read_bytes_as(&solid, "solid.stl", Format::Stl).map(|m| m.triangles.len())
    );

    let ascii = ascii_stl(&small);
    assert!(same(&stl_io_raw(&ascii), &ours(&ascii, Format::Stl), 1e-7), "ASCII STL: stl_io and ours disagree");
    bench("ASCII STL 100k tri: ours", runs, || ours(&ascii, Format::Stl));
    bench("ASCII STL 100k tri: stl_io iterator", runs, || stl_io_raw(&ascii));

    let ply_le = ply(&big, false);
    assert!(same(&ply_rs_raw(&ply_le), &ours(&ply_le, Format::Ply), 0.0), "PLY: ply-rs-bw and ours disagree");
    bench("binary PLY 1M tri: ours", runs, || ours(&ply_le, Format::Ply));
    let slow = runs.min(3);
    bench("binary PLY 1M tri: ply-rs-bw DefaultElement", slow, || ply_rs_raw(&ply_le));
    drop(ply_le);

    let ply_ascii = ply(&small, true);
    bench("ASCII PLY 100k tri: ours", runs, || ours(&ply_ascii, Format::Ply));
    bench("ASCII PLY 100k tri: ply-rs-bw DefaultElement", runs, || ply_rs_raw(&ply_ascii));

    let obj = obj(&big);
    bench("OBJ 1M tri: ours", runs, || ours(&obj, Format::Obj));
}
