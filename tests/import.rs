//! Importer tests on the test surfaces (tests/data), round trips through
//! every format written here, and each error case (naming the file). The
//! real PLY scans' are in tests/real_scans.rs.
mod common;

use common::meshes::mesh_path;
use glam::DVec3;
use mft::mesh::import::{read_bytes, read_bytes_as, read_file, Format, RawMesh};
use mft::mesh::MeshError;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::{Path, PathBuf};

/// Records the largest single allocation of the current thread, so tests can
/// check that a lying header is refused before anything is allocated from it.
struct PeakAllocator;

thread_local! {
    static LARGEST: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: every call is passed on to the system allocator unchanged.
unsafe impl GlobalAlloc for PeakAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = LARGEST.try_with(|c| c.set(c.get().max(layout.size())));
        // SAFETY: the caller's layout, passed on.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: the caller's pointer and layout, passed on.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = LARGEST.try_with(|c| c.set(c.get().max(new_size)));
        // SAFETY: the caller's pointer, layout and size, passed on.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: PeakAllocator = PeakAllocator;

/// Largest single allocation made while running `f` on this thread.
fn largest_allocation<T>(f: impl FnOnce() -> T) -> (T, usize) {
    LARGEST.with(|c| c.set(0));
    let out = f();
    (out, LARGEST.with(Cell::get))
}

/// A file in a fresh temporary folder, removed at drop.
struct TempFile(PathBuf);

impl TempFile {
    fn new(name: &str, bytes: &[u8]) -> TempFile {
        let dir = std::env::temp_dir().join(format!("mft-import-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        std::fs::write(&path, bytes).unwrap();
        TempFile(path)
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(self.0.parent().unwrap());
    }
}

// ---------------------------------------------------------------- test surfaces

#[test]
fn shared_stl_meshes_read_with_the_documented_triangle_counts() {
    for (name, triangles) in [
        ("quarter_ellipsoid.stl", 3584),
        ("winglet_holes.stl", 9211),
        ("cylinder_patch.stl", 4800),
        ("sphere_patch.stl", 3872),
        ("plate_holes.stl", 1911),
        ("winglet_scan.stl", 9220),
    ] {
        let mesh = read_file(&mesh_path(name)).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(mesh.triangles.len(), triangles, "{name}");
        assert_eq!(mesh.positions.len(), 3 * triangles, "{name}: STL gives 3 fresh vertices per facet");
        assert!(mesh
            .triangles
            .iter()
            .enumerate()
            .all(|(f, t)| *t == [3 * f as u32, 3 * f as u32 + 1, 3 * f as u32 + 2]));
    }
}

#[test]
fn cylinder_patch_vertices_lie_on_its_cylinder() {
    // (400 sin θ, y, 400 cos θ), |θ| ≤ 60°, 0 ≤ y ≤ 1000: stored as f32.
    let mesh = read_file(&mesh_path("cylinder_patch.stl")).unwrap();
    for p in &mesh.positions {
        assert!(((p.x * p.x + p.z * p.z).sqrt() - 400.0).abs() < 1e-3, "{p}");
        assert!((-1e-3..=1000.0 + 1e-3).contains(&p.y), "{p}");
        assert!(p.x.atan2(p.z).abs() <= 60f64.to_radians() + 1e-6, "{p}");
    }
}

// ---------------------------------------------------------------- round trips

/// A small irregular mesh: a pentagon fan and a triangle, coordinates exact in f32.
fn tiny_mesh() -> RawMesh {
    let positions = (0..6)
        .map(|k| {
            let t = k as f32 * 1.1;
            DVec3::new((t.cos() * 3.7) as f64, (t.sin() * 2.3) as f64, ((k as f32) * -0.3) as f64)
        })
        .collect();
    RawMesh { positions, triangles: vec![[0, 1, 2], [0, 2, 3], [0, 3, 4], [5, 4, 3]] }
}

fn corners(mesh: &RawMesh) -> Vec<DVec3> {
    mesh.triangles.iter().flatten().map(|&i| mesh.positions[i as usize]).collect()
}

fn write_binary_stl(mesh: &RawMesh, header: &str) -> Vec<u8> {
    let mut bytes = format!("{header:<80}").into_bytes();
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

fn write_ascii_stl(mesh: &RawMesh) -> Vec<u8> {
    let mut s = String::from("solid tiny\n");
    for t in &mesh.triangles {
        s += "  facet normal 0 0 1\n    outer loop\n";
        for &i in t {
            let p = mesh.positions[i as usize];
            s += &format!("      vertex {} {} {}\n", p.x, p.y, p.z);
        }
        s += "    endloop\n  endfacet\n";
    }
    (s + "endsolid tiny\n").into_bytes()
}

/// PLY with double x, a float y, an extra uchar, double z, and all faces
/// in one element; `encoding` is "ascii", "binary_little_endian" or
/// "binary_big_endian". Faces 0..3 are written as one pentagon.
fn write_ply(mesh: &RawMesh, encoding: &str) -> Vec<u8> {
    let mut bytes = format!(
        "ply\nformat {encoding} 1.0\ncomment round trip\nelement vertex {}\nproperty double x\nproperty float y\nproperty uchar red\nproperty double z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n",
        mesh.positions.len()
    )
    .into_bytes();
    let faces: [&[i32]; 2] = [&[0, 1, 2, 3, 4], &[5, 4, 3]];
    let big = encoding == "binary_big_endian";
    macro_rules! put {
        ($v:expr) => {
            bytes.extend(if big { $v.to_be_bytes() } else { $v.to_le_bytes() })
        };
    }
    for p in &mesh.positions {
        if encoding == "ascii" {
            bytes.extend(format!("{} {} 255 {}\n", p.x, p.y as f32, p.z).bytes());
        } else {
            put!(p.x);
            put!(p.y as f32);
            bytes.push(255);
            put!(p.z);
        }
    }
    for face in faces {
        if encoding == "ascii" {
            let list: Vec<String> = face.iter().map(ToString::to_string).collect();
            bytes.extend(format!("{} {}\n", face.len(), list.join(" ")).bytes());
        } else {
            bytes.push(face.len() as u8);
            for &i in face {
                put!(i);
            }
        }
    }
    bytes
}

/// OBJ with the four face forms, negative indices and ignored statements.
fn write_obj(mesh: &RawMesh) -> Vec<u8> {
    let mut s = String::from("# round trip\no tiny\n");
    for p in &mesh.positions {
        s += &format!("v {} {} {}\nvn 0 0 1\nvt 0.5 0.5\n", p.x, p.y, p.z);
    }
    s += "usemtl a\ns off\n";
    s += "f 1 2/1 3//1 4/1/1 5\n";
    s += "f -1 -2/3 -3//3\n";
    s.into_bytes()
}

#[test]
fn binary_and_ascii_stl_round_trip_exactly() {
    let mesh = tiny_mesh();
    for (bytes, what) in [(write_binary_stl(&mesh, "binary"), "binary"), (write_ascii_stl(&mesh), "ascii")] {
        let back = read_bytes(&bytes, "tiny.stl").unwrap();
        assert_eq!(back.positions, corners(&mesh), "{what}");
        assert_eq!(back.triangles, vec![[0, 1, 2], [3, 4, 5], [6, 7, 8], [9, 10, 11]], "{what}");
    }
}

#[test]
fn binary_stl_whose_header_starts_with_solid_reads_as_binary() {
    let mesh = tiny_mesh();
    let bytes = write_binary_stl(&mesh, "solid tiny exported by a CAD tool");
    assert!(bytes.starts_with(b"solid"));
    assert_eq!(read_bytes(&bytes, "solid.stl").unwrap().positions, corners(&mesh));
    assert_eq!(read_bytes(&bytes, "no-extension").unwrap().positions, corners(&mesh));
}

#[test]
fn ply_round_trips_exactly_in_ascii_and_both_byte_orders() {
    let mesh = tiny_mesh();
    for encoding in ["ascii", "binary_little_endian", "binary_big_endian"] {
        let back = read_bytes(&write_ply(&mesh, encoding), "tiny.ply").unwrap();
        assert_eq!(back, mesh, "{encoding}");
    }
}

#[test]
fn obj_round_trips_exactly() {
    let mesh = tiny_mesh();
    assert_eq!(read_bytes(&write_obj(&mesh), "tiny.obj").unwrap(), mesh);
}

#[test]
fn files_on_disk_read_by_extension_and_by_content() {
    let mesh = tiny_mesh();
    let ply = TempFile::new("tiny.PLY", &write_ply(&mesh, "binary_little_endian"));
    assert_eq!(read_file(&ply.0).unwrap(), mesh);
    let sniffed = TempFile::new("tiny-scan", &write_obj(&mesh));
    assert_eq!(read_file(&sniffed.0).unwrap(), mesh);
    // The extension wins over the content: an OBJ named .stl is read as STL.
    let wrong = TempFile::new("tiny.stl", &write_obj(&mesh));
    assert!(read_file(&wrong.0).is_err());
    assert_eq!(read_bytes_as(&write_obj(&mesh), "tiny.stl", Format::Obj).unwrap(), mesh);
}

#[test]
fn fuzz_seed_corpus_files_all_read() {
    let dir = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/fuzz/corpus"));
    let mut seeds = 0;
    for (target, format) in
        [("stl", Some(Format::Stl)), ("ply", Some(Format::Ply)), ("obj", Some(Format::Obj)), ("sniff", None)]
    {
        for entry in std::fs::read_dir(dir.join(target)).unwrap() {
            let path = entry.unwrap().path();
            if !path.file_name().unwrap().to_string_lossy().starts_with("seed-") {
                continue;
            }
            let bytes = std::fs::read(&path).unwrap();
            let name = path.display().to_string();
            let mesh = match format {
                Some(format) => read_bytes_as(&bytes, &name, format),
                None => read_bytes(&bytes, &name),
            };
            assert!(mesh.is_ok_and(|m| !m.triangles.is_empty()), "{name}");
            seeds += 1;
        }
    }
    assert!(seeds >= 12, "{seeds} seeds");
}

// ---------------------------------------------------------------- errors

/// Writes `bytes` as `name`, reads it, and checks the one-line message names the file.
fn read_error(name: &str, bytes: &[u8]) -> MeshError {
    let file = TempFile::new(name, bytes);
    let err = read_file(&file.0).expect_err(name);
    let text = err.to_string();
    assert!(text.starts_with(&file.0.display().to_string()), "{text}");
    assert!(!text.contains('\n'), "{text}");
    err
}

#[test]
fn empty_file_is_an_empty_error() {
    for name in ["e.stl", "e.ply", "e.obj", "e"] {
        assert!(matches!(read_error(name, b""), MeshError::Empty { .. }), "{name}");
    }
}

#[test]
fn truncated_files_are_truncated_or_header_mismatch_errors() {
    let mesh = tiny_mesh();
    let stl = write_binary_stl(&mesh, "x");
    assert!(matches!(read_error("cut.stl", &stl[..stl.len() - 20]), MeshError::HeaderMismatch { .. }));
    assert!(matches!(read_error("stub.stl", &stl[..83]), MeshError::Truncated { .. }));
    let ascii = write_ascii_stl(&mesh);
    assert!(matches!(read_error("cut-ascii.stl", &ascii[..ascii.len() - 40]), MeshError::Truncated { .. }));
    let ply = write_ply(&mesh, "binary_little_endian");
    // Cut inside the face lists: the minimum sizes still fit, the data does not.
    assert!(matches!(read_error("cut.ply", &ply[..ply.len() - 3]), MeshError::Truncated { .. }));
    // Cut inside the vertices: the header's counts no longer fit at all.
    assert!(matches!(read_error("cut2.ply", &ply[..ply.len() - 40]), MeshError::HeaderMismatch { .. }));
    let text = write_ply(&mesh, "ascii");
    assert!(matches!(read_error("cut.ply", &text[..text.len() - 4]), MeshError::Truncated { .. }));
}

#[test]
fn lying_headers_fail_fast_without_allocating_their_claims() {
    let mut stl = write_binary_stl(&tiny_mesh(), "solid liar");
    stl[80..84].copy_from_slice(&4_000_000_000u32.to_le_bytes());
    let (err, largest) = largest_allocation(|| read_bytes(&stl, "liar.stl"));
    assert!(matches!(err, Err(MeshError::HeaderMismatch { .. })), "{err:?}");
    assert!(largest < 1 << 20, "allocated {largest} bytes");

    let mut ply = b"ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000\nproperty float x\nproperty float y\nproperty float z\nelement face 1000000000000\nproperty list uchar int vertex_indices\nend_header\n".to_vec();
    ply.extend([0u8; 1000]);
    let (err, largest) = largest_allocation(|| read_bytes(&ply, "liar.ply"));
    assert!(matches!(&err, Err(MeshError::HeaderMismatch { file, .. }) if file == "liar.ply"), "{err:?}");
    assert!(largest < 1 << 20, "allocated {largest} bytes");

    let ascii = String::from_utf8(ply[..ply.len() - 1000].to_vec()).unwrap().replace("binary_little_endian", "ascii")
        + "0 0 0\n";
    let (err, largest) = largest_allocation(|| read_bytes(ascii.as_bytes(), "liar-ascii.ply"));
    assert!(matches!(err, Err(MeshError::HeaderMismatch { .. })), "{err:?}");
    assert!(largest < 1 << 20, "allocated {largest} bytes");
}

#[test]
fn a_list_claiming_four_billion_indices_fails_without_allocating_them() {
    let mut ply = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uint int vertex_indices\nend_header\n".to_vec();
    ply.extend([0u8; 36]);
    ply.extend(u32::MAX.to_le_bytes());
    ply.extend([0u8; 12]);
    let (err, largest) = largest_allocation(|| read_bytes(&ply, "biglist.ply"));
    assert!(matches!(err, Err(MeshError::Truncated { .. })), "{err:?}");
    assert!(largest < 1 << 20, "allocated {largest} bytes");
}

#[test]
fn nan_and_infinite_coordinates_are_non_finite_errors() {
    let mut mesh = tiny_mesh();
    mesh.positions[2].y = f64::NAN;
    assert!(matches!(read_error("nan.stl", &write_binary_stl(&mesh, "")), MeshError::NonFinite { .. }));
    assert!(matches!(read_error("nan.ply", &write_ply(&mesh, "binary_big_endian")), MeshError::NonFinite { .. }));
    mesh.positions[2].y = f64::INFINITY;
    assert!(matches!(read_error("inf.obj", &write_obj(&mesh)), MeshError::NonFinite { .. }));
    assert!(matches!(read_error("inf.stl", &write_ascii_stl(&mesh)), MeshError::NonFinite { .. }));
}

#[test]
fn face_indices_out_of_range_are_errors_with_the_place() {
    let obj = String::from_utf8(write_obj(&tiny_mesh())).unwrap().replace("f 1 2/1", "f 7 2/1");
    let line = obj.lines().position(|l| l.starts_with("f 7")).unwrap() + 1;
    let err = read_error("range.obj", obj.as_bytes());
    assert_eq!(
        err.to_string(),
        format!(
            "{}: vertex index 7 at line {line} is out of range (the file has 6 vertices)",
            std::env::temp_dir().join(format!("mft-import-{}-range.obj/range.obj", std::process::id())).display()
        )
    );
    let mut ply = write_ply(&tiny_mesh(), "binary_little_endian");
    let n = ply.len();
    ply[n - 4..].copy_from_slice(&6i32.to_le_bytes());
    let err = read_error("range.ply", &ply);
    assert!(matches!(&err, MeshError::IndexOutOfRange { at, index: 6, vertices: 6, .. } if at == "face 1"), "{err}");
}

#[test]
fn files_without_triangles_are_no_triangle_errors() {
    let empty_stl = write_binary_stl(&RawMesh::default(), "solid nothing");
    assert!(matches!(read_error("none.stl", &empty_stl), MeshError::NoTriangles { facets: 0, .. }));
    assert!(matches!(read_error("none.obj", b"# just points\nv 0 0 0\nv 1 1 1\n"), MeshError::NoTriangles { .. }));
    let cloud = b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n1 1 1\n";
    assert!(matches!(read_error("cloud.ply", cloud), MeshError::NoTriangles { .. }));
}

#[test]
fn unknown_format_is_an_unknown_format_error() {
    assert!(matches!(read_error("photo", &[0x89, b'P', b'N', b'G', 0, 1, 2]), MeshError::UnknownFormat { .. }));
    assert!(matches!(read_error("readme.txt", b"just some words\n"), MeshError::UnknownFormat { .. }));
}
