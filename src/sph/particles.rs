//! Fluid particles as a struct of arrays, with one `permute` that reorders every array together.

use crate::Real;

/// State of the fluid particles (earth frame, SI units). Every array has one entry per particle.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FluidParticles {
    /// x position (m).
    pub x: Vec<Real>,
    /// y position (m).
    pub y: Vec<Real>,
    /// x velocity (m/s).
    pub vx: Vec<Real>,
    /// y velocity (m/s).
    pub vy: Vec<Real>,
    /// Density (kg/m³).
    pub density: Vec<Real>,
    /// Pressure (Pa), from the density by eq. (8).
    pub pressure: Vec<Real>,
    /// Mass per unit width (kg/m).
    pub mass: Vec<Real>,
    /// Identity of the particle in the initial lattice (stable across reorderings).
    pub id: Vec<u32>,
}

impl FluidParticles {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// True when there is no particle.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Appends one particle at rest.
    pub fn push(&mut self, position: [Real; 2], density: Real, pressure: Real, mass: Real) {
        let id = self.x.len() as u32;
        self.x.push(position[0]);
        self.y.push(position[1]);
        self.vx.push(0.0);
        self.vy.push(0.0);
        self.density.push(density);
        self.pressure.push(pressure);
        self.mass.push(mass);
        self.id.push(id);
    }

    /// Reorders every array so that new particle k is old particle `order[k]`; `scratch` is reused.
    pub fn permute(&mut self, order: &[usize], scratch: &mut Vec<Real>) {
        debug_assert_eq!(order.len(), self.len());
        for array in [
            &mut self.x,
            &mut self.y,
            &mut self.vx,
            &mut self.vy,
            &mut self.density,
            &mut self.pressure,
            &mut self.mass,
        ] {
            scratch.clear();
            scratch.extend(order.iter().map(|&k| array[k]));
            std::mem::swap(array, scratch);
        }
        // Ids are exact in a Real (below 2^53), so the same scratch buffer serves.
        scratch.clear();
        scratch.extend(order.iter().map(|&k| self.id[k] as Real));
        for (id, value) in self.id.iter_mut().zip(scratch.iter()) {
            *id = *value as u32;
        }
    }
}

/// The arrays a pair loop reads, each cut to the particle count. With their lengths equal
/// the compiler checks a neighbour index once for all of them, not once per array.
#[derive(Debug, Clone, Copy)]
pub struct Columns<'a> {
    /// x position (m).
    pub x: &'a [Real],
    /// y position (m).
    pub y: &'a [Real],
    /// x velocity (m/s).
    pub vx: &'a [Real],
    /// y velocity (m/s).
    pub vy: &'a [Real],
    /// Density (kg/m³).
    pub density: &'a [Real],
    /// Mass per unit width (kg/m).
    pub mass: &'a [Real],
}

impl FluidParticles {
    /// The pair loops' view of the arrays (`Columns`).
    #[inline(always)]
    pub fn columns(&self) -> Columns<'_> {
        let n = self.len();
        Columns {
            x: &self.x[..n],
            y: &self.y[..n],
            vx: &self.vx[..n],
            vy: &self.vy[..n],
            density: &self.density[..n],
            mass: &self.mass[..n],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn permute_moves_every_array_together() {
        let mut p = FluidParticles::default();
        for k in 0..5 {
            let v = k as Real;
            p.push([v, 10.0 + v], 1000.0 + v, v, 1.0 + v);
            p.vx[k] = 20.0 + v;
        }
        let mut scratch = Vec::new();
        p.permute(&[3, 0, 4, 1, 2], &mut scratch);
        assert_eq!(p.id, vec![3, 0, 4, 1, 2]);
        for k in 0..5 {
            let v = p.id[k] as Real;
            assert_eq!((p.x[k], p.y[k], p.vx[k]), (v, 10.0 + v, 20.0 + v));
            assert_eq!(
                (p.density[k], p.pressure[k], p.mass[k]),
                (1000.0 + v, v, 1.0 + v)
            );
        }
    }
}
