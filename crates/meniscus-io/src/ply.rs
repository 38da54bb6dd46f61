//! PLY point clouds (binary little endian): `x y z vx vy vz density pressure` per vertex, readable by
//! Blender, MeshLab, trimesh and plyfile. [`read_ply_points`] reads positions from any binary or ASCII PLY
//! whose vertex element has float/double `x y z` properties.

use crate::atomic::write_atomically;
use meniscus_sph::{Frame, Vec3};
use std::io::{self, Write};
use std::path::Path;

/// Writes the particles of `frame` as a binary PLY point cloud, atomically.
pub fn write_particles_ply(path: &Path, frame: &Frame) -> io::Result<()> {
    write_atomically(path, |w| {
        write!(
            w,
            "ply\nformat binary_little_endian 1.0\ncomment Meniscus particles, t = {} s\nelement vertex {}\n\
             property float x\nproperty float y\nproperty float z\n\
             property float vx\nproperty float vy\nproperty float vz\n\
             property float density\nproperty float pressure\nend_header\n",
            frame.time,
            frame.len()
        )?;
        for i in 0..frame.len() {
            let (p, v) = (frame.positions[i], frame.velocities[i]);
            for value in [p.x, p.y, p.z, v.x, v.y, v.z, frame.densities[i], frame.pressures[i]] {
                w.write_all(&value.to_le_bytes())?;
            }
        }
        Ok(())
    })
}

/// Writes diffuse particles as a binary PLY point cloud, atomically: `x y z vx vy vz lifetime` (float) and
/// `type` (uchar: 0 spray, 1 foam, 2 bubble).
pub fn write_diffuse_ply(path: &Path, time: f64, d: &meniscus_sph::DiffuseParticles) -> io::Result<()> {
    write_atomically(path, |w| {
        write!(
            w,
            "ply\nformat binary_little_endian 1.0\ncomment Meniscus diffuse particles, t = {time} s\nelement vertex {}\n\
             property float x\nproperty float y\nproperty float z\n\
             property float vx\nproperty float vy\nproperty float vz\n\
             property float lifetime\nproperty uchar type\nend_header\n",
            d.len()
        )?;
        for i in 0..d.len() {
            let (p, v) = (d.positions[i], d.velocities[i]);
            for value in [p.x, p.y, p.z, v.x, v.y, v.z, d.lifetimes[i]] {
                w.write_all(&value.to_le_bytes())?;
            }
            w.write_all(&[d.kinds[i] as u8])?;
        }
        Ok(())
    })
}

/// Errors reading a PLY file.
pub type PlyReadError = crate::read_error::FileReadError;

/// Reads the vertex positions of a PLY file.
pub fn read_ply_points(path: &Path) -> Result<Vec<Vec3>, PlyReadError> {
    crate::read_error::read_and_parse(path, parse_ply_points)
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Encoding {
    Ascii,
    BinaryLittle,
    BinaryBig,
}

fn type_size(t: &str) -> Option<usize> {
    Some(match t {
        "char" | "uchar" | "int8" | "uint8" => 1,
        "short" | "ushort" | "int16" | "uint16" => 2,
        "int" | "uint" | "float" | "int32" | "uint32" | "float32" => 4,
        "double" | "float64" => 8,
        _ => return None,
    })
}

/// Parses the vertex positions of PLY bytes (what [`read_ply_points`] does after reading the file).
pub fn parse_ply_points(bytes: &[u8]) -> Result<Vec<Vec3>, String> {
    let header_end = bytes.windows(11).position(|w| w == b"end_header\n").ok_or("no end_header line")? + 11;
    let header = std::str::from_utf8(&bytes[..header_end]).map_err(|_| "header is not UTF-8")?;
    let mut lines = header.lines();
    if lines.next() != Some("ply") {
        return Err("not a PLY file (missing `ply` magic)".into());
    }
    let mut encoding = None;
    let mut count = None;
    let mut in_vertex = false;
    let mut props: Vec<(String, String)> = Vec::new();
    for line in lines {
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.as_slice() {
            ["format", "ascii", _] => encoding = Some(Encoding::Ascii),
            ["format", "binary_little_endian", _] => encoding = Some(Encoding::BinaryLittle),
            ["format", "binary_big_endian", _] => encoding = Some(Encoding::BinaryBig),
            ["element", name, n] => {
                if count.is_some() && in_vertex {
                    in_vertex = false;
                } else if *name == "vertex" {
                    count = Some(n.parse::<usize>().map_err(|_| "bad vertex count")?);
                    in_vertex = true;
                } else if count.is_none() {
                    return Err("elements before `vertex` are not supported".into());
                }
            }
            ["property", "list", ..] if in_vertex => return Err("list properties on vertices are not supported".into()),
            ["property", ty, name] if in_vertex => props.push((ty.to_string(), name.to_string())),
            _ => {}
        }
    }
    let encoding = encoding.ok_or("no format line")?;
    let n = count.ok_or("no vertex element")?;
    let index = |axis: &str| props.iter().position(|(_, name)| name == axis).ok_or(format!("no `{axis}` property"));
    let (ix, iy, iz) = (index("x")?, index("y")?, index("z")?);
    match encoding {
        Encoding::Ascii => {
            let body = std::str::from_utf8(&bytes[header_end..]).map_err(|_| "body is not UTF-8")?;
            body.lines()
                .take(n)
                .map(|l| {
                    let v: Vec<f32> = l.split_whitespace().map(|t| t.parse().unwrap_or(f32::NAN)).collect();
                    if v.len() < props.len() {
                        Err("short vertex line".to_string())
                    } else {
                        Ok(Vec3::new(v[ix], v[iy], v[iz]))
                    }
                })
                .collect::<Result<Vec<_>, _>>()
                .and_then(|pts| if pts.len() == n { Ok(pts) } else { Err("fewer vertices than declared".into()) })
        }
        _ => {
            let sizes: Vec<usize> = props
                .iter()
                .map(|(t, _)| type_size(t).ok_or(format!("unknown type `{t}`")))
                .collect::<Result<_, _>>()?;
            let stride: usize = sizes.iter().sum();
            let offset = |i: usize| sizes[..i].iter().sum::<usize>();
            let read = |rec: &[u8], i: usize| -> Result<f32, String> {
                let b = &rec[offset(i)..offset(i) + sizes[i]];
                let little = encoding == Encoding::BinaryLittle;
                match (props[i].0.as_str(), little) {
                    ("float" | "float32", true) => Ok(f32::from_le_bytes(b.try_into().unwrap())),
                    ("float" | "float32", false) => Ok(f32::from_be_bytes(b.try_into().unwrap())),
                    ("double" | "float64", true) => Ok(f64::from_le_bytes(b.try_into().unwrap()) as f32),
                    ("double" | "float64", false) => Ok(f64::from_be_bytes(b.try_into().unwrap()) as f32),
                    (t, _) => Err(format!("coordinate type `{t}` is not float or double")),
                }
            };
            let short = "file shorter than the header declares";
            let end = n.checked_mul(stride).and_then(|len| len.checked_add(header_end)).ok_or(short)?;
            let body = bytes.get(header_end..end).ok_or(short)?;
            body.chunks_exact(stride).map(|rec| Ok(Vec3::new(read(rec, ix)?, read(rec, iy)?, read(rec, iz)?))).collect()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn written_points_read_back_exactly() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("p.ply");
        let frame = Frame {
            positions: vec![Vec3::new(0.5, 1.0, -2.0), Vec3::new(3.0, 0.0, 0.25)],
            velocities: vec![Vec3::ZERO; 2],
            densities: vec![1000.0; 2],
            pressures: vec![0.0; 2],
            ..Frame::default()
        };
        write_particles_ply(&path, &frame).unwrap();
        assert_eq!(read_ply_points(&path).unwrap(), frame.positions);
    }

    #[test]
    fn ascii_ply_is_read() {
        let text = b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n4 5 6\n";
        assert_eq!(parse_ply_points(text).unwrap(), vec![Vec3::new(1.0, 2.0, 3.0), Vec3::new(4.0, 5.0, 6.0)]);
    }

    /// Found by fuzzing: a vertex count near 2⁶² overflowed `count × record size` (a panic with overflow
    /// checks; without them a wrapped, too-short range and silently fewer points).
    #[test]
    fn regression_overflowing_vertex_count() {
        let text = b"ply\nformat binary_little_endian 1.0\nelement vertex 4611686018427387904\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
        assert!(parse_ply_points(text).unwrap_err().contains("shorter"));
    }

    #[test]
    fn truncated_binary_is_an_error() {
        let text = b"ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n\0\0\0\0";
        assert!(parse_ply_points(text).is_err());
    }
}
