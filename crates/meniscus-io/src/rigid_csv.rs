//! Pose log of moving solids and rigid bodies: one CSV row per solid per frame. The file is created atomically
//! with the first frame's rows, later frames are appended (constant cost per frame); a run killed mid-append
//! leaves at most one unterminated last line, which [`PoseLog::resume`] drops. Columns: `time` (s), `solid` (index of its `[[solids]]`
//! entry), `kind` (`kinematic`|`dynamic`), position `x,y,z` (m; the centre of mass of a dynamic body, the
//! translation of a kinematic solid's initial placement), orientation quaternion `qx,qy,qz,qw`, linear velocity
//! `vx,vy,vz` (m/s) and angular velocity `wx,wy,wz` (rad/s). A run resumed from a checkpoint continues the
//! log with [`PoseLog::resume`].

use crate::csv_log::CsvLog;
use meniscus_sph::SolidPose;
use meniscus_sph::{Real, TriangleMesh};
use meniscus_surface::TriMesh;
use std::io;
use std::path::Path;

/// The CSV header.
pub const HEADER: &str = "time,solid,kind,x,y,z,qx,qy,qz,qw,vx,vy,vz,wx,wy,wz";

/// Writes `path`: created (header and rows) on the first [`PoseLog::record`], appended to afterwards.
#[derive(Debug)]
pub struct PoseLog {
    log: CsvLog,
    /// Rows formatted by the current record (reused).
    rows: String,
}

impl PoseLog {
    /// A log that will write `path` (nothing is written before the first record).
    pub fn new(path: &Path) -> Self {
        Self { log: CsvLog::new(path, HEADER), rows: String::new() }
    }

    /// Continues the log of a run resumed at `time` (s, the checkpoint's simulated time): keeps the rows of
    /// the existing `path` up to and including `time`, drops later ones (the interrupted run may have got
    /// further than its checkpoint) and an unterminated or malformed line with everything after it, and
    /// rewrites the file at once. A missing file starts an empty log; a file with another header is an
    /// [`io::ErrorKind::InvalidData`] error (it is not a pose log).
    pub fn resume(path: &Path, time: Real) -> io::Result<Self> {
        let keep = |cell: &str| cell.parse::<Real>().is_ok_and(|t| t <= time);
        Ok(Self { log: CsvLog::resume(path, HEADER, keep)?, rows: String::new() })
    }

    /// Adds one row per pose at `time` (s): creates the file with the header on the first call, appends after.
    pub fn record(&mut self, time: Real, poses: &[SolidPose]) -> io::Result<()> {
        use std::fmt::Write as _;
        self.rows.clear();
        for p in poses {
            let (x, q, v, w) = (p.position, p.orientation, p.linear_velocity, p.angular_velocity);
            let kind = if p.dynamic { "dynamic" } else { "kinematic" };
            let _ = writeln!(
                self.rows,
                "{time},{},{kind},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                p.solid_index, x.x, x.y, x.z, q.x, q.y, q.z, q.w, v.x, v.y, v.z, w.x, w.y, w.z
            );
        }
        self.log.append(&self.rows)
    }

    /// The file written.
    pub fn path(&self) -> &Path {
        self.log.path()
    }
}

/// A solid's world mesh as an exporter mesh (no normals).
pub fn to_trimesh(mesh: &TriangleMesh) -> TriMesh {
    TriMesh { vertices: mesh.vertices.clone(), normals: Vec::new(), triangles: mesh.triangles.clone() }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Quat;
    use meniscus_sph::Vec3;

    #[test]
    fn rows_read_back_with_the_header() {
        let dir = tempfile::tempdir().unwrap();
        let mut log = PoseLog::new(&dir.path().join("bodies.csv"));
        let pose = SolidPose {
            solid_index: 2,
            rotation: Quat::IDENTITY,
            translation: Vec3::ZERO,
            position: Vec3::new(1.0, 2.0, 3.0),
            orientation: Quat::from_rotation_z(0.5),
            linear_velocity: Vec3::new(0.0, -1.5, 0.0),
            angular_velocity: Vec3::new(0.0, 0.0, 0.25),
            dynamic: true,
        };
        log.record(0.0, &[pose]).unwrap();
        log.record(0.5, &[pose]).unwrap();
        let text = std::fs::read_to_string(log.path()).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], HEADER);
        assert_eq!(lines.len(), 3);
        let cells: Vec<&str> = lines[2].split(',').collect();
        assert_eq!(cells.len(), HEADER.split(',').count());
        assert_eq!((cells[0], cells[1], cells[2], cells[4], cells[11]), ("0.5", "2", "dynamic", "2", "-1.5"));
        let qw: f32 = cells[9].parse().unwrap();
        assert!((qw - 0.25f32.cos()).abs() < 1e-6);
    }

    fn pose(solid_index: usize) -> SolidPose {
        SolidPose {
            solid_index,
            rotation: Quat::IDENTITY,
            translation: Vec3::ZERO,
            position: Vec3::new(0.1, 0.2, 0.3),
            orientation: Quat::IDENTITY,
            linear_velocity: Vec3::ZERO,
            angular_velocity: Vec3::ZERO,
            dynamic: false,
        }
    }

    /// Frame times of an f32 run: 1/30 s steps summed, so they are not round decimals.
    fn times() -> Vec<Real> {
        (0..6).map(|k| k as Real / 30.0).collect()
    }

    #[test]
    fn resume_keeps_rows_up_to_the_checkpoint_drops_later_ones_and_continues_identically() {
        let dir = tempfile::tempdir().unwrap();
        let (whole, cut) = (dir.path().join("whole.csv"), dir.path().join("cut.csv"));
        let (mut a, mut b) = (PoseLog::new(&whole), PoseLog::new(&cut));
        for &t in &times() {
            a.record(t, &[pose(0), pose(3)]).unwrap();
        }
        // The interrupted run got to frame 4; its checkpoint is at frame 2.
        for &t in &times()[..5] {
            b.record(t, &[pose(0), pose(3)]).unwrap();
        }
        let mut b = PoseLog::resume(&cut, times()[2]).unwrap();
        let kept = std::fs::read_to_string(&cut).unwrap();
        assert_eq!(kept.lines().count(), 1 + 3 * 2, "{kept}");
        for &t in &times()[3..] {
            b.record(t, &[pose(0), pose(3)]).unwrap();
        }
        assert_eq!(std::fs::read(&whole).unwrap(), std::fs::read(&cut).unwrap());
    }

    #[test]
    fn resume_drops_a_truncated_last_line() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bodies.csv");
        let mut log = PoseLog::new(&path);
        log.record(0.0, &[pose(1)]).unwrap();
        log.record(0.5, &[pose(1)]).unwrap();
        let mut text = std::fs::read_to_string(&path).unwrap();
        let complete = text.clone();
        text.push_str("1,1,kinematic,0.1,0.2"); // killed mid-row
        std::fs::write(&path, &text).unwrap();
        PoseLog::resume(&path, 2.0).unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), complete);
        // A row cut after a complete number but before its newline is dropped as well.
        std::fs::write(&path, format!("{complete}1,1,kinematic")).unwrap();
        PoseLog::resume(&path, 2.0).unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), complete);
    }

    #[test]
    fn resume_without_a_file_starts_empty_and_refuses_a_foreign_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bodies.csv");
        let mut log = PoseLog::resume(&path, 1.0).unwrap();
        assert!(!path.exists());
        log.record(1.5, &[pose(0)]).unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap().lines().count(), 2);
        let other = dir.path().join("other.csv");
        std::fs::write(&other, "a,b,c\n1,2,3\n").unwrap();
        let err = PoseLog::resume(&other, 1.0).unwrap_err();
        assert_eq!(err.kind(), io::ErrorKind::InvalidData);
        assert_eq!(std::fs::read_to_string(&other).unwrap(), "a,b,c\n1,2,3\n", "a foreign file is left alone");
    }
}
