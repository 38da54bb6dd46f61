//! Reading back a run's `.vtu` files: particle frames with their `velocity`, `density` and `pressure` point
//! arrays and `TimeValue` ([`crate::vtu::write_particles_vtu`]), diffuse particles, and triangle meshes
//! ([`crate::mesh_export::write_vtu`], e.g. `solids_NNNNN.vtu`). Arrays may be raw appended, inline base64
//! `binary` (uncompressed, UInt32 or UInt64 byte-count header) or `ascii`; numbers are converted to the
//! frame's types.

use crate::read_error::{FileReadError, read_and_parse};
use crate::vtu::{attribute, find};
use meniscus_sph::{DiffuseKind, DiffuseParticles};
use meniscus_sph::{Frame, Real, TriangleMesh, Vec3};
use std::path::Path;

/// Reads a particle `.vtu` as a [`Frame`]: positions, and velocities, densities and pressures where the file
/// has those arrays (zeros otherwise); `time` from its `TimeValue` field (0 without). Radius, rest density,
/// container and solids are not in the file: they keep their [`Frame::default`] values.
pub fn read_particle_frame(path: &Path) -> Result<Frame, FileReadError> {
    read_and_parse(path, parse_particle_frame)
}

/// Reads a triangle mesh `.vtu` (points and triangle connectivity; other cell types are refused).
pub fn read_mesh_vtu(path: &Path) -> Result<TriangleMesh, FileReadError> {
    read_and_parse(path, parse_mesh_vtu)
}

/// [`read_particle_frame`] on bytes.
pub fn parse_particle_frame(bytes: &[u8]) -> Result<Frame, String> {
    let doc = Document::new(bytes)?;
    let (n, positions, velocities) = points_and_velocities(&doc)?;
    let scalars = |name: &str| -> Result<Vec<Real>, String> {
        Ok(point_values(&doc, name, n)?.map_or(vec![0.0; n], |v| v.into_iter().map(|x| x as Real).collect()))
    };
    let (densities, pressures) = (scalars("density")?, scalars("pressure")?);
    let time = doc.array("FieldData", "TimeValue")?.and_then(|t| t.first().copied()).unwrap_or(0.0) as Real;
    Ok(Frame { time, positions, velocities, densities, pressures, ..Frame::default() })
}

/// Reads a run's `diffuse_NNNNN.vtu` ([`crate::output::FrameWriter::write_diffuse`]): positions, `type` (0 spray,
/// 1 foam, 2 bubble; any other value is an error), and `velocity` and `lifetime` where present (zeros otherwise).
pub fn read_diffuse_vtu(path: &Path) -> Result<DiffuseParticles, FileReadError> {
    read_and_parse(path, parse_diffuse_vtu)
}

/// [`read_diffuse_vtu`] on bytes.
pub fn parse_diffuse_vtu(bytes: &[u8]) -> Result<DiffuseParticles, String> {
    let doc = Document::new(bytes)?;
    let (n, positions, velocities) = points_and_velocities(&doc)?;
    let lifetimes =
        point_values(&doc, "lifetime", n)?.map_or(vec![0.0; n], |v| v.into_iter().map(|x| x as Real).collect());
    let types = point_values(&doc, "type", n)?.ok_or("no type array (0 spray, 1 foam, 2 bubble)")?;
    let kinds = types
        .into_iter()
        .map(|t| match t as i64 {
            0 if t == 0.0 => Ok(DiffuseKind::Spray),
            1 if t == 1.0 => Ok(DiffuseKind::Foam),
            2 if t == 2.0 => Ok(DiffuseKind::Bubble),
            _ => Err(format!("type {t} is not 0 (spray), 1 (foam) or 2 (bubble)")),
        })
        .collect::<Result<_, String>>()?;
    Ok(DiffuseParticles { positions, velocities, lifetimes, kinds })
}

/// [`read_mesh_vtu`] on bytes.
pub fn parse_mesh_vtu(bytes: &[u8]) -> Result<TriangleMesh, String> {
    let doc = Document::new(bytes)?;
    let (points, cells) = (doc.count("NumberOfPoints")?, doc.count("NumberOfCells")?);
    let vertices = vec3s(&doc.array("Points", "Points")?.ok_or("no Points array")?, points)?;
    let connectivity = doc.array("Cells", "connectivity")?.ok_or("no connectivity array")?;
    if let Some(types) = doc.array("Cells", "types")?
        && types.iter().take(cells).any(|&t| t != 5.0)
    {
        return Err("only triangle cells (VTK type 5) are supported".into());
    }
    if connectivity.len() < 3 * cells {
        return Err(format!("{cells} triangles need {} indices, found {}", 3 * cells, connectivity.len()));
    }
    let index = |x: f64| -> Result<u32, String> {
        let ok = x >= 0.0 && (x as usize) < points && x.fract() == 0.0;
        ok.then_some(x as u32).ok_or_else(|| format!("vertex index {x} out of range (0..{points})"))
    };
    let triangles = connectivity[..3 * cells]
        .chunks_exact(3)
        .map(|t| Ok([index(t[0])?, index(t[1])?, index(t[2])?]))
        .collect::<Result<_, String>>()?;
    Ok(TriangleMesh { vertices, triangles })
}

/// A point cloud's point count, positions and `velocity` array (zeros where the file has none).
fn points_and_velocities(doc: &Document<'_>) -> Result<(usize, Vec<Vec3>, Vec<Vec3>), String> {
    let n = doc.count("NumberOfPoints")?;
    let positions = vec3s(&doc.array("Points", "Points")?.ok_or("no Points array")?, n)?;
    let velocities = match doc.array("PointData", "velocity")? {
        Some(v) => vec3s(&v, n)?,
        None => vec![Vec3::ZERO; n],
    };
    Ok((n, positions, velocities))
}

/// The first `n` values of point array `name`, `None` when the file has no such array; an error when it is
/// shorter.
fn point_values(doc: &Document<'_>, name: &str, n: usize) -> Result<Option<Vec<f64>>, String> {
    match doc.array("PointData", name)? {
        Some(v) if v.len() >= n => Ok(Some(v[..n].to_vec())),
        Some(v) => Err(format!("array {name} has {} values for {n} points", v.len())),
        None => Ok(None),
    }
}

fn vec3s(values: &[f64], n: usize) -> Result<Vec<Vec3>, String> {
    if values.len() < 3 * n {
        return Err(format!("expected {} values for {n} vectors, found {}", 3 * n, values.len()));
    }
    Ok(values.chunks_exact(3).take(n).map(|c| Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32)).collect())
}

/// The XML header of a `.vtu` file and its appended data block.
struct Document<'a> {
    xml: &'a str,
    /// Bytes after the `_` that starts raw appended data (empty without).
    appended: &'a [u8],
    header64: bool,
}

impl<'a> Document<'a> {
    fn new(bytes: &'a [u8]) -> Result<Self, String> {
        let appended_at = find(bytes, b"<AppendedData").unwrap_or(bytes.len());
        let xml = std::str::from_utf8(&bytes[..appended_at]).map_err(|_| "header is not UTF-8".to_string())?;
        if !xml.contains("UnstructuredGrid") {
            return Err("not a VTK UnstructuredGrid file".into());
        }
        let appended = find(&bytes[appended_at..], b"_").map_or(&[][..], |at| &bytes[appended_at + at + 1..]);
        Ok(Self { xml, appended, header64: attribute(xml, "header_type") != Some("UInt32") })
    }

    fn count(&self, name: &str) -> Result<usize, String> {
        attribute(self.xml, name).and_then(|v| v.parse().ok()).ok_or_else(|| format!("no {name}"))
    }

    /// The values of the `DataArray` called `name` inside the first `<section>` element, if there is one.
    fn array(&self, section: &str, name: &str) -> Result<Option<Vec<f64>>, String> {
        let Some(start) = self.xml.find(&format!("<{section}>")) else { return Ok(None) };
        let end = self.xml[start..].find(&format!("</{section}>")).map_or(self.xml.len(), |e| start + e);
        let body = &self.xml[start..end];
        let mut at = 0;
        while let Some(found) = body[at..].find("<DataArray") {
            let tag_start = at + found;
            let tag_end = tag_start + body[tag_start..].find('>').ok_or("unterminated DataArray")?;
            let tag = &body[tag_start..tag_end];
            at = tag_end;
            // The single array of <Points> need not be named.
            if attribute(tag, "Name") == Some(name) || section == "Points" {
                let content = body[tag_end + 1..].split("</DataArray>").next().unwrap_or("");
                return self.values(tag, content).map(Some).map_err(|e| format!("array {name}: {e}"));
            }
        }
        Ok(None)
    }

    fn values(&self, tag: &str, content: &str) -> Result<Vec<f64>, String> {
        let ty = attribute(tag, "type").ok_or("no type")?;
        match attribute(tag, "format") {
            Some("ascii") => content.split_whitespace().map(|t| t.parse::<f64>().map_err(|e| e.to_string())).collect(),
            Some("appended") => {
                let offset: usize = attribute(tag, "offset").and_then(|v| v.parse().ok()).ok_or("no offset")?;
                let block = self.appended.get(offset..).ok_or("offset beyond the appended data")?;
                decode(ty, self.block(block)?)
            }
            Some("binary") => {
                let raw = base64_decode(content.trim())?;
                decode(ty, self.block(&raw)?)
            }
            other => Err(format!("unsupported format {other:?}")),
        }
    }

    /// The data of a byte-count-prefixed block.
    fn block<'b>(&self, block: &'b [u8]) -> Result<&'b [u8], String> {
        let short = "data shorter than its header says";
        let (len, rest) = if self.header64 {
            let (h, rest) = block.split_first_chunk::<8>().ok_or(short)?;
            (u64::from_le_bytes(*h), rest)
        } else {
            let (h, rest) = block.split_first_chunk::<4>().ok_or(short)?;
            (u64::from(u32::from_le_bytes(*h)), rest)
        };
        rest.get(..usize::try_from(len).map_err(|_| short)?).ok_or_else(|| short.to_string())
    }
}

/// Little-endian numbers of VTK type `ty`.
fn decode(ty: &str, raw: &[u8]) -> Result<Vec<f64>, String> {
    macro_rules! read {
        ($t:ty) => {
            raw.chunks_exact(size_of::<$t>()).map(|c| <$t>::from_le_bytes(c.try_into().unwrap()) as f64).collect()
        };
    }
    Ok(match ty {
        "Float32" => read!(f32),
        "Float64" => read!(f64),
        "Int8" => read!(i8),
        "UInt8" => read!(u8),
        "Int32" => read!(i32),
        "UInt32" => read!(u32),
        "Int64" => read!(i64),
        "UInt64" => read!(u64),
        other => return Err(format!("unsupported type {other}")),
    })
}

/// Standard base64 (RFC 4648), padding optional; whitespace is skipped.
fn base64_decode(text: &str) -> Result<Vec<u8>, String> {
    let value = |c: u8| -> Option<u32> {
        Some(match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            _ => return None,
        } as u32)
    };
    let digits: Vec<u8> = text.bytes().filter(|c| !c.is_ascii_whitespace() && *c != b'=').collect();
    let mut out = Vec::with_capacity(digits.len() * 3 / 4);
    for chunk in digits.chunks(4) {
        let mut n = 0u32;
        for (k, &c) in chunk.iter().enumerate() {
            n |= value(c).ok_or("invalid base64")? << (18 - 6 * k);
        }
        let bytes = n.to_be_bytes();
        out.extend_from_slice(&bytes[1..chunk.len()]);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh_export::write_mesh;
    use crate::rigid_csv::to_trimesh;
    use crate::vtu::write_particles_vtu;

    #[test]
    fn a_written_particle_frame_reads_back_exactly() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("p.vtu");
        let frame = Frame {
            time: 0.25,
            positions: vec![Vec3::new(0.0, 1.0, 2.0), Vec3::new(-1.5, 0.25, 3.0)],
            velocities: vec![Vec3::X, Vec3::new(0.5, -2.0, 1e-3)],
            densities: vec![1000.0, 1001.5],
            pressures: vec![0.0, 12.5],
            ..Frame::default()
        };
        write_particles_vtu(&path, &frame).unwrap();
        let back = read_particle_frame(&path).unwrap();
        assert_eq!(back.time, frame.time);
        assert_eq!(back.positions, frame.positions);
        assert_eq!(back.velocities, frame.velocities);
        assert_eq!(back.densities, frame.densities);
        assert_eq!(back.pressures, frame.pressures);
    }

    #[test]
    fn a_written_mesh_reads_back_exactly() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("solids_00000.vtu");
        let mesh = TriangleMesh {
            vertices: vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(0.3, 0.2, 1.0)],
            triangles: vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
        };
        write_mesh(&path, &to_trimesh(&mesh), None).unwrap();
        let back = read_mesh_vtu(&path).unwrap();
        assert_eq!(back.vertices, mesh.vertices);
        assert_eq!(back.triangles, mesh.triangles);
    }

    #[test]
    fn written_diffuse_particles_read_back_exactly_and_bad_types_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("diffuse_00003.vtu");
        let diffuse = DiffuseParticles {
            positions: vec![Vec3::new(0.0, 1.0, 2.0), Vec3::X, Vec3::new(-1.0, 0.5, 0.25)],
            velocities: vec![Vec3::Y, Vec3::ZERO, Vec3::new(0.5, -2.0, 1e-3)],
            lifetimes: vec![0.0, 1.25, 0.0],
            kinds: vec![DiffuseKind::Spray, DiffuseKind::Foam, DiffuseKind::Bubble],
        };
        crate::vtu::write_diffuse_vtu(&path, 0.5, &diffuse).unwrap();
        let back = read_diffuse_vtu(&path).unwrap();
        assert_eq!(back.positions, diffuse.positions);
        assert_eq!(back.velocities, diffuse.velocities);
        assert_eq!(back.lifetimes, diffuse.lifetimes);
        assert_eq!(back.kinds, diffuse.kinds);
        let bad = br#"<VTKFile type="UnstructuredGrid"><Piece NumberOfPoints="1" NumberOfCells="0">
            <Points><DataArray type="Float32" Name="Points" format="ascii">0 0 0</DataArray></Points>
            <PointData><DataArray type="UInt8" Name="type" format="ascii">7</DataArray></PointData>
            </Piece></VTKFile>"#;
        assert!(parse_diffuse_vtu(bad).unwrap_err().contains("type 7"));
        assert!(read_particle_frame(&path).is_ok(), "ParaView-style readers still see a point cloud");
    }

    #[test]
    fn base64_decodes_rfc4648_vectors() {
        for (want, input) in [("", ""), ("f", "Zg=="), ("fo", "Zm8="), ("foo", "Zm9v"), ("foobar", "Zm9vYmFy")] {
            assert_eq!(base64_decode(input).unwrap(), want.as_bytes());
        }
        assert!(base64_decode("Zm9v!").is_err());
    }

    #[test]
    fn particle_points_without_point_data_read_as_zero_fields() {
        let ascii = br#"<VTKFile type="UnstructuredGrid"><UnstructuredGrid><Piece NumberOfPoints="2" NumberOfCells="0">
            <Points><DataArray type="Float64" NumberOfComponents="3" format="ascii">0 1 2 3 4 5</DataArray></Points>
            </Piece></UnstructuredGrid></VTKFile>"#;
        let frame = parse_particle_frame(ascii).unwrap();
        assert_eq!(frame.positions, vec![Vec3::new(0.0, 1.0, 2.0), Vec3::new(3.0, 4.0, 5.0)]);
        assert_eq!((frame.velocities, frame.densities), (vec![Vec3::ZERO; 2], vec![0.0; 2]));
    }

    #[test]
    fn damaged_files_are_errors_not_panics() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("p.vtu");
        let frame = Frame { positions: vec![Vec3::ONE; 3], velocities: vec![Vec3::ONE; 3], ..Frame::default() };
        let frame = Frame { densities: vec![1.0; 3], pressures: vec![2.0; 3], ..frame };
        write_particles_vtu(&path, &frame).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        for cut in [bytes.len() - 110, bytes.len() / 2, 10] {
            assert!(parse_particle_frame(&bytes[..cut]).is_err(), "cut at {cut}");
        }
        let bad_index = br#"<VTKFile type="UnstructuredGrid"><Piece NumberOfPoints="1" NumberOfCells="1">
            <Points><DataArray type="Float32" Name="Points" format="ascii">0 0 0</DataArray></Points>
            <Cells><DataArray type="Int64" Name="connectivity" format="ascii">0 0 7</DataArray></Cells>
            </Piece></VTKFile>"#;
        assert!(parse_mesh_vtu(bad_index).unwrap_err().contains("out of range"));
    }
}
