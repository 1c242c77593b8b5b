//! STL reader, binary and ASCII: three fresh vertices per facet, stored
//! normals ignored (the mesh recomputes them). Binary is recognised by its
//! size (84 + 50·n bytes), never by a leading `solid`.

use super::{parse_f64, show, RawMesh, Source, Tokens};
use crate::mesh::MeshError;
use glam::DVec3;

const HEADER: usize = 84;
const FACET: usize = 50;

/// Facet count stored in a binary header, if the file is long enough to have one.
fn header_count(bytes: &[u8]) -> Option<u32> {
    let count = bytes.get(80..HEADER)?;
    Some(u32::from_le_bytes(count.try_into().ok()?))
}

/// True if the size is exactly what the binary header's facet count implies.
pub(super) fn is_binary(bytes: &[u8]) -> bool {
    header_count(bytes).is_some_and(|n| HEADER as u64 + FACET as u64 * n as u64 == bytes.len() as u64)
}

/// True if the file starts (after whitespace) with `solid` and its first
/// bytes are text: no NUL or other control bytes, as binary data has.
pub(super) fn looks_ascii(bytes: &[u8]) -> bool {
    let start = bytes.iter().position(|b| !b.is_ascii_whitespace()).unwrap_or(bytes.len());
    let head = &bytes[start..];
    let starts_with_solid = head.len() >= 5 && head[..5].eq_ignore_ascii_case(b"solid");
    starts_with_solid && is_text(bytes)
}

/// True if the first 512 bytes hold no NUL or other control byte but whitespace.
fn is_text(bytes: &[u8]) -> bool {
    let text = |&b: &u8| b >= 0x20 || matches!(b, b'\t' | b'\n' | b'\r' | 0x0c);
    bytes.iter().take(512).all(text)
}

/// Reads binary or ASCII STL.
pub(super) fn read(bytes: &[u8], source: &Source) -> Result<RawMesh, MeshError> {
    if is_binary(bytes) {
        return read_binary(bytes, source);
    }
    if looks_ascii(bytes) {
        return read_ascii(bytes, source);
    }
    match header_count(bytes) {
        _ if is_text(bytes) => {
            Err(source
                .malformed("not STL: text that does not start with `solid`, and its size does not fit a binary STL"))
        }
        None => Err(source.truncated(format!(
            "{} bytes: not ASCII STL (no leading `solid`) and shorter than the 84-byte binary STL header",
            bytes.len()
        ))),
        Some(n) => Err(source.header_mismatch(format!(
            "binary STL header claims {n} facets (84 + 50·{n} = {} bytes) but the file has {} bytes",
            HEADER as u64 + FACET as u64 * n as u64,
            bytes.len()
        ))),
    }
}

/// Binary STL: 80-byte header, u32 facet count, then per facet a normal,
/// three vertices (f32 little-endian) and a 2-byte attribute. The caller
/// has checked the size, so the facet count is backed by the bytes.
fn read_binary(bytes: &[u8], source: &Source) -> Result<RawMesh, MeshError> {
    let facets = (bytes.len() - HEADER) / FACET;
    if facets == 0 {
        return Err(source.no_triangles(0));
    }
    if facets > u32::MAX as usize / 3 {
        return Err(source.malformed(format!("{facets} facets need more vertex indices than 32 bits hold")));
    }
    let mut positions = Vec::with_capacity(3 * facets);
    for facet in bytes[HEADER..].chunks_exact(FACET) {
        let corners: &[u8; 36] = facet[12..48].try_into().expect("a facet is 50 bytes");
        for corner in corners.chunks_exact(12) {
            let c = |k: usize| f32::from_le_bytes([corner[k], corner[k + 1], corner[k + 2], corner[k + 3]]) as f64;
            positions.push(DVec3::new(c(0), c(4), c(8)));
        }
    }
    if let Some(i) = positions.iter().position(|p| !p.is_finite()) {
        let (f, v) = (i / 3, i % 3);
        return Err(
            source.non_finite(format!("facet {f} vertex {v} (byte offset {})", HEADER + FACET * f + 12 + 12 * v))
        );
    }
    let triangles = (0..facets as u32).map(|f| [3 * f, 3 * f + 1, 3 * f + 2]).collect();
    Ok(RawMesh { positions, triangles })
}

/// ASCII STL: one or more `solid … endsolid` blocks of
/// `facet normal … outer loop vertex×3 endloop endfacet`.
fn read_ascii(bytes: &[u8], source: &Source) -> Result<RawMesh, MeshError> {
    let mut tokens = Tokens::new(bytes);
    let mut mesh = RawMesh::default();
    while let Some(token) = tokens.next_token() {
        if !token.eq_ignore_ascii_case(b"solid") {
            return Err(source.malformed(format!("line {}: expected `solid`, found `{}`", tokens.line(), show(token))));
        }
        let solid_line = tokens.line();
        tokens.skip_line();
        read_solid(&mut tokens, solid_line, &mut mesh, source)?;
    }
    if mesh.triangles.is_empty() {
        return Err(source.no_triangles(0));
    }
    Ok(mesh)
}

/// The facets of one solid, up to and including its `endsolid` line.
fn read_solid(tokens: &mut Tokens, solid_line: usize, mesh: &mut RawMesh, source: &Source) -> Result<(), MeshError> {
    loop {
        let Some(token) = tokens.next_token() else {
            return Err(source.truncated(format!("the solid at line {solid_line} has no `endsolid`")));
        };
        if token.eq_ignore_ascii_case(b"endsolid") {
            tokens.skip_line();
            return Ok(());
        }
        if !token.eq_ignore_ascii_case(b"facet") {
            return Err(source.malformed(format!(
                "line {}: expected `facet` or `endsolid`, found `{}`",
                tokens.line(),
                show(token)
            )));
        }
        read_facet(tokens, mesh, source)?;
    }
}

/// One facet after its `facet` keyword, up to and including `endfacet`.
fn read_facet(tokens: &mut Tokens, mesh: &mut RawMesh, source: &Source) -> Result<(), MeshError> {
    let facet_line = tokens.line();
    let ended = || source.truncated(format!("ended inside the facet at line {facet_line}"));
    let expect = |tokens: &mut Tokens, word: &str| -> Result<(), MeshError> {
        let token = tokens.next_token().ok_or_else(ended)?;
        if token.eq_ignore_ascii_case(word.as_bytes()) {
            Ok(())
        } else {
            Err(source.malformed(format!("line {}: expected `{word}`, found `{}`", tokens.line(), show(token))))
        }
    };
    let mut token = tokens.next_token().ok_or_else(ended)?;
    if token.eq_ignore_ascii_case(b"normal") {
        for _ in 0..3 {
            tokens.next_token().ok_or_else(ended)?;
        }
        token = tokens.next_token().ok_or_else(ended)?;
    }
    if !token.eq_ignore_ascii_case(b"outer") {
        return Err(source.malformed(format!(
            "line {}: expected `outer loop`, found `{}`",
            tokens.line(),
            show(token)
        )));
    }
    expect(tokens, "loop")?;
    let first = mesh.positions.len();
    loop {
        let token = tokens.next_token().ok_or_else(ended)?;
        if token.eq_ignore_ascii_case(b"endloop") {
            break;
        }
        if !token.eq_ignore_ascii_case(b"vertex") {
            return Err(source.malformed(format!(
                "line {}: expected `vertex` or `endloop`, found `{}`",
                tokens.line(),
                show(token)
            )));
        }
        let line = tokens.line();
        let mut p = [0.0; 3];
        for c in &mut p {
            let token = tokens.next_token().ok_or_else(ended)?;
            *c = parse_f64(token).ok_or_else(|| {
                source.malformed(format!("line {}: `{}` is not a number", tokens.line(), show(token)))
            })?;
        }
        mesh.positions.push(source.finite(DVec3::from(p), || format!("line {line}"))?);
    }
    let corners = mesh.positions.len() - first;
    if corners != 3 {
        return Err(source.malformed(format!("the facet at line {facet_line} has {corners} vertices, not 3")));
    }
    if mesh.positions.len() > u32::MAX as usize {
        return Err(source.malformed("more vertices than 32-bit indices hold"));
    }
    let f = first as u32;
    mesh.triangles.push([f, f + 1, f + 2]);
    expect(tokens, "endfacet")
}

#[cfg(test)]
mod tests {
    use super::super::{read_bytes, read_bytes_as, Format};
    use super::*;

    fn binary(header: &[u8], facets: &[[[f32; 3]; 3]]) -> Vec<u8> {
        let mut bytes = vec![0u8; 80];
        bytes[..header.len()].copy_from_slice(header);
        bytes.extend((facets.len() as u32).to_le_bytes());
        for facet in facets {
            bytes.extend([0u8; 12]);
            for c in facet.iter().flatten() {
                bytes.extend(c.to_le_bytes());
            }
            bytes.extend([0u8; 2]);
        }
        bytes
    }

    const TRI: [[f32; 3]; 3] = [[0.0, 0.0, 0.0], [1.5, 0.0, 0.0], [0.0, 2.25, -1.0]];

    #[test]
    fn binary_with_solid_header_reads_as_binary() {
        let header = format!("{:<80}", "solid exported by some CAD tool");
        let bytes = binary(header.as_bytes(), &[TRI, TRI]);
        assert!(bytes.starts_with(b"solid exported"));
        let mesh = read_bytes(&bytes, "part.stl").unwrap();
        assert_eq!(mesh.triangles, vec![[0, 1, 2], [3, 4, 5]]);
        assert_eq!(mesh.positions[5], DVec3::new(0.0, 2.25, -1.0));
    }

    #[test]
    fn ascii_tolerates_crlf_tabs_case_and_several_solids() {
        let text = b"  solid  one\r\n\tfacet normal 0 0 1\r\n outer loop\r\n  vertex 0 0 0\r\n  vertex 1 0 0\r\n\r\n  vertex 0 1e0 0\r\n endloop\r\nendfacet\r\nendsolid one\r\nSOLID two\nFACET NORMAL nan nan nan\nOUTER LOOP\nVERTEX 0 0 1\nVERTEX 1 0 1\nVERTEX 0 1 1\nENDLOOP\nENDFACET\nENDSOLID";
        let mesh = read_bytes_as(text, "t.stl", Format::Stl).unwrap();
        assert_eq!(mesh.triangles, vec![[0, 1, 2], [3, 4, 5]]);
        assert_eq!(mesh.positions[2], DVec3::new(0.0, 1.0, 0.0));
        assert_eq!(mesh.positions[5], DVec3::new(0.0, 1.0, 1.0));
    }

    #[test]
    fn ascii_facet_with_four_vertices_names_its_line() {
        let text = b"solid q\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 1 0\nendloop\nendfacet\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 1 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid q\n";
        let err = read_bytes(text, "quad.stl").unwrap_err();
        assert_eq!(err.to_string(), "quad.stl: the facet at line 9 has 4 vertices, not 3");
    }

    #[test]
    fn ascii_cut_inside_a_facet_is_truncated() {
        let text = b"solid q\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0";
        let err = read_bytes(text, "cut.stl").unwrap_err();
        assert_eq!(
            err,
            MeshError::Truncated { file: "cut.stl".into(), reason: "ended inside the facet at line 2".into() }
        );
        let err = read_bytes(b"solid q\n", "nofacet.stl").unwrap_err();
        assert!(matches!(err, MeshError::Truncated { .. }), "{err}");
    }

    #[test]
    fn ascii_bad_number_and_nan_vertex_are_errors_with_line() {
        let bad = b"solid q\nfacet normal 0 0 1\nouter loop\nvertex 0 0 zero\n";
        assert_eq!(read_bytes(bad, "b.stl").unwrap_err().to_string(), "b.stl: line 4: `zero` is not a number");
        let nan = b"solid q\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex nan 0 0\n";
        assert_eq!(
            read_bytes(nan, "n.stl").unwrap_err(),
            MeshError::NonFinite { file: "n.stl".into(), at: "line 5".into() }
        );
    }

    #[test]
    fn ascii_with_empty_solid_has_no_triangles() {
        let err = read_bytes(b"solid empty\nendsolid empty\n", "e.stl").unwrap_err();
        assert_eq!(err, MeshError::NoTriangles { file: "e.stl".into(), facets: 0 });
    }

    #[test]
    fn binary_infinite_coordinate_names_facet_and_offset() {
        let mut facet = TRI;
        facet[1][2] = f32::INFINITY;
        let err = read_bytes(&binary(b"", &[TRI, facet]), "inf.stl").unwrap_err();
        assert_eq!(
            err,
            MeshError::NonFinite { file: "inf.stl".into(), at: "facet 1 vertex 1 (byte offset 158)".into() }
        );
    }

    #[test]
    fn binary_header_claiming_four_billion_facets_fails_fast() {
        let mut bytes = binary(b"", &[TRI]);
        bytes[80..84].copy_from_slice(&4_000_000_000u32.to_le_bytes());
        let err = read_bytes(&bytes, "huge.stl").unwrap_err();
        assert!(matches!(&err, MeshError::HeaderMismatch { file, .. } if file == "huge.stl"), "{err}");
        assert!(err.to_string().contains("4000000000 facets"), "{err}");
    }

    #[test]
    fn text_without_solid_is_malformed_not_a_binary_size_mismatch() {
        let err = read_bytes(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "obj-named.stl").unwrap_err();
        assert!(matches!(&err, MeshError::Malformed { file, .. } if file == "obj-named.stl"), "{err}");
    }

    #[test]
    fn binary_cut_short_is_a_header_mismatch_and_tiny_file_is_truncated() {
        let bytes = binary(b"", &[TRI, TRI]);
        let err = read_bytes(&bytes[..bytes.len() - 7], "short.stl").unwrap_err();
        assert!(matches!(err, MeshError::HeaderMismatch { .. }), "{err}");
        let err = read_bytes(&bytes[..40], "tiny.stl").unwrap_err();
        assert!(matches!(&err, MeshError::Truncated { file, .. } if file == "tiny.stl"), "{err}");
    }

    #[test]
    fn binary_with_zero_facets_has_no_triangles() {
        let err = read_bytes(&binary(b"", &[]), "zero.stl").unwrap_err();
        assert_eq!(err, MeshError::NoTriangles { file: "zero.stl".into(), facets: 0 });
    }
}
