//! Houdini's classic binary geometry format ("Bgeo", version 5), the layout Houdini up to 18 reads natively
//! (and still does), and partio reads: `.bgeo` uncompressed or `.bgeo.gz` (gzip of the same bytes).
//!
//! Every number is big endian. The layout written here:
//!
//! ```text
//! header        magic "Bgeo" (4 bytes), 'V' (1 byte), then i32: version = 5, points, primitives = 1,
//!               point groups = 0, primitive groups = 0, point attributes = 3, vertex attributes = 0,
//!               primitive attributes = 0, detail attributes = 0
//! point attribute dictionary, per attribute:
//!               u16 name length, name bytes, u16 size (components), i32 type (0 float, 1 int, 5 vector),
//!               `size` default values (4 bytes each)
//!               -> `v` (vector, 3), `density` (float, 1), `pressure` (float, 1)
//! points        per point: P as 4 floats (x, y, z, w = 1), then each attribute's components in order
//! primitive     i32 0x8000 (particle system), i32 vertex count = points, then the point indices:
//!               u16 each when there are fewer than 65536 points, otherwise i32
//! trailer       the bytes 0x00 0xff (end of the empty "extra" section)
//! ```
//!
//! [`parse_bgeo`] reads this layout and other classic files with float, int, vector or indexed-string point
//! attributes; it is defensive (every count is checked against the bytes present), for fuzzing.

use crate::atomic::write_atomically;
use meniscus_sph::{Frame, Vec3};
use std::io::{self, Read, Write};
use std::path::Path;

/// Classic Bgeo magic number.
pub const MAGIC: &[u8; 4] = b"Bgeo";
/// The only classic version in use.
pub const VERSION: i32 = 5;
/// Primitive type code of a particle system.
pub const PARTICLE_PRIMITIVE: i32 = 0x8000;
/// Largest decompressed `.bgeo.gz` accepted by the reader (bytes).
const MAX_INFLATED: u64 = 1 << 32;

/// Compression of a written file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BgeoCompression {
    /// Plain `.bgeo`.
    None,
    /// gzip, `.bgeo.gz`.
    Gzip,
}

/// Houdini attribute type codes of the classic format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AttributeType {
    /// 32-bit floats (code 0).
    Float,
    /// 32-bit integers (code 1).
    Int,
    /// Indexed strings: an i32 index per component into a table (code 4).
    IndexedString,
    /// A float vector that transforms like a direction (code 5).
    Vector,
}

impl AttributeType {
    fn code(self) -> i32 {
        match self {
            Self::Float => 0,
            Self::Int => 1,
            Self::IndexedString => 4,
            Self::Vector => 5,
        }
    }
}

/// One point attribute read from a file: name, type, components and one value per point and component
/// (ints and string indices converted to `f32`).
#[derive(Debug, Clone, PartialEq)]
pub struct BgeoAttribute {
    /// Attribute name (`v`, `density`, …).
    pub name: String,
    /// Houdini type.
    pub kind: AttributeType,
    /// Components per point.
    pub components: usize,
    /// `components` values per point, point after point.
    pub values: Vec<f32>,
}

/// The points of a classic Bgeo file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BgeoPoints {
    /// `P` (the homogeneous w is dropped).
    pub positions: Vec<Vec3>,
    /// Point attributes other than `P`, in file order.
    pub attributes: Vec<BgeoAttribute>,
    /// Number of primitives the header declares.
    pub primitives: usize,
}

impl BgeoPoints {
    /// The attribute called `name`.
    pub fn attribute(&self, name: &str) -> Option<&BgeoAttribute> {
        self.attributes.iter().find(|a| a.name == name)
    }
}

/// Writes the particles of `frame` as a classic Bgeo file, atomically.
pub fn write_particles_bgeo(path: &Path, frame: &Frame, compression: BgeoCompression) -> io::Result<()> {
    write_atomically(path, |w| match compression {
        BgeoCompression::None => encode_bgeo(w, frame),
        BgeoCompression::Gzip => {
            let mut gz = flate2::write::GzEncoder::new(w, flate2::Compression::fast());
            encode_bgeo(&mut gz, frame)?;
            gz.finish().map(|_| ())
        }
    })
}

/// Writes diffuse particles as a classic Bgeo file, atomically: point attributes `v` (vector), `life` (float, s)
/// and `type` (int: 0 spray, 1 foam, 2 bubble).
pub(crate) fn write_diffuse_bgeo(
    path: &Path,
    d: &meniscus_sph::DiffuseParticles,
    compression: BgeoCompression,
) -> io::Result<()> {
    let attributes =
        [("v", AttributeType::Vector, 3), ("life", AttributeType::Float, 1), ("type", AttributeType::Int, 1)];
    let point = |w: &mut dyn Write, i: usize| -> io::Result<()> {
        let (p, v) = (d.positions[i], d.velocities[i]);
        for value in [p.x, p.y, p.z, 1.0, v.x, v.y, v.z, d.lifetimes[i]] {
            put_f32(w, value)?;
        }
        put_i32(w, d.kinds[i] as i32)
    };
    write_atomically(path, |w| match compression {
        BgeoCompression::None => encode_points(w, d.len(), &attributes, point),
        BgeoCompression::Gzip => {
            let mut gz = flate2::write::GzEncoder::new(w, flate2::Compression::fast());
            encode_points(&mut gz, d.len(), &attributes, point)?;
            gz.finish().map(|_| ())
        }
    })
}

/// The classic layout of the module docs for `n` points with the point `attributes` (name, type, components);
/// `point(w, i)` writes point `i`'s record (P as four floats, then every attribute's components).
fn encode_points(
    w: &mut dyn Write,
    n: usize,
    attributes: &[(&str, AttributeType, u16)],
    mut point: impl FnMut(&mut dyn Write, usize) -> io::Result<()>,
) -> io::Result<()> {
    let count = i32::try_from(n).map_err(|_| io::Error::other("more than 2³¹ − 1 particles do not fit a Bgeo file"))?;
    w.write_all(MAGIC)?;
    w.write_all(b"V")?;
    for v in [VERSION, count, 1, 0, 0, attributes.len() as i32, 0, 0, 0] {
        put_i32(w, v)?;
    }
    for &(name, kind, size) in attributes {
        put_attribute_definition(w, name, kind, size)?;
    }
    for i in 0..n {
        point(w, i)?;
    }
    put_i32(w, PARTICLE_PRIMITIVE)?;
    put_i32(w, count)?;
    for i in 0..n {
        if n < 1 << 16 {
            w.write_all(&(i as u16).to_be_bytes())?;
        } else {
            put_i32(w, i as i32)?;
        }
    }
    w.write_all(&[0x00, 0xff])
}

fn put_i32(w: &mut (impl Write + ?Sized), v: i32) -> io::Result<()> {
    w.write_all(&v.to_be_bytes())
}

fn put_f32(w: &mut (impl Write + ?Sized), v: f32) -> io::Result<()> {
    w.write_all(&v.to_be_bytes())
}

fn put_attribute_definition(
    w: &mut (impl Write + ?Sized),
    name: &str,
    kind: AttributeType,
    size: u16,
) -> io::Result<()> {
    w.write_all(&(name.len() as u16).to_be_bytes())?;
    w.write_all(name.as_bytes())?;
    w.write_all(&size.to_be_bytes())?;
    put_i32(w, kind.code())?;
    for _ in 0..size {
        put_f32(w, 0.0)?;
    }
    Ok(())
}

/// Writes the uncompressed Bgeo bytes of `frame` (layout in the module docs).
pub fn encode_bgeo(w: &mut impl Write, frame: &Frame) -> io::Result<()> {
    let attributes =
        [("v", AttributeType::Vector, 3), ("density", AttributeType::Float, 1), ("pressure", AttributeType::Float, 1)];
    encode_points(w, frame.len(), &attributes, |w, i| {
        let (p, v) = (frame.positions[i], frame.velocities[i]);
        for value in [p.x, p.y, p.z, 1.0, v.x, v.y, v.z, frame.densities[i], frame.pressures[i]] {
            put_f32(w, value)?;
        }
        Ok(())
    })
}

/// Errors reading a Bgeo file.
pub type BgeoReadError = crate::read_error::FileReadError;

/// Reads the points and point attributes of a `.bgeo` or `.bgeo.gz` file (gzip is detected by its magic).
pub fn read_bgeo(path: &Path) -> Result<BgeoPoints, BgeoReadError> {
    crate::read_error::read_and_parse(path, parse_bgeo)
}

/// A bounds-checked big-endian cursor.
struct Cursor<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Cursor<'a> {
    fn take(&mut self, len: usize, what: &str) -> Result<&'a [u8], String> {
        let end = self.at.checked_add(len).filter(|&e| e <= self.bytes.len());
        let end = end.ok_or_else(|| format!("file ends inside {what} (byte {})", self.at))?;
        let slice = &self.bytes[self.at..end];
        self.at = end;
        Ok(slice)
    }

    fn u16(&mut self, what: &str) -> Result<u16, String> {
        Ok(u16::from_be_bytes(self.take(2, what)?.try_into().unwrap_or_default()))
    }

    fn i32(&mut self, what: &str) -> Result<i32, String> {
        Ok(i32::from_be_bytes(self.take(4, what)?.try_into().unwrap_or_default()))
    }

    fn count(&mut self, what: &str) -> Result<usize, String> {
        let v = self.i32(what)?;
        usize::try_from(v).map_err(|_| format!("negative {what}: {v}"))
    }

    fn remaining(&self) -> usize {
        self.bytes.len() - self.at
    }
}

/// A point attribute definition: name, type, components.
type Definition = (String, AttributeType, usize);

fn read_definition(c: &mut Cursor) -> Result<Definition, String> {
    let len = c.u16("an attribute name length")? as usize;
    let name = String::from_utf8_lossy(c.take(len, "an attribute name")?).into_owned();
    let size = c.u16("an attribute size")? as usize;
    let kind = match c.i32("an attribute type")? {
        0 => AttributeType::Float,
        1 => AttributeType::Int,
        4 => AttributeType::IndexedString,
        5 => AttributeType::Vector,
        2 => return Err(format!("attribute `{name}` has type string (2), which the classic format cannot store")),
        t => return Err(format!("attribute `{name}` has unknown type {t}")),
    };
    if kind == AttributeType::IndexedString {
        let strings = c.count("an indexed-string count")?;
        for _ in 0..strings {
            let len = c.u16("an indexed string length")? as usize;
            c.take(len, "an indexed string")?;
        }
    } else {
        c.take(4 * size, "attribute defaults")?;
    }
    Ok((name, kind, size))
}

fn inflate(bytes: &[u8]) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    flate2::read::GzDecoder::new(bytes)
        .take(MAX_INFLATED)
        .read_to_end(&mut out)
        .map_err(|e| format!("gzip stream is damaged: {e}"))?;
    Ok(out)
}

/// Parses classic Bgeo bytes (gzip-compressed or not). Reads the header, the point attribute dictionary and
/// the point records; checks that a particle primitive, if declared first, lists every point.
pub fn parse_bgeo(bytes: &[u8]) -> Result<BgeoPoints, String> {
    if bytes.starts_with(&[0x1f, 0x8b]) {
        return parse_plain(&inflate(bytes)?);
    }
    parse_plain(bytes)
}

fn parse_plain(bytes: &[u8]) -> Result<BgeoPoints, String> {
    let mut c = Cursor { bytes, at: 0 };
    let magic = c.take(4, "the magic number")?;
    if magic == b"\x7fNSJ" {
        return Err("this is a new-style (JSON) bgeo; only the classic format is read".into());
    }
    if magic != MAGIC {
        return Err("not a classic Bgeo file (magic number is not `Bgeo`)".into());
    }
    if c.take(1, "the version letter")? != b"V" {
        return Err("the version letter after the magic is not `V`".into());
    }
    let version = c.i32("the version")?;
    if version != VERSION {
        return Err(format!("Bgeo version {version}; only version 5 is read"));
    }
    let points = c.count("the point count")?;
    let primitives = c.count("the primitive count")?;
    let _groups = (c.count("the point group count")?, c.count("the primitive group count")?);
    let attribute_count = c.count("the point attribute count")?;
    let vertex_attributes = c.count("the vertex attribute count")?;
    let primitive_attributes = c.count("the primitive attribute count")?;
    let _detail = c.i32("the detail attribute count")?;
    let mut definitions = Vec::new();
    for _ in 0..attribute_count.min(1 << 16) {
        definitions.push(read_definition(&mut c)?);
    }
    if definitions.len() < attribute_count {
        return Err(format!("{attribute_count} point attributes declared; at most 65536 are read"));
    }
    let record_words = 4 + definitions.iter().map(|d| d.2).sum::<usize>();
    let needed = points.checked_mul(4 * record_words).filter(|&b| b <= c.remaining());
    let needed = needed.ok_or_else(|| format!("{points} points of {record_words} words declared, file too short"))?;
    let records = c.take(needed, "the point records")?;
    let mut result = BgeoPoints { primitives, ..BgeoPoints::default() };
    decode_records(records, points, record_words, &definitions, &mut result);
    if primitives > 0 {
        if vertex_attributes > 0 {
            return Err(format!("{vertex_attributes} vertex attributes declared; only point attributes are read"));
        }
        // partio writes one (an indexed string `generator`); their values follow each primitive's indices.
        let mut primitive_words = 0usize;
        for _ in 0..primitive_attributes.min(1 << 16) {
            primitive_words += read_definition(&mut c)?.2;
        }
        check_particle_primitive(&mut c, points, primitive_words)?;
    }
    Ok(result)
}

fn decode_records(records: &[u8], points: usize, words: usize, defs: &[Definition], out: &mut BgeoPoints) {
    let word = |rec: &[u8], k: usize| -> [u8; 4] { rec[4 * k..4 * k + 4].try_into().unwrap_or_default() };
    out.positions.reserve(points);
    out.attributes = defs
        .iter()
        .map(|(name, kind, size)| BgeoAttribute {
            name: name.clone(),
            kind: *kind,
            components: *size,
            values: Vec::with_capacity(points * size),
        })
        .collect();
    for rec in records.chunks_exact(4 * words) {
        let f = |k| f32::from_be_bytes(word(rec, k));
        out.positions.push(Vec3::new(f(0), f(1), f(2)));
        let mut k = 4;
        for attribute in &mut out.attributes {
            for _ in 0..attribute.components {
                let value = match attribute.kind {
                    AttributeType::Float | AttributeType::Vector => f(k),
                    AttributeType::Int | AttributeType::IndexedString => i32::from_be_bytes(word(rec, k)) as f32,
                };
                attribute.values.push(value);
                k += 1;
            }
        }
    }
}

/// The first primitive must be a particle system over all points (what Meniscus writes); other primitive
/// types are reported, not skipped. Its `attribute_words` primitive attribute values (4 bytes each) follow the
/// indices.
fn check_particle_primitive(c: &mut Cursor, points: usize, attribute_words: usize) -> Result<(), String> {
    let kind = c.i32("the primitive type")?;
    if kind != PARTICLE_PRIMITIVE {
        return Err(format!("first primitive has type {kind:#x}; only particle systems (0x8000) are read"));
    }
    let vertices = c.count("the particle primitive's vertex count")?;
    let width = if points < 1 << 16 { 2 } else { 4 };
    let index_bytes = vertices.checked_mul(width).ok_or("particle primitive vertex count overflows")?;
    let indices = c.take(index_bytes, "the particle primitive's point indices")?;
    let out_of_range = indices.chunks_exact(width).map(|b| match b {
        [a, b] => u16::from_be_bytes([*a, *b]) as usize,
        _ => i32::from_be_bytes(b.try_into().unwrap_or_default()) as u32 as usize,
    });
    if let Some(bad) = out_of_range.into_iter().find(|&i| i >= points) {
        return Err(format!("particle primitive refers to point {bad} of {points}"));
    }
    c.take(4 * attribute_words, "the particle primitive's attribute values")?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_frame(n: usize) -> Frame {
        let f = |i: usize, k: f32| i as f32 * k;
        Frame {
            time: 0.5,
            positions: (0..n).map(|i| Vec3::new(f(i, 0.1), -f(i, 0.2), 3.0)).collect(),
            velocities: (0..n).map(|i| Vec3::new(1.0, f(i, 0.5), -2.0)).collect(),
            densities: (0..n).map(|i| 1000.0 + f(i, 0.25)).collect(),
            pressures: (0..n).map(|i| f(i, 7.0)).collect(),
            ..Frame::default()
        }
    }

    fn round_trip(frame: &Frame, compression: BgeoCompression) -> BgeoPoints {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("p.bgeo");
        write_particles_bgeo(&path, frame, compression).unwrap();
        read_bgeo(&path).unwrap()
    }

    #[test]
    fn header_bytes_follow_the_classic_layout() {
        let mut bytes = Vec::new();
        encode_bgeo(&mut bytes, &sample_frame(2)).unwrap();
        assert_eq!(&bytes[..5], b"BgeoV");
        assert_eq!(&bytes[5..9], &5i32.to_be_bytes());
        assert_eq!(&bytes[9..13], &2i32.to_be_bytes());
        assert_eq!(&bytes[bytes.len() - 2..], &[0x00, 0xff]);
        // header 41 + dictionary (1+2+6+12 "v") + (7+2+6+4 "density") + (8+2+6+4 "pressure")
        // + 2 points × 9 words + primitive (8 + 2 × 2) + trailer 2.
        assert_eq!(bytes.len(), 41 + 21 + 19 + 20 + 2 * 36 + 12 + 2);
    }

    #[test]
    fn written_particles_read_back_exactly_plain_and_gzip() {
        let frame = sample_frame(5);
        for compression in [BgeoCompression::None, BgeoCompression::Gzip] {
            let read = round_trip(&frame, compression);
            assert_eq!(read.positions, frame.positions);
            let v = read.attribute("v").unwrap();
            assert_eq!((v.kind, v.components), (AttributeType::Vector, 3));
            assert_eq!(v.values, frame.velocities.iter().flat_map(|v| v.to_array()).collect::<Vec<_>>());
            assert_eq!(read.attribute("density").unwrap().values, frame.densities);
            assert_eq!(read.attribute("pressure").unwrap().values, frame.pressures);
            assert_eq!(read.primitives, 1);
        }
    }

    #[test]
    fn large_point_counts_use_32_bit_indices() {
        let read = round_trip(&sample_frame(70_000), BgeoCompression::Gzip);
        assert_eq!(read.positions.len(), 70_000);
    }

    /// partio (SPlisHSPlasH's `particle_grid.bgeo`) declares a primitive attribute, the indexed string
    /// `generator` = "papi": its definition precedes the primitive, its value follows the indices.
    #[test]
    fn primitive_attributes_as_partio_writes_them_are_skipped() {
        let frame = sample_frame(3);
        let mut plain = Vec::new();
        encode_bgeo(&mut plain, &frame).unwrap();
        let primitive = plain.len() - 2 - (8 + 3 * 2);
        let mut bytes = plain[..primitive].to_vec();
        bytes[33..37].copy_from_slice(&1i32.to_be_bytes());
        bytes.extend_from_slice(&9u16.to_be_bytes());
        bytes.extend_from_slice(b"generator");
        bytes.extend_from_slice(&1u16.to_be_bytes());
        bytes.extend_from_slice(&4i32.to_be_bytes());
        bytes.extend_from_slice(&1i32.to_be_bytes());
        bytes.extend_from_slice(&4u16.to_be_bytes());
        bytes.extend_from_slice(b"papi");
        bytes.extend_from_slice(&plain[primitive..plain.len() - 2]);
        bytes.extend_from_slice(&0i32.to_be_bytes());
        bytes.extend_from_slice(&[0x00, 0xff]);
        let read = parse_bgeo(&bytes).unwrap();
        assert_eq!(read.positions, frame.positions);
        assert_eq!(read.attribute("density").unwrap().values, frame.densities);
        // The value after the indices is required, and so is each definition byte.
        for cut in primitive..bytes.len() - 2 {
            assert!(parse_bgeo(&bytes[..cut]).is_err(), "truncated at {cut}");
        }
        bytes[29..33].copy_from_slice(&1i32.to_be_bytes());
        assert!(parse_bgeo(&bytes).unwrap_err().contains("vertex attributes"));
    }

    #[test]
    fn damaged_files_are_errors_not_panics() {
        let mut bytes = Vec::new();
        encode_bgeo(&mut bytes, &sample_frame(3)).unwrap();
        for cut in 0..bytes.len() - 2 {
            assert!(parse_bgeo(&bytes[..cut]).is_err(), "truncated at {cut}");
        }
        let mut huge = bytes.clone();
        huge[9..13].copy_from_slice(&i32::MAX.to_be_bytes());
        assert!(parse_bgeo(&huge).unwrap_err().contains("too short"));
        assert!(parse_bgeo(b"\x7fNSJ....").unwrap_err().contains("new-style"));
        assert!(parse_bgeo(&[0x1f, 0x8b, 0, 0]).is_err());
    }
}
