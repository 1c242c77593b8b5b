//! PLY reader (ascii, binary_little_endian, binary_big_endian): the `vertex`
//! element's x, y, z and the `face` element's `vertex_indices` list,
//! fan-triangulated; every other element and property is skipped.

use super::{parse_f64, parse_i64, push_fan, show, RawMesh, Source, Tokens};
use crate::mesh::MeshError;
use glam::DVec3;

/// How the element data after the header is stored.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Encoding {
    Ascii,
    LittleEndian,
    BigEndian,
}

/// A scalar property type.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(name: &str) -> Option<Scalar> {
        Some(match name {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    fn is_integer(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }

    /// Decodes `b` (exactly `size()` bytes).
    fn decode(self, b: &[u8], big: bool) -> f64 {
        macro_rules! num {
            ($t:ty) => {{
                let a = b.try_into().expect("slice of the type's size");
                (if big { <$t>::from_be_bytes(a) } else { <$t>::from_le_bytes(a) }) as f64
            }};
        }
        match self {
            Scalar::I8 => b[0] as i8 as f64,
            Scalar::U8 => b[0] as f64,
            Scalar::I16 => num!(i16),
            Scalar::U16 => num!(u16),
            Scalar::I32 => num!(i32),
            Scalar::U32 => num!(u32),
            Scalar::F32 => num!(f32),
            Scalar::F64 => num!(f64),
        }
    }
}

/// A property: a scalar, or a list (count type, item type).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    Scalar(Scalar),
    List(Scalar, Scalar),
}

#[derive(Debug)]
struct Property {
    name: String,
    kind: Kind,
}

#[derive(Debug)]
struct Element {
    name: String,
    count: u64,
    properties: Vec<Property>,
}

impl Element {
    /// Bytes per item if it has no list, else `None`.
    fn fixed_size(&self) -> Option<usize> {
        self.properties
            .iter()
            .map(|p| match p.kind {
                Kind::Scalar(t) => Some(t.size()),
                Kind::List(..) => None,
            })
            .sum()
    }

    /// Fewest bytes one item can take in binary (lists empty).
    fn min_binary_size(&self) -> u64 {
        self.properties
            .iter()
            .map(|p| match p.kind {
                Kind::Scalar(t) | Kind::List(t, _) => t.size() as u64,
            })
            .sum()
    }

    fn property(&self, names: &[&str]) -> Option<usize> {
        self.properties.iter().position(|p| names.contains(&p.name.as_str()))
    }
}

#[derive(Debug)]
struct Header {
    encoding: Encoding,
    elements: Vec<Element>,
    /// Byte offset where the element data starts.
    body: usize,
    /// Line number of the first body line (ascii).
    body_line: usize,
}

/// Reads a PLY file.
pub(super) fn read(bytes: &[u8], source: &Source) -> Result<RawMesh, MeshError> {
    let header = parse_header(bytes, source)?;
    check_counts(&header, bytes.len() - header.body, source)?;
    match header.encoding {
        Encoding::Ascii => {
            let tokens = Tokens { bytes, pos: header.body, pos_line: header.body_line, token_line: header.body_line };
            read_elements(&header, &mut AsciiValues { tokens }, source)
        }
        Encoding::LittleEndian | Encoding::BigEndian => {
            let big = header.encoding == Encoding::BigEndian;
            read_elements(&header, &mut BinaryValues { bytes, pos: header.body, big }, source)
        }
    }
}

/// Parses the header lines from `ply` to `end_header`.
fn parse_header(bytes: &[u8], source: &Source) -> Result<Header, MeshError> {
    let mut pos = 0;
    let mut line_no = 0;
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    loop {
        let Some(len) = bytes[pos..].iter().position(|&b| b == b'\n') else {
            return Err(source.truncated("the header has no `end_header` line"));
        };
        let raw = &bytes[pos..pos + len];
        pos += len + 1;
        line_no += 1;
        // Comments may be in any encoding.
        if line_no > 1 && (raw.starts_with(b"comment") || raw.starts_with(b"obj_info")) {
            continue;
        }
        let line = std::str::from_utf8(raw)
            .map_err(|_| source.malformed(format!("line {line_no}: header line is not text")))?
            .trim_end_matches('\r');
        let bad = |what: &str| source.malformed(format!("line {line_no}: {what}: `{}`", show(line.as_bytes())));
        let words: Vec<&str> = line.split_ascii_whitespace().collect();
        if line_no == 1 {
            if line.trim_end() != "ply" {
                return Err(bad("not a PLY file (the first line must be `ply`)"));
            }
            continue;
        }
        match words.as_slice() {
            [] => {}
            ["comment" | "obj_info", ..] => {}
            ["format", name, _version] => {
                encoding = Some(match *name {
                    "ascii" => Encoding::Ascii,
                    "binary_little_endian" => Encoding::LittleEndian,
                    "binary_big_endian" => Encoding::BigEndian,
                    _ => return Err(bad("unknown format")),
                });
            }
            ["element", name, count] => {
                let count = count.parse().map_err(|_| bad("bad element count"))?;
                elements.push(Element { name: name.to_string(), count, properties: Vec::new() });
            }
            ["property", rest @ ..] => {
                let element = elements.last_mut().ok_or_else(|| bad("property before any element"))?;
                let scalar = |name: &str| Scalar::parse(name).ok_or_else(|| bad("unknown property type"));
                let (kind, name) = match rest {
                    ["list", count, item, name] => {
                        let count = scalar(count)?;
                        if !count.is_integer() {
                            return Err(bad("a list count must have an integer type"));
                        }
                        (Kind::List(count, scalar(item)?), name)
                    }
                    [t, name] => (Kind::Scalar(scalar(t)?), name),
                    _ => return Err(bad("bad property line")),
                };
                element.properties.push(Property { name: name.to_string(), kind });
            }
            ["end_header"] => break,
            _ => return Err(bad("unknown header line")),
        }
    }
    let encoding = encoding.ok_or_else(|| source.malformed("the header has no `format` line"))?;
    Ok(Header { encoding, elements, body: pos, body_line: line_no + 1 })
}

/// Checks the header's counts against the bytes there are, before anything
/// is allocated from them: every binary item takes at least its scalars'
/// bytes, every ascii value at least one character and one separator.
fn check_counts(header: &Header, available: usize, source: &Source) -> Result<(), MeshError> {
    let mut needed: u128 = 0;
    for e in &header.elements {
        let per_item = match header.encoding {
            Encoding::Ascii => 2 * e.properties.len() as u128,
            _ => e.min_binary_size() as u128,
        };
        needed += e.count as u128 * per_item;
    }
    // The last ascii value needs no separator after it.
    let needed = if header.encoding == Encoding::Ascii { needed.saturating_sub(1) } else { needed };
    if needed > available as u128 {
        let counts: Vec<String> = header.elements.iter().map(|e| format!("{} {}", e.count, e.name)).collect();
        return Err(source.header_mismatch(format!(
            "{} need at least {needed} bytes of data, the file has {available} after the header",
            counts.join(", ")
        )));
    }
    Ok(())
}

/// Why a value could not be read.
enum ValueError {
    /// The data ended.
    End,
    /// A token that is not a number of the property's type.
    Bad(String),
}

/// The element data, read one value at a time.
trait Values {
    /// A scalar of type `t` as a float.
    fn scalar(&mut self, t: Scalar) -> Result<f64, ValueError>;
    /// A scalar of integer type `t` (list counts and indices).
    fn integer(&mut self, t: Scalar) -> Result<i64, ValueError>;
    /// Skips `items` items of `size` bytes each (binary) or `values` values (ascii).
    fn skip_fixed(&mut self, items: u64, size: usize, values: usize) -> Result<(), ValueError>;
    /// Where the reader is, for messages ("line 12", "byte offset 345").
    fn place(&self) -> String;
    /// Whatever is left after the last element, described, if anything.
    fn leftover(&mut self) -> Option<String>;
}

struct BinaryValues<'a> {
    bytes: &'a [u8],
    pos: usize,
    big: bool,
}

impl BinaryValues<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], ValueError> {
        let b = self.bytes.get(self.pos..self.pos.checked_add(n).ok_or(ValueError::End)?).ok_or(ValueError::End)?;
        self.pos += n;
        Ok(b)
    }
}

impl Values for BinaryValues<'_> {
    fn scalar(&mut self, t: Scalar) -> Result<f64, ValueError> {
        let big = self.big;
        Ok(t.decode(self.take(t.size())?, big))
    }

    fn integer(&mut self, t: Scalar) -> Result<i64, ValueError> {
        if !t.is_integer() {
            return Err(ValueError::Bad(format!("{t:?} value where an integer type is needed")));
        }
        Ok(self.scalar(t)? as i64)
    }

    fn skip_fixed(&mut self, items: u64, size: usize, _values: usize) -> Result<(), ValueError> {
        let n = usize::try_from(items as u128 * size as u128).map_err(|_| ValueError::End)?;
        self.take(n).map(|_| ())
    }

    fn place(&self) -> String {
        format!("byte offset {}", self.pos)
    }

    fn leftover(&mut self) -> Option<String> {
        let left = self.bytes.len() - self.pos;
        (left > 0).then(|| format!("{left} bytes left after the last element"))
    }
}

struct AsciiValues<'a> {
    tokens: Tokens<'a>,
}

impl AsciiValues<'_> {
    fn token(&mut self) -> Result<&[u8], ValueError> {
        self.tokens.next_token().ok_or(ValueError::End)
    }
}

impl Values for AsciiValues<'_> {
    /// A `float` property is single precision: its text is rounded to f32,
    /// as a binary file would store it.
    fn scalar(&mut self, t: Scalar) -> Result<f64, ValueError> {
        let token = self.token()?;
        let value = parse_f64(token).ok_or_else(|| ValueError::Bad(format!("`{}` is not a number", show(token))))?;
        Ok(if t == Scalar::F32 { value as f32 as f64 } else { value })
    }

    fn integer(&mut self, _t: Scalar) -> Result<i64, ValueError> {
        let token = self.token()?;
        parse_i64(token).ok_or_else(|| ValueError::Bad(format!("`{}` is not an integer", show(token))))
    }

    fn skip_fixed(&mut self, items: u64, _size: usize, values: usize) -> Result<(), ValueError> {
        for _ in 0..items as u128 * values as u128 {
            self.token()?;
        }
        Ok(())
    }

    fn place(&self) -> String {
        format!("line {}", self.tokens.line())
    }

    fn leftover(&mut self) -> Option<String> {
        let token = self.tokens.next_token()?;
        Some(format!("line {}: `{}` after the last element", self.tokens.line(), show(token)))
    }
}

/// What an element is to us.
enum Role {
    /// Positions: indices of the x, y, z properties.
    Vertex([usize; 3]),
    /// Polygons: index of the vertex index list.
    Face(usize),
    Other,
}

fn role(element: &Element, source: &Source) -> Result<Role, MeshError> {
    match element.name.as_str() {
        "vertex" => {
            let mut xyz = [0; 3];
            for (slot, axis) in xyz.iter_mut().zip(["x", "y", "z"]) {
                *slot = element
                    .property(&[axis])
                    .filter(|&k| matches!(element.properties[k].kind, Kind::Scalar(_)))
                    .ok_or_else(|| source.malformed(format!("the vertex element has no scalar property `{axis}`")))?;
            }
            Ok(Role::Vertex(xyz))
        }
        "face" => {
            let k = element
                .property(&["vertex_indices", "vertex_index"])
                .ok_or_else(|| source.malformed("the face element has no `vertex_indices` list"))?;
            match element.properties[k].kind {
                Kind::List(_, item) if item.is_integer() => Ok(Role::Face(k)),
                _ => Err(source.malformed("`vertex_indices` must be a list of an integer type")),
            }
        }
        _ => Ok(Role::Other),
    }
}

/// Reads all elements, keeping vertex positions and face polygons.
fn read_elements(header: &Header, values: &mut impl Values, source: &Source) -> Result<RawMesh, MeshError> {
    let vertices = header.elements.iter().find(|e| e.name == "vertex").map_or(0, |e| e.count);
    if header.elements.iter().filter(|e| e.name == "vertex").count() > 1 {
        return Err(source.malformed("more than one vertex element"));
    }
    let vertices = usize::try_from(vertices)
        .ok()
        .filter(|&n| n <= u32::MAX as usize)
        .ok_or_else(|| source.malformed(format!("{vertices} vertices do not fit 32-bit indices")))?;
    let mut mesh = RawMesh::default();
    let mut facets = 0;
    for element in &header.elements {
        // Counts are checked against the file size, so these loops are bounded by its bytes.
        let stop = |e: ValueError, item: u64, values: &dyn Values| match e {
            ValueError::End => source.truncated(format!(
                "the data ends in {} {item} of {} ({})",
                element.name,
                element.count,
                values.place()
            )),
            ValueError::Bad(what) => source.malformed(format!("{} {item}, {}: {what}", element.name, values.place())),
        };
        match role(element, source)? {
            Role::Vertex(xyz) => {
                mesh.positions.reserve_exact(vertices);
                for i in 0..element.count {
                    let p = read_vertex(element, xyz, values).map_err(|e| stop(e, i, &*values))?;
                    mesh.positions.push(source.finite(p, || format!("vertex {i} ({})", values.place()))?);
                }
            }
            Role::Face(list) => {
                mesh.triangles.reserve(element.count as usize);
                let mut polygon = Vec::new();
                for i in 0..element.count {
                    read_face(element, list, values, &mut polygon, vertices)
                        .map_err(|e| stop(e, i, &*values))?
                        .map_err(|index| source.index_out_of_range(format!("face {i}"), index, vertices))?;
                    push_fan(&mut mesh.triangles, &polygon);
                    facets += 1;
                }
            }
            Role::Other => skip_element(element, values).map_err(|e| stop(e, 0, &*values))?,
        }
    }
    if let Some(what) = values.leftover() {
        return Err(source.header_mismatch(what));
    }
    if mesh.triangles.is_empty() {
        return Err(source.no_triangles(facets));
    }
    Ok(mesh)
}

/// One vertex item: its x, y, z; other properties skipped.
fn read_vertex(element: &Element, xyz: [usize; 3], values: &mut impl Values) -> Result<DVec3, ValueError> {
    let mut p = [0.0; 3];
    for (k, property) in element.properties.iter().enumerate() {
        match property.kind {
            Kind::Scalar(t) => {
                let v = values.scalar(t)?;
                if let Some(axis) = xyz.iter().position(|&a| a == k) {
                    p[axis] = v;
                }
            }
            Kind::List(count, item) => skip_list(count, item, values)?,
        }
    }
    Ok(DVec3::from(p))
}

/// One face item into `polygon`; the inner error is an out-of-range index.
fn read_face(
    element: &Element,
    list: usize,
    values: &mut impl Values,
    polygon: &mut Vec<u32>,
    vertices: usize,
) -> Result<Result<(), i64>, ValueError> {
    polygon.clear();
    for (k, property) in element.properties.iter().enumerate() {
        match property.kind {
            Kind::List(count, item) if k == list => {
                let n = list_length(count, values)?;
                for _ in 0..n {
                    let index = values.integer(item)?;
                    if index < 0 || index as u64 >= vertices as u64 {
                        return Ok(Err(index));
                    }
                    polygon.push(index as u32);
                }
            }
            Kind::List(count, item) => skip_list(count, item, values)?,
            Kind::Scalar(t) => {
                values.scalar(t)?;
            }
        }
    }
    Ok(Ok(()))
}

fn list_length(count: Scalar, values: &mut impl Values) -> Result<u64, ValueError> {
    let n = values.integer(count)?;
    u64::try_from(n).map_err(|_| ValueError::Bad(format!("negative list length {n}")))
}

fn skip_list(count: Scalar, item: Scalar, values: &mut impl Values) -> Result<(), ValueError> {
    let n = list_length(count, values)?;
    values.skip_fixed(n, item.size(), 1)
}

/// Skips an element we do not use (edges, materials, ...).
fn skip_element(element: &Element, values: &mut impl Values) -> Result<(), ValueError> {
    if element.properties.is_empty() {
        return Ok(());
    }
    if let Some(size) = element.fixed_size() {
        return values.skip_fixed(element.count, size, element.properties.len());
    }
    for _ in 0..element.count {
        for property in &element.properties {
            match property.kind {
                Kind::Scalar(t) => values.skip_fixed(1, t.size(), 1)?,
                Kind::List(count, item) => skip_list(count, item, values)?,
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::{read_bytes, Format};
    use super::*;

    const SQUARE_HEADER: &str = "element vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";

    fn ascii(body: &str) -> Vec<u8> {
        format!("ply\nformat ascii 1.0\ncomment hand made\n{SQUARE_HEADER}{body}").into_bytes()
    }

    #[test]
    fn ascii_quad_is_fan_triangulated() {
        let mesh = read_bytes(&ascii("0 0 0\n1 0 0\n1 1 0\n0 1 0.5\n4 0 1 2 3\n"), "q.ply").unwrap();
        assert_eq!(mesh.triangles, vec![[0, 1, 2], [0, 2, 3]]);
        assert_eq!(mesh.positions[3], DVec3::new(0.0, 1.0, 0.5));
    }

    /// A big-endian file with shuffled, typed and extra properties, an edge
    /// element with a list before the faces, and a face element with flags.
    #[test]
    fn big_endian_with_any_property_order_and_skipped_elements() {
        let mut bytes = b"ply\r\nformat binary_big_endian 1.0\r\nobj_info test\r\nelement vertex 3\r\nproperty uchar red\r\nproperty double z\r\nproperty list uchar float junk\r\nproperty short y\r\nproperty float x\r\nelement edge 2\r\nproperty list ushort uint ends\r\nproperty int flag\r\nelement face 1\r\nproperty uchar flags\r\nproperty list ushort ushort vertex_index\r\nend_header\r\n".to_vec();
        for (x, y, z) in [(0.5f32, 0i16, 1.0f64), (2.0, -3, 1.0), (0.0, 7, -2.5)] {
            bytes.push(200);
            bytes.extend(z.to_be_bytes());
            bytes.extend([2u8]);
            bytes.extend([1.0f32.to_be_bytes(), 2.0f32.to_be_bytes()].concat());
            bytes.extend(y.to_be_bytes());
            bytes.extend(x.to_be_bytes());
        }
        for _ in 0..2 {
            bytes.extend(2u16.to_be_bytes());
            bytes.extend([0u32.to_be_bytes(), 1u32.to_be_bytes()].concat());
            bytes.extend((-1i32).to_be_bytes());
        }
        bytes.push(9);
        bytes.extend(3u16.to_be_bytes());
        for i in [2u16, 1, 0] {
            bytes.extend(i.to_be_bytes());
        }
        let mesh = read_bytes(&bytes, "be.ply").unwrap();
        assert_eq!(
            mesh.positions,
            vec![DVec3::new(0.5, 0.0, 1.0), DVec3::new(2.0, -3.0, 1.0), DVec3::new(0.0, 7.0, -2.5)]
        );
        assert_eq!(mesh.triangles, vec![[2, 1, 0]]);
    }

    #[test]
    fn header_claiming_a_trillion_vertices_fails_before_allocating() {
        let text = "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
        let mut bytes = text.as_bytes().to_vec();
        bytes.extend([0u8; 64]);
        let err = read_bytes(&bytes, "huge.ply").unwrap_err();
        assert!(matches!(&err, MeshError::HeaderMismatch { file, .. } if file == "huge.ply"), "{err}");
        let err = read_bytes(&ascii("0 0 0\n"), "few.ply").unwrap_err();
        assert!(matches!(err, MeshError::HeaderMismatch { .. }), "{err}");
    }

    #[test]
    fn binary_list_running_past_the_end_is_truncated() {
        let text = format!("ply\nformat binary_little_endian 1.0\n{SQUARE_HEADER}");
        let mut bytes = text.into_bytes();
        bytes.extend([0u8; 48]);
        bytes.push(200); // a 200-gon, with no indices after it
        bytes.extend([0u8; 3]);
        let err = read_bytes(&bytes, "cut.ply").unwrap_err();
        assert!(matches!(&err, MeshError::Truncated { file, .. } if file == "cut.ply"), "{err}");
        assert!(err.to_string().contains("face 0"), "{err}");
    }

    #[test]
    fn out_of_range_and_negative_indices_name_the_face() {
        let err = read_bytes(&ascii("0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 4\n"), "r.ply").unwrap_err();
        assert_eq!(
            err,
            MeshError::IndexOutOfRange { file: "r.ply".into(), at: "face 0".into(), index: 4, vertices: 4 }
        );
        let err = read_bytes(&ascii("0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 -1 2\n"), "n.ply").unwrap_err();
        assert!(matches!(err, MeshError::IndexOutOfRange { index: -1, .. }), "{err}");
    }

    #[test]
    fn nan_coordinate_is_an_error_with_the_vertex_and_line() {
        let err = read_bytes(&ascii("0 0 0\n1 nan 0\n1 1 0\n0 1 0\n3 0 1 2\n"), "nan.ply").unwrap_err();
        assert_eq!(err, MeshError::NonFinite { file: "nan.ply".into(), at: "vertex 1 (line 12)".into() });
    }

    #[test]
    fn point_cloud_and_degenerate_faces_have_no_triangles() {
        let cloud = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n";
        assert_eq!(
            read_bytes(cloud.as_bytes(), "c.ply").unwrap_err(),
            MeshError::NoTriangles { file: "c.ply".into(), facets: 0 }
        );
        let err = read_bytes(&ascii("0 0 0\n1 0 0\n1 1 0\n0 1 0\n2 0 1\n"), "d.ply").unwrap_err();
        assert_eq!(err, MeshError::NoTriangles { file: "d.ply".into(), facets: 1 });
    }

    #[test]
    fn header_errors_are_malformed_with_the_line() {
        let cases = [
            ("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n", "no scalar property `y`"),
            ("ply\nformat utf9 1.0\nend_header\n", "line 2: unknown format"),
            ("ply\nformat ascii 1.0\nproperty float x\nend_header\n", "line 3: property before any element"),
            ("ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n", "line 4: unknown property type"),
            ("ply\nelement vertex 0\nend_header\n", "no `format` line"),
        ];
        for (text, expected) in cases {
            let err = read_bytes(text.as_bytes(), "h.ply").unwrap_err();
            assert!(matches!(err, MeshError::Malformed { .. }) && err.to_string().contains(expected), "{err}");
        }
        let err = read_bytes(b"ply\nformat ascii 1.0\nelement vertex 3\n", "nohead.ply").unwrap_err();
        assert!(matches!(err, MeshError::Truncated { .. }), "{err}");
    }

    #[test]
    fn comments_in_latin1_are_skipped() {
        let mut bytes = b"ply\nformat ascii 1.0\ncomment scanned by J\xfcrgen\n".to_vec();
        bytes.extend(SQUARE_HEADER.bytes());
        bytes.extend(b"0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n");
        assert_eq!(read_bytes(&bytes, "latin1.ply").unwrap().triangles, vec![[0, 1, 2]]);
    }

    #[test]
    fn data_after_the_last_element_is_a_header_mismatch() {
        let err = read_bytes(&ascii("0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n7\n"), "x.ply").unwrap_err();
        assert_eq!(err.to_string(), "x.ply: header does not match the file size: line 16: `7` after the last element");
        assert_eq!(Format::sniff(&ascii("")), Some(Format::Ply));
    }
}
