//! VTK XML unstructured grids (`.vtu`) for particles: one vertex cell per particle, point arrays
//! `velocity`, `density` and `pressure`, raw binary appended data (header type UInt64, little endian).
//! ParaView, VTK and meshio read these. [`read_vtu_points`] reads back what [`write_particles_vtu`] writes
//! (and other raw-appended or ASCII VTU files with Float32/Float64 points).

use crate::atomic::write_atomically;
use meniscus_sph::DiffuseParticles;
use meniscus_sph::{Frame, Vec3};
use std::io::{self, Write};
use std::path::Path;

/// One named array to append: name, components, raw little-endian bytes, VTK type name.
struct AppendedArray<'a> {
    name: &'a str,
    components: usize,
    vtk_type: &'a str,
    bytes: Vec<u8>,
}

fn f32_bytes(values: impl Iterator<Item = f32>) -> Vec<u8> {
    values.flat_map(f32::to_le_bytes).collect()
}

fn vec3_bytes(values: &[Vec3]) -> Vec<u8> {
    f32_bytes(values.iter().flat_map(|v| v.to_array()))
}

/// Writes the particles of `frame` to `path` atomically.
pub fn write_particles_vtu(path: &Path, frame: &Frame) -> io::Result<()> {
    let velocity: Vec<f32> = frame.velocities.iter().flat_map(|v| v.to_array()).collect();
    let floats =
        [("velocity", 3, &velocity[..]), ("density", 1, &frame.densities[..]), ("pressure", 1, &frame.pressures[..])];
    write_point_cloud_vtu(path, frame.time, &frame.positions, &floats, &[])
}

/// Writes a point cloud (one vertex cell per point) with `Float32` point arrays `(name, components, values)`
/// and `UInt8` ones `(name, values)` to `path` atomically.
/// Writes diffuse particles as a point cloud with `velocity`, `lifetime` (s) and `type` (0 spray, 1 foam, 2
/// bubble), atomically.
pub(crate) fn write_diffuse_vtu(path: &Path, time: f32, diffuse: &DiffuseParticles) -> io::Result<()> {
    let velocity: Vec<f32> = diffuse.velocities.iter().flat_map(|v| v.to_array()).collect();
    let kinds: Vec<u8> = diffuse.kinds.iter().map(|k| *k as u8).collect();
    write_point_cloud_vtu(
        path,
        time,
        &diffuse.positions,
        &[("velocity", 3, &velocity), ("lifetime", 1, &diffuse.lifetimes)],
        &[("type", &kinds)],
    )
}

pub(crate) fn write_point_cloud_vtu(
    path: &Path,
    time: f32,
    positions: &[Vec3],
    floats: &[(&str, usize, &[f32])],
    bytes: &[(&str, &[u8])],
) -> io::Result<()> {
    let n = positions.len();
    let points = AppendedArray { name: "Points", components: 3, vtk_type: "Float32", bytes: vec3_bytes(positions) };
    let mut point_data: Vec<AppendedArray> = floats
        .iter()
        .map(|(name, components, values)| AppendedArray {
            name,
            components: *components,
            vtk_type: "Float32",
            bytes: f32_bytes(values.iter().copied()),
        })
        .collect();
    point_data.extend(bytes.iter().map(|(name, values)| AppendedArray {
        name,
        components: 1,
        vtk_type: "UInt8",
        bytes: values.to_vec(),
    }));
    let cells = [
        AppendedArray {
            name: "connectivity",
            components: 1,
            vtk_type: "Int64",
            bytes: (0..n as i64).flat_map(i64::to_le_bytes).collect(),
        },
        AppendedArray {
            name: "offsets",
            components: 1,
            vtk_type: "Int64",
            bytes: (1..=n as i64).flat_map(i64::to_le_bytes).collect(),
        },
        AppendedArray { name: "types", components: 1, vtk_type: "UInt8", bytes: vec![1u8; n] },
    ];
    write_atomically(path, |w| write_unstructured_grid(w, n, n, time, &points, &point_data, &cells))
}

/// Writes a complete `.vtu` document with appended raw data. Shared by particle and mesh writers.
fn write_unstructured_grid(
    w: &mut impl Write,
    points: usize,
    cell_count: usize,
    time: f32,
    positions: &AppendedArray,
    point_data: &[AppendedArray],
    cells: &[AppendedArray],
) -> io::Result<()> {
    let mut offset = 0usize;
    let mut header = |w: &mut dyn Write, a: &AppendedArray| -> io::Result<()> {
        writeln!(
            w,
            r#"        <DataArray type="{}" Name="{}" NumberOfComponents="{}" format="appended" offset="{offset}"/>"#,
            a.vtk_type, a.name, a.components
        )?;
        offset += 8 + a.bytes.len();
        Ok(())
    };
    writeln!(w, r#"<?xml version="1.0"?>"#)?;
    writeln!(w, r#"<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt64">"#)?;
    writeln!(w, "  <UnstructuredGrid>")?;
    writeln!(
        w,
        r#"    <FieldData><DataArray type="Float32" Name="TimeValue" NumberOfTuples="1" format="ascii">{time}</DataArray></FieldData>"#
    )?;
    writeln!(w, r#"    <Piece NumberOfPoints="{points}" NumberOfCells="{cell_count}">"#)?;
    writeln!(w, "      <PointData>")?;
    for a in point_data {
        header(w, a)?;
    }
    writeln!(w, "      </PointData>")?;
    writeln!(w, "      <Points>")?;
    header(w, positions)?;
    writeln!(w, "      </Points>")?;
    writeln!(w, "      <Cells>")?;
    for a in cells {
        header(w, a)?;
    }
    writeln!(w, "      </Cells>")?;
    writeln!(w, "    </Piece>")?;
    writeln!(w, "  </UnstructuredGrid>")?;
    write!(w, r#"  <AppendedData encoding="raw">"#)?;
    w.write_all(b"_")?;
    for a in point_data.iter().chain(std::iter::once(positions)).chain(cells) {
        w.write_all(&(a.bytes.len() as u64).to_le_bytes())?;
        w.write_all(&a.bytes)?;
    }
    writeln!(w, "\n  </AppendedData>")?;
    writeln!(w, "</VTKFile>")
}

/// Errors reading a `.vtu` file.
pub type VtuReadError = crate::read_error::FileReadError;

/// Reads the point positions of a `.vtu` file (raw appended or ASCII `Points`, Float32 or Float64).
pub fn read_vtu_points(path: &Path) -> Result<Vec<Vec3>, VtuReadError> {
    crate::read_error::read_and_parse(path, parse_vtu_points)
}

/// Parses the point positions of `.vtu` bytes (what [`read_vtu_points`] does after reading the file).
pub fn parse_vtu_points(bytes: &[u8]) -> Result<Vec<Vec3>, String> {
    let appended_at = find(bytes, b"<AppendedData").unwrap_or(bytes.len());
    let xml = std::str::from_utf8(&bytes[..appended_at]).map_err(|_| "header is not UTF-8".to_string())?;
    if !xml.contains("UnstructuredGrid") {
        return Err("not a VTK UnstructuredGrid file".into());
    }
    let n: usize = attribute(xml, "NumberOfPoints").and_then(|v| v.parse().ok()).ok_or("no NumberOfPoints")?;
    let points_at = xml.find("<Points>").ok_or("no <Points> element")?;
    let tag_start = points_at + xml[points_at..].find("<DataArray").ok_or("no DataArray in <Points>")?;
    let tag_end = tag_start + xml[tag_start..].find('>').ok_or("unterminated DataArray")?;
    let tag = &xml[tag_start..tag_end];
    let width = match attribute(tag, "type") {
        Some("Float32") => 4,
        Some("Float64") => 8,
        other => return Err(format!("unsupported point type {other:?}")),
    };
    let coords: Vec<f64> = match attribute(tag, "format") {
        Some("appended") => {
            let header64 = attribute(xml, "header_type") != Some("UInt32");
            let offset: usize = attribute(tag, "offset").and_then(|v| v.parse().ok()).ok_or("no offset")?;
            let data_start = appended_at + find(&bytes[appended_at..], b"_").ok_or("no appended data marker")? + 1;
            let header_len = if header64 { 8 } else { 4 };
            let short = "appended data shorter than NumberOfPoints says";
            let start = data_start.checked_add(offset).and_then(|s| s.checked_add(header_len)).ok_or(short)?;
            let end = n.checked_mul(3 * width).and_then(|len| start.checked_add(len)).ok_or(short)?;
            let raw = bytes.get(start..end).ok_or(short)?;
            raw.chunks_exact(width)
                .map(|c| {
                    if width == 4 {
                        f32::from_le_bytes(c.try_into().unwrap()) as f64
                    } else {
                        f64::from_le_bytes(c.try_into().unwrap())
                    }
                })
                .collect()
        }
        Some("ascii") => {
            let body_end = tag_end + 1 + xml[tag_end + 1..].find("</DataArray>").ok_or("unterminated ascii array")?;
            xml[tag_end + 1..body_end]
                .split_whitespace()
                .map(|t| t.parse::<f64>().map_err(|e| e.to_string()))
                .collect::<Result<_, _>>()?
        }
        other => return Err(format!("unsupported DataArray format {other:?} (raw appended or ascii)")),
    };
    if coords.len() / 3 < n {
        return Err(format!("expected {n} points, found {} coordinates", coords.len()));
    }
    Ok(coords.chunks_exact(3).take(n).map(|c| Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32)).collect())
}

/// The first position of `needle` in `haystack`.
pub(crate) fn find(haystack: &[u8], needle: &[u8]) -> Option<usize> {
    haystack.windows(needle.len()).position(|w| w == needle)
}

/// The value of `name="..."` in `text`.
pub(crate) fn attribute<'a>(text: &'a str, name: &str) -> Option<&'a str> {
    let pattern = format!(" {name}=\"");
    let start = text.find(&pattern)? + pattern.len();
    let len = text[start..].find('"')?;
    Some(&text[start..start + len])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_frame() -> Frame {
        Frame {
            time: 0.25,
            positions: vec![Vec3::new(0.0, 1.0, 2.0), Vec3::new(-1.5, 0.25, 3.0)],
            velocities: vec![Vec3::X, Vec3::Y],
            densities: vec![1000.0, 1001.0],
            pressures: vec![0.0, 12.5],
            ..Frame::default()
        }
    }

    #[test]
    fn written_points_read_back_exactly() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("p.vtu");
        let frame = sample_frame();
        write_particles_vtu(&path, &frame).unwrap();
        assert_eq!(read_vtu_points(&path).unwrap(), frame.positions);
    }

    /// Found by fuzzing: a huge `NumberOfPoints` or `offset` overflowed the byte-range arithmetic (a panic
    /// with overflow checks, a wrong range without).
    #[test]
    fn regression_overflowing_point_count_or_offset() {
        let count = b"<VTKFile type=\"UnstructuredGrid\"><Piece NumberOfPoints=\"1537228672809129302\"><Points>\
            <DataArray type=\"Float32\" format=\"appended\" offset=\"0\"/></Points><AppendedData encoding=\"raw\">_xxxxxxxx";
        assert!(parse_vtu_points(count).unwrap_err().contains("shorter"));
        let offset =
            b"<VTKFile type=\"UnstructuredGrid\"><Piece NumberOfPoints=\"1\"><Points><DataArray type=\"Float32\" \
            format=\"appended\" offset=\"18446744073709551615\"/></Points><AppendedData encoding=\"raw\">_xxxxxxxx";
        assert!(parse_vtu_points(offset).unwrap_err().contains("shorter"));
    }

    #[test]
    fn garbage_is_an_error_not_a_panic() {
        for junk in [&b""[..], b"<VTKFile type=\"UnstructuredGrid\"><Piece NumberOfPoints=\"9\">", b"\xff\xfe"] {
            assert!(parse_vtu_points(junk).is_err());
        }
    }
}
