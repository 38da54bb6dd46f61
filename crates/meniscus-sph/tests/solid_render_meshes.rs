//! The meshes a renderer draws solids with: `World::initial_solid_meshes` (one per `[[solids]]` entry) moved
//! by the frame's poses must be the meshes the simulation uses (`World::solid_meshes`).

mod common;

use common::dfsph_config;
use meniscus_sph::Motion;
use meniscus_sph::{Aabb, Solid, SolidMotion, SolidShape, Transform, Vec3, World};

#[test]
fn initial_meshes_moved_by_frame_poses_are_the_current_solid_meshes() {
    let r = 0.02;
    let mut config = dfsph_config(
        r,
        Aabb::new(Vec3::ZERO, Vec3::new(0.8, 0.5, 0.3)),
        vec![Aabb::new(Vec3::ZERO, Vec3::new(0.2, 0.2, 0.3))],
    );
    let placed = |x: f32| Transform {
        translation: Vec3::new(x, 0.3, 0.15),
        rotation_axis: Vec3::Z,
        rotation_angle_deg: 20.0,
        ..Transform::default()
    };
    let boxed = Vec3::new(0.05, 0.04, 0.05);
    config.solids = vec![
        Solid {
            shape: SolidShape::Box { half_extents: boxed },
            transform: placed(0.5),
            motion: SolidMotion::Static,
            no_slip: true,
            inside: false,
        },
        Solid {
            shape: SolidShape::Sphere { radius: 0.05 },
            transform: placed(0.65),
            motion: SolidMotion::Kinematic(Motion::Rotation {
                center: Vec3::new(0.4, 0.3, 0.15),
                axis: Vec3::Z,
                rate: 2.0,
            }),
            no_slip: false,
            inside: false,
        },
        Solid {
            shape: SolidShape::Box { half_extents: boxed },
            transform: placed(0.3),
            motion: SolidMotion::Dynamic { density: 500.0 },
            no_slip: false,
            inside: false,
        },
    ];
    let mut world = World::new(config.clone()).unwrap();
    for _ in 0..5 {
        world.step().unwrap();
    }
    let initial = world.initial_solid_meshes();
    assert_eq!(initial.len(), 3);
    let spacing = 1.5 * r;
    assert_eq!(initial[0], config.solids[0].world_mesh(spacing), "the static box, where the scene puts it");
    let frame = world.frame();
    let current = world.solid_meshes();
    assert_eq!(frame.solids.len(), 2);
    for (pose, now) in frame.solids.iter().zip(&current) {
        assert!(pose.translation.length() > 0.0 || pose.rotation.angle_between(glam::Quat::IDENTITY) > 0.0);
        let base = &initial[pose.solid_index];
        assert_eq!(base.triangles, now.triangles);
        for (x0, x) in base.vertices.iter().zip(&now.vertices) {
            let moved = pose.rotation * *x0 + pose.translation;
            assert!((moved - *x).length() < 1e-5, "solid {}: {moved} vs {x}", pose.solid_index);
        }
    }
}
