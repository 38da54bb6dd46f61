// Shared by every Meniscus GPU module: the step's parameters, the uniform grid and the cubic spline kernel.

struct Params {
    // Grid origin (m, the container's min corner less one cell) and 1 / cell size (1/m).
    origin_inv_cell: vec4f,
    // Cells along x, y, z; fluid particle count.
    dims_n: vec4u,
    // Boundary particle count; workgroups along x of a 2D dispatch; fewest neighbours for the divergence
    // solve; number of per-workgroup partials (the reduced value goes to that index).
    counts: vec4u,
    // Kernel support h (m), 1/h, cubic-spline k = 8/(π h³), l = 48/(π h³).
    kernel: vec4f,
    // Particle mass (kg), rest density ρ₀ (kg/m³), this step's Δt and the previous step's (s).
    fluid: vec4f,
    // 2(d+2) ν (Monaghan form) or 2ν (Morris form) (m²/s), 2(d+2) ν_boundary (m²/s), XSPH c·m/Δt_prev (kg/s),
    // ε h² (m²).
    viscous: vec4f,
    // Gravity (m/s²); w = 1 for the Morris form of the fluid viscosity, 0 for the Monaghan form.
    gravity: vec4f,
    // Container box (m).
    box_min: vec4f,
    box_max: vec4f,
    // The running solve's stopping rule: mean residual bound η (the residual's unit), fewest and most iterations,
    // particle count (as f32).
    solve: vec4f,
}

@group(0) @binding(0) var<uniform> p: Params;

const WG: u32 = 128u;

// Particle index of invocation `t` of workgroup `wg` in a 2D dispatch of WG-wide workgroups.
fn flat_workgroup(wg: vec3u) -> u32 {
    return wg.x + wg.y * p.counts.y;
}

// The cell of `x`, clamped to the interior cells so that its 3×3×3 block lies inside the grid.
fn cell_of(x: vec3f) -> vec3i {
    let c = vec3i(floor((x - p.origin_inv_cell.xyz) * p.origin_inv_cell.w));
    return clamp(c, vec3i(1), vec3i(p.dims_n.xyz) - 2);
}

fn cell_index(c: vec3i) -> u32 {
    let d = vec3i(p.dims_n.xyz);
    return u32((c.z * d.y + c.y) * d.x + c.x);
}

// The index of the first cell of row `r` (0..9) of the 3×3×3 block around cell `c`: the three cells of a row
// are consecutive in x, so their particles are one range of the cell-sorted arrays.
fn row_first_cell(c: vec3i, r: u32) -> u32 {
    let dy = i32(r % 3u) - 1;
    let dz = i32(r / 3u) - 1;
    return cell_index(vec3i(c.x - 1, c.y + dy, c.z + dz));
}

// Cubic spline W(q) for q = r/h (Koschier et al. 2019, eq. 4), 1/m³.
fn kernel_w(q: f32) -> f32 {
    let k = p.kernel.z;
    if q <= 0.5 {
        let q2 = q * q;
        return k * (6.0 * q2 * q - 6.0 * q2 + 1.0);
    }
    if q <= 1.0 {
        let f = 1.0 - q;
        return k * 2.0 * f * f * f;
    }
    return 0.0;
}

// ∇W for d = xᵢ − xⱼ of length `len` (1/m⁴); zero outside the support and at d = 0.
fn kernel_grad(d: vec3f, len: f32) -> vec3f {
    let h = p.kernel.x;
    let inv_h = p.kernel.y;
    let l = p.kernel.w;
    let q = len * inv_h;
    if q > 1.0 {
        return vec3f(0.0);
    }
    var inv_len = 0.0;
    if len > 1.0e-9 * h {
        inv_len = 1.0 / len;
    }
    let gq = d * (inv_h * inv_len);
    if q <= 0.5 {
        return gq * (l * q * (3.0 * q - 2.0));
    }
    let f = 1.0 - q;
    return gq * (-l * f * f);
}
