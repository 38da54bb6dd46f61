//! Fluid particles, stored as one array per field (structure of arrays).

use crate::{Real, Vec3};
use rayon::prelude::*;

/// The fluid particles of a world. All particles share one mass.
#[derive(Debug, Clone, Default)]
pub struct FluidParticles {
    /// Positions (m).
    pub positions: Vec<Vec3>,
    /// Velocities (m/s).
    pub velocities: Vec<Vec3>,
    /// Accelerations from non-pressure forces or all forces, depending on the solver (m/s²).
    pub accelerations: Vec<Vec3>,
    /// Densities from the last density evaluation (kg/m³).
    pub densities: Vec<Real>,
    /// Pressures from the last pressure evaluation (Pa).
    pub pressures: Vec<Real>,
    /// Mass of every particle (kg).
    pub mass: Real,
}

impl FluidParticles {
    /// Particles at rest at `positions`, with mass `mass` (kg) and density `rest_density` (kg/m³).
    pub fn at_rest(positions: Vec<Vec3>, mass: Real, rest_density: Real) -> Self {
        let n = positions.len();
        Self {
            positions,
            velocities: vec![Vec3::ZERO; n],
            accelerations: vec![Vec3::ZERO; n],
            densities: vec![rest_density; n],
            pressures: vec![0.0; n],
            mass,
        }
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// True when there are no particles.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Appends a particle at `position` moving at `velocity` (m/s), with density `density` (kg/m³), no
    /// acceleration and zero pressure; every field grows by one (may allocate).
    pub fn push(&mut self, position: Vec3, velocity: Vec3, density: Real) {
        self.positions.push(position);
        self.velocities.push(velocity);
        self.accelerations.push(Vec3::ZERO);
        self.densities.push(density);
        self.pressures.push(0.0);
    }

    /// Keeps the particles whose `keep` entry is true (one entry per particle), in order, in every field;
    /// returns how many were removed.
    pub fn retain_mask(&mut self, keep: &[bool]) -> usize {
        debug_assert_eq!(keep.len(), self.len());
        let before = self.len();
        retain_by_mask(&mut self.positions, keep);
        retain_by_mask(&mut self.velocities, keep);
        retain_by_mask(&mut self.accelerations, keep);
        retain_by_mask(&mut self.densities, keep);
        retain_by_mask(&mut self.pressures, keep);
        before - self.len()
    }

    /// Reorders every field so that new index `k` holds what old index `perm[k]` held.
    pub fn permute(&mut self, perm: &[u32]) {
        self.permute_with(perm, &mut PermuteScratch::default());
    }

    /// [`Self::permute`] through reused scratch buffers (no allocation once they have grown).
    pub(crate) fn permute_with(&mut self, perm: &[u32], scratch: &mut PermuteScratch) {
        permute_into(&mut self.positions, perm, &mut scratch.vectors);
        permute_into(&mut self.velocities, perm, &mut scratch.vectors);
        permute_into(&mut self.accelerations, perm, &mut scratch.vectors);
        permute_into(&mut self.densities, perm, &mut scratch.scalars);
        permute_into(&mut self.pressures, perm, &mut scratch.scalars);
    }
}

/// Keeps `values[i]` where `keep[i]`, in order (a per-particle array following [`FluidParticles::retain_mask`];
/// an array of another length is left alone).
pub(crate) fn retain_by_mask<T>(values: &mut Vec<T>, keep: &[bool]) {
    if values.len() != keep.len() {
        return;
    }
    let mut k = keep.iter();
    values.retain(|_| *k.next().unwrap_or(&true));
}

/// Scratch buffers for [`FluidParticles::permute_with`].
#[derive(Debug, Clone, Default)]
pub(crate) struct PermuteScratch {
    vectors: Vec<Vec3>,
    scalars: Vec<Real>,
}

/// Reorders `values` like [`permute_in_place`], building the result in `scratch` (in parallel: this runs every
/// step for every per-particle array) and swapping the buffers.
pub(crate) fn permute_into<T: Copy + Send + Sync + Default>(values: &mut Vec<T>, perm: &[u32], scratch: &mut Vec<T>) {
    debug_assert_eq!(values.len(), perm.len());
    scratch.resize(perm.len(), T::default());
    let source = &*values;
    scratch
        .par_iter_mut()
        .zip(perm.par_iter())
        .with_min_len(PERMUTE_MIN_LEN)
        .for_each(|(v, &i)| *v = source[i as usize]);
    std::mem::swap(values, scratch);
}

/// Elements per rayon task in [`permute_into`] (a gather is cheap per element).
const PERMUTE_MIN_LEN: usize = 4096;

/// Reorders `values` so that `values[k]` becomes the old `values[perm[k]]`.
pub(crate) fn permute_in_place<T: Copy>(values: &mut Vec<T>, perm: &[u32]) {
    debug_assert_eq!(values.len(), perm.len());
    let reordered: Vec<T> = perm.iter().map(|&i| values[i as usize]).collect();
    *values = reordered;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn permute_moves_every_field_together() {
        let mut p = FluidParticles::at_rest(vec![Vec3::X, Vec3::Y, Vec3::Z], 1.0, 1000.0);
        p.densities = vec![1.0, 2.0, 3.0];
        p.permute(&[2, 0, 1]);
        assert_eq!(p.positions, vec![Vec3::Z, Vec3::X, Vec3::Y]);
        assert_eq!(p.densities, vec![3.0, 1.0, 2.0]);
    }

    #[test]
    fn push_and_retain_keep_the_fields_together() {
        let mut p = FluidParticles::at_rest(vec![Vec3::X, Vec3::Y], 1.0, 1000.0);
        p.push(Vec3::Z, Vec3::ONE, 990.0);
        assert_eq!((p.len(), p.velocities[2], p.densities[2], p.pressures.len()), (3, Vec3::ONE, 990.0, 3));
        assert_eq!(p.retain_mask(&[true, false, true]), 1);
        assert_eq!(p.positions, vec![Vec3::X, Vec3::Z]);
        assert_eq!(p.velocities, vec![Vec3::ZERO, Vec3::ONE]);
        assert_eq!((p.accelerations.len(), p.densities, p.pressures.len()), (2, vec![1000.0, 990.0], 2));
    }
}
