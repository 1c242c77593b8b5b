//! Wavefront OBJ reader: `v` positions and `f` polygons (`a`, `a/b`, `a//c`,
//! `a/b/c`, negative indices relative to the vertices so far),
//! fan-triangulated; every other statement is ignored.

use super::{parse_f64, parse_i64, push_fan, show, RawMesh, Source};
use crate::mesh::MeshError;
use glam::DVec3;

/// Statements an OBJ file may start a line with (for sniffing).
const KEYWORDS: &[&[u8]] = &[
    b"v", b"vt", b"vn", b"vp", b"f", b"l", b"p", b"o", b"g", b"s", b"usemtl", b"mtllib", b"cstype", b"deg", b"curv",
    b"surf", b"parm", b"end", b"mg",
];

/// The lines of a file without their end (`\n` or `\r\n`), numbered from 1,
/// with comments (`#` to the end of the line) removed.
fn lines(bytes: &[u8]) -> impl Iterator<Item = (usize, &[u8])> {
    bytes.split(|&b| b == b'\n').enumerate().map(|(i, line)| {
        let line = line.split(|&b| b == b'#').next().unwrap_or(line);
        (i + 1, line)
    })
}

fn words(line: &[u8]) -> impl Iterator<Item = &[u8]> {
    line.split(u8::is_ascii_whitespace).filter(|w| !w.is_empty())
}

/// True if the first lines are text statements of OBJ and one is a `v`.
pub(super) fn looks_like_obj(bytes: &[u8]) -> bool {
    let window = &bytes[..bytes.len().min(4096)];
    let complete = match window.iter().rposition(|&b| b == b'\n') {
        Some(end) if window.len() < bytes.len() => &window[..end],
        _ => window,
    };
    if std::str::from_utf8(complete).is_err() || complete.iter().any(|&b| b < 0x20 && !b.is_ascii_whitespace()) {
        return false;
    }
    let mut has_vertex = false;
    for (_, line) in lines(complete) {
        if let Some(keyword) = words(line).next() {
            if !KEYWORDS.contains(&keyword) {
                return false;
            }
            has_vertex |= keyword == b"v";
        }
    }
    has_vertex
}

/// Reads an OBJ file. Positive indices may refer to vertices defined later.
pub(super) fn read(bytes: &[u8], source: &Source) -> Result<RawMesh, MeshError> {
    let vertex_lines = lines(bytes).filter(|(_, line)| words(line).next() == Some(b"v")).count();
    let mut mesh = RawMesh { positions: Vec::with_capacity(vertex_lines), triangles: Vec::new() };
    let mut polygon = Vec::new();
    let mut faces = 0;
    for (n, line) in lines(bytes) {
        let mut words = words(line);
        match words.next() {
            Some(b"v") => mesh.positions.push(read_vertex(words, n, source)?),
            Some(b"f") => {
                polygon.clear();
                for word in words {
                    polygon.push(read_index(word, n, mesh.positions.len(), vertex_lines, source)?);
                }
                if polygon.len() < 3 {
                    return Err(source.malformed(format!("line {n}: a face needs at least 3 vertices")));
                }
                push_fan(&mut mesh.triangles, &polygon);
                faces += 1;
            }
            _ => {}
        }
    }
    if mesh.triangles.is_empty() {
        return Err(source.no_triangles(faces));
    }
    Ok(mesh)
}

/// `v x y z [w]` (some writers add r g b): the first three numbers.
fn read_vertex<'a>(mut words: impl Iterator<Item = &'a [u8]>, n: usize, source: &Source) -> Result<DVec3, MeshError> {
    let mut p = [0.0; 3];
    for c in &mut p {
        let word = words.next().ok_or_else(|| source.malformed(format!("line {n}: a vertex needs 3 coordinates")))?;
        *c = parse_f64(word).ok_or_else(|| source.malformed(format!("line {n}: `{}` is not a number", show(word))))?;
    }
    source.finite(DVec3::from(p), || format!("line {n}"))
}

/// The vertex of one face corner `a`, `a/b`, `a//c` or `a/b/c`, 0-based.
/// Negative indices count back from the `defined` vertices so far.
fn read_index(word: &[u8], n: usize, defined: usize, total: usize, source: &Source) -> Result<u32, MeshError> {
    let first = word.split(|&b| b == b'/').next().unwrap_or(word);
    let index = parse_i64(first)
        .ok_or_else(|| source.malformed(format!("line {n}: `{}` is not a vertex index", show(word))))?;
    let resolved = match index {
        0 => return Err(source.malformed(format!("line {n}: vertex index 0 (OBJ counts from 1)"))),
        i if i > 0 => i - 1,
        i => defined as i64 + i,
    };
    if resolved < 0 || resolved >= total as i64 || resolved > u32::MAX as i64 {
        let vertices = if index < 0 { defined } else { total };
        return Err(source.index_out_of_range(format!("line {n}"), index, vertices));
    }
    Ok(resolved as u32)
}

#[cfg(test)]
mod tests {
    use super::super::{read_bytes, Format};
    use super::*;

    #[test]
    fn all_face_forms_and_negative_indices_give_the_same_vertices() {
        let text = b"# cube corner\r\nmtllib a.mtl\r\no part\r\nv 0 0 0\r\nv 1 0 0 1.0\r\nv 1 1 0\r\nv 0 1 0 0.5 0.5 0.5\r\nvt 0 0\r\nvn 0 0 1\r\ng top\r\nusemtl steel\r\ns off\r\nf 1 2 3\r\nf 1/1 3/1 4/1\r\nf 1//1 2//1 3//1\r\nf -4/1/1 -2/1/1 -1/1/1 # trailing comment\r\n";
        let mesh = read_bytes(text, "c.obj").unwrap();
        assert_eq!(mesh.positions.len(), 4);
        assert_eq!(mesh.triangles, vec![[0, 1, 2], [0, 2, 3], [0, 1, 2], [0, 2, 3]]);
        assert_eq!(Format::sniff(text), Some(Format::Obj));
    }

    #[test]
    fn polygon_is_fan_triangulated_and_forward_references_are_allowed() {
        let mesh = read_bytes(b"f 1 2 3 4 5\nv 0 0 0\nv 1 0 0\nv 2 1 0\nv 1 2 0\nv 0 1 0\n", "p.obj").unwrap();
        assert_eq!(mesh.triangles, vec![[0, 1, 2], [0, 2, 3], [0, 3, 4]]);
    }

    #[test]
    fn index_errors_name_the_line() {
        let err = read_bytes(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", "r.obj").unwrap_err();
        assert_eq!(
            err,
            MeshError::IndexOutOfRange { file: "r.obj".into(), at: "line 4".into(), index: 4, vertices: 3 }
        );
        let err = read_bytes(b"v 0 0 0\nv 1 0 0\nf -1 -2 -3\nv 0 1 0\n", "n.obj").unwrap_err();
        assert_eq!(
            err,
            MeshError::IndexOutOfRange { file: "n.obj".into(), at: "line 3".into(), index: -3, vertices: 2 }
        );
        let err = read_bytes(b"v 0 0 0\nf 0 1 1\n", "z.obj").unwrap_err();
        assert_eq!(err.to_string(), "z.obj: line 2: vertex index 0 (OBJ counts from 1)");
        let err = read_bytes(b"v 0 0 0\nv 1 0 0\nf 1 2\n", "two.obj").unwrap_err();
        assert_eq!(err.to_string(), "two.obj: line 3: a face needs at least 3 vertices");
    }

    #[test]
    fn bad_vertices_are_errors_with_the_line() {
        assert_eq!(
            read_bytes(b"v 0 0\n", "s.obj").unwrap_err().to_string(),
            "s.obj: line 1: a vertex needs 3 coordinates"
        );
        assert_eq!(
            read_bytes(b"\nv 0 inf 0\n", "i.obj").unwrap_err(),
            MeshError::NonFinite { file: "i.obj".into(), at: "line 2".into() }
        );
        assert_eq!(read_bytes(b"v 0 x 0\n", "x.obj").unwrap_err().to_string(), "x.obj: line 1: `x` is not a number");
    }

    #[test]
    fn vertices_without_faces_have_no_triangles() {
        let err = read_bytes(b"v 0 0 0\nv 1 0 0\nl 1 2\n", "l.obj").unwrap_err();
        assert_eq!(err, MeshError::NoTriangles { file: "l.obj".into(), facets: 0 });
    }

    #[test]
    fn sniffing_rejects_text_that_is_not_obj() {
        assert!(!looks_like_obj(b"hello\nv 1 2 3\n"));
        assert!(!looks_like_obj(b"# only a comment\n"));
        assert!(looks_like_obj(b"# c\n\nv 1 2 3\n"));
    }
}
