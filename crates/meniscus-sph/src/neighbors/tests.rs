//! The grid and the lists against brute force.

use super::*;

/// A small deterministic generator (xorshift), so the test needs no crate.
pub(crate) fn random_points(n: usize, seed: u64, domain: Aabb) -> Vec<Vec3> {
    let mut s = seed;
    let mut next = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 40) as Real / (1u64 << 24) as Real
    };
    (0..n).map(|_| domain.min + Vec3::new(next(), next(), next()) * domain.size()).collect()
}

fn grid_lists(points: &[Vec3], domain: Aabb, h: Real) -> Vec<Vec<u32>> {
    let mut grid = UniformGrid::new(domain, h);
    grid.rebuild(points);
    let mut lists = NeighborLists::new();
    lists.rebuild(&grid, points, h, true);
    (0..points.len())
        .map(|i| {
            let mut v = lists.of(i).to_vec();
            v.sort_unstable();
            v
        })
        .collect()
}

#[test]
fn pack_tables_list_the_set_lanes_in_order() {
    for mask in 0..16usize {
        let lanes: Vec<u32> = (0..LANES as u32).filter(|&l| mask >> l & 1 == 1).collect();
        assert_eq!(PACK_COUNT[mask], lanes.len(), "mask {mask:04b}");
        assert_eq!(&PACK[mask][..lanes.len()], &lanes[..], "mask {mask:04b}");
    }
}

#[test]
fn grid_matches_brute_force_on_random_points() {
    let domain = Aabb::new(Vec3::new(-0.3, 0.0, 0.1), Vec3::new(0.5, 0.4, 0.6));
    for (seed, h) in [(1, 0.05), (7, 0.11), (42, 0.031)] {
        let points = random_points(2000, seed, domain);
        assert_eq!(grid_lists(&points, domain, h), brute_force_neighbors(&points, &points, h, true));
    }
}

/// Lists from [`NeighborLists::rebuild_sorted`], translated back to the original point indices.
fn sorted_grid_lists(points: &[Vec3], domain: Aabb, cell: Real, h: Real) -> Vec<Vec<u32>> {
    let mut grid = UniformGrid::new(domain, cell);
    grid.rebuild(points);
    let perm = grid.sorted_index().to_vec();
    grid.mark_sorted();
    let mut lists = NeighborLists::new();
    lists.rebuild_sorted(&grid, h);
    let mut found = vec![Vec::new(); points.len()];
    for (slot, &original) in perm.iter().enumerate() {
        let neighbours = lists.of(slot);
        assert!(neighbours.windows(2).all(|w| w[0] < w[1]), "slot lists are ascending");
        let mut v: Vec<u32> = neighbours.iter().map(|&j| perm[j as usize]).collect();
        v.sort_unstable();
        found[original as usize] = v;
    }
    found
}

#[test]
fn cell_sweep_in_sorted_order_matches_brute_force() {
    let domain = Aabb::new(Vec3::new(-0.3, 0.0, 0.1), Vec3::new(0.5, 0.4, 0.6));
    for (seed, cell, h) in [(1, 0.05, 0.05), (7, 0.11, 0.11), (42, 0.031, 0.031), (11, 0.035, 0.07)] {
        let mut points = random_points(2000, seed, domain);
        // Points outside the domain are clamped into the border cells and must still be found.
        points.extend([Vec3::new(-0.5, 0.2, 0.2), Vec3::new(-0.47, 0.2, 0.2), Vec3::new(0.2, 0.9, 0.3)]);
        assert_eq!(sorted_grid_lists(&points, domain, cell, h), brute_force_neighbors(&points, &points, h, true));
    }
}

#[test]
fn boundary_distances_are_classified_like_brute_force() {
    // Pairs at 0.9999 h, h and 1.0001 h along several directions, including across cell boundaries.
    let h: Real = 0.1;
    let domain = Aabb::new(Vec3::ZERO, Vec3::splat(1.0));
    let mut points = Vec::new();
    let dirs = [Vec3::X, Vec3::Y, Vec3::Z, Vec3::new(1.0, 1.0, 1.0).normalize(), Vec3::new(-1.0, 0.5, 0.0).normalize()];
    for (k, dir) in dirs.iter().enumerate() {
        for (m, f) in [0.9999, 1.0, 1.0001].iter().enumerate() {
            let base = Vec3::new(0.2 + 0.13 * k as Real, 0.3 + 0.17 * m as Real, 0.5);
            points.push(base);
            points.push(base + *dir * (h * f));
        }
    }
    let grid = grid_lists(&points, domain, h);
    let brute = brute_force_neighbors(&points, &points, h, true);
    assert_eq!(grid, brute);
    assert_eq!(sorted_grid_lists(&points, domain, h, h), brute);
    // The 0.9999 h pairs must be neighbours and the 1.0001 h pairs must not.
    for k in 0..dirs.len() {
        let near = k * 6;
        let far = k * 6 + 4;
        assert!(brute[near].contains(&(near as u32 + 1)));
        assert!(!brute[far].contains(&(far as u32 + 1)));
    }
}

#[test]
fn cells_smaller_than_the_radius_give_the_same_neighbours() {
    let domain = Aabb::new(Vec3::new(-0.3, 0.0, 0.1), Vec3::new(0.5, 0.4, 0.6));
    let points = random_points(2000, 11, domain);
    let h = 0.07;
    let mut grid = UniformGrid::new(domain, 0.5 * h);
    grid.rebuild(&points);
    let mut lists = NeighborLists::new();
    lists.rebuild(&grid, &points, h, true);
    let found: Vec<Vec<u32>> = (0..points.len())
        .map(|i| {
            let mut v = lists.of(i).to_vec();
            v.sort_unstable();
            v
        })
        .collect();
    assert_eq!(found, brute_force_neighbors(&points, &points, h, true));
}

#[test]
fn points_outside_the_domain_are_still_found() {
    let h = 0.1;
    let domain = Aabb::new(Vec3::ZERO, Vec3::splat(0.5));
    let points = vec![Vec3::new(-0.5, 0.2, 0.2), Vec3::new(-0.45, 0.2, 0.2), Vec3::new(0.05, 0.2, 0.2)];
    assert_eq!(grid_lists(&points, domain, h), brute_force_neighbors(&points, &points, h, true));
}

#[test]
fn z_order_permutation_is_a_permutation() {
    let domain = Aabb::new(Vec3::ZERO, Vec3::splat(1.0));
    let points = random_points(500, 3, domain);
    let mut grid = UniformGrid::new(domain, 0.1);
    grid.rebuild(&points);
    let mut perm = z_order_permutation(&grid, &points);
    perm.sort_unstable();
    assert_eq!(perm, (0..500).collect::<Vec<u32>>());
}

#[test]
fn morton_code_interleaves_bits() {
    assert_eq!(morton_code([1, 0, 0]), 0b001);
    assert_eq!(morton_code([0, 1, 0]), 0b010);
    assert_eq!(morton_code([0, 0, 1]), 0b100);
    assert_eq!(morton_code([3, 0, 0]), 0b001_001);
}

#[test]
fn parallel_counting_sort_is_the_stable_sort_by_cell() {
    let domain = Aabb::new(Vec3::new(-0.3, 0.0, 0.1), Vec3::new(0.5, 0.4, 0.6));
    let points = random_points(20_000, 5, domain);
    let h = 0.04;
    for threads in [1, 2, 3, 8] {
        let mut grid = UniformGrid::new(domain, h);
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| grid.rebuild(&points));
        let cell = |i: usize| grid.linear(grid.cell_coords(points[i])) as u32;
        let mut expected: Vec<u32> = (0..points.len() as u32).collect();
        expected.sort_by_key(|&i| cell(i as usize));
        assert_eq!(grid.sorted_index(), &expected[..], "{threads} threads");
        for (slot, &i) in expected.iter().enumerate() {
            let c = cell(i as usize) as usize;
            assert!((grid.cell_start[c] as usize..grid.cell_start[c + 1] as usize).contains(&slot));
            assert_eq!(grid.sorted_cell[slot], c as u32);
            assert_eq!(Vec3::from(grid.sorted_position[slot]), points[i as usize]);
            assert_eq!(grid.sorted_lanes[1][slot], points[i as usize].y);
        }
        assert_eq!(grid.cell_start[grid.cell_start.len() - 1] as usize, points.len());
    }
}
