// The passes of one DFSPH step (Bender & Koschier 2015/2017, as `meniscus-sph`'s `dfsph_bender2017.rs`, whose
// doc comments give the equations) over cell-sorted particles, with Akinci 2012 boundary particles. The density
// pass finds the pairs by sweeping the 9 rows of 3 consecutive cells around each particle and lists the fluid
// neighbours for the rest of the step (the iterations then test no candidates); boundary sums come from cells.
// Reductions: a fixed tree per workgroup into `partials`, then `finish` in one workgroup in fixed order, so
// every result is the same from run to run.

@group(0) @binding(1) var<storage, read_write> pos: array<vec4f>;
@group(0) @binding(2) var<storage, read_write> vel: array<vec4f>;
// This step's summed stiffness increments κ̃ of the divergence (x) and constant-density (y) solves: the next
// step's warm starts.
@group(0) @binding(3) var<storage, read_write> warm: array<vec2f>;
// Σᵦ ψᵦ ∇Wᵢᵦ (xyz, kg/m⁴) and the DFSPH factor αᵢ (w).
@group(0) @binding(4) var<storage, read_write> site: array<vec4f>;
// ρᵢ (kg/m³), fluid + boundary neighbour count, listed fluid neighbours, the current stiffness κ̃ᵢ (m⁵/(kg s²)) the velocity passes read.
@group(0) @binding(5) var<storage, read_write> dens: array<vec4f>;
// Non-pressure acceleration (xyz, m/s²) and the pressure (w, Pa) accumulated over both solves.
@group(0) @binding(6) var<storage, read_write> acc: array<vec4f>;
@group(0) @binding(7) var<storage, read_write> partials: array<vec4f>;
@group(0) @binding(8) var<storage, read> cells: array<u32>;
// Boundary particles: position (xyz) and ψ (w, kg); their surface frames (normal, depth) for the no-slip
// friction; their cell starts on the same grid. The static boundary comes first, the moving solids' particles
// after it, with their own cell starts after the static ones (`boundary_row`), rebinned every step.
@group(0) @binding(9) var<storage, read> bpos: array<vec4f>;
@group(0) @binding(10) var<storage, read> bframe: array<vec4f>;
@group(0) @binding(11) var<storage, read> bcells: array<u32>;
// First non-finite position and velocity as u32::MAX − index (0: none), by atomicMax; the largest fluid
// neighbour count when some particle has more than MAX_NEIGHBORS (0: none).
@group(0) @binding(12) var<storage, read_write> faults: array<atomic<u32>, 4>;
// Each particle's fluid neighbours within h, found by the density pass for the whole step: neighbour k of
// particle i at k · n + i (consecutive particles read consecutive words), the first half of the slots in one
// buffer and the second in another, so that each binding stays within the adapter's binding size.
@group(0) @binding(13) var<storage, read_write> nbrs_lo: array<u32>;
@group(0) @binding(14) var<storage, read_write> nbrs_hi: array<u32>;
// Boundary particle velocities (xyz, m/s; zero for the static boundary).
@group(0) @binding(15) var<storage, read> bvel: array<vec4f>;
// Per fluid particle: Σᵦ ψᵦ vᵦ·∇Wᵢᵦ (x, kg/(m³ s), the moving boundary's share of Dρᵢ/Dt, fixed for the step) and
// Σ Δt κ̃ᵢ over this step's velocity passes, warm starts included (y, m⁵/(kg s)): times m, the factor of
// ψᵦ∇Wᵢᵦ in the impulse particle i gives a moving solid (read back for the rigid bodies).
@group(0) @binding(16) var<storage, read_write> bterms: array<vec2f>;

// The boundary particles of the three cells of the row starting at cell `first`: the static ones (`part` 0) or
// the moving ones (`part` 1, whose starts follow the static starts of every cell and their end), as [x, y).
fn boundary_row(first: u32, part: u32) -> vec2u {
    let at = select(first, first + p.dims_n.x * p.dims_n.y * p.dims_n.z + 1u, part == 1u);
    return vec2u(bcells[at], bcells[at + 3u]);
}

const MAX_NEIGHBORS: u32 = 64u;
const HALF_NEIGHBORS: u32 = 32u;

fn neighbor(k: u32, i: u32) -> u32 {
    if k < HALF_NEIGHBORS {
        return nbrs_lo[k * p.dims_n.w + i];
    }
    return nbrs_hi[(k - HALF_NEIGHBORS) * p.dims_n.w + i];
}

fn set_neighbor(k: u32, i: u32, j: u32) {
    if k < HALF_NEIGHBORS {
        nbrs_lo[k * p.dims_n.w + i] = j;
    } else {
        nbrs_hi[(k - HALF_NEIGHBORS) * p.dims_n.w + i] = j;
    }
}

var<workgroup> red: array<vec4f, WG>;
var<workgroup> solve_done: u32;

// The running solve's state, after the reduced value: iterations made, 1 once it stopped, the last mean residual,
// 1 once its first residual was reduced.
fn solve_state_index() -> u32 {
    return p.counts.w + 1u;
}

// Whether the running solve has stopped, as a workgroup-uniform value (every invocation must call it).
fn solve_stopped(t: u32) -> bool {
    if t == 0u {
        solve_done = u32(partials[solve_state_index()].y);
    }
    return workgroupUniformLoad(&solve_done) == 1u;
}

// Starts a solve: no iteration made, not stopped.
@compute @workgroup_size(1)
fn reset_solve() {
    partials[solve_state_index()] = vec4f(0.0);
}

// After a residual pass: reduces it like `finish`, then applies the CPU solver's rule, go on while
// (mean > η or iterations < fewest) and iterations < most; a stopped solve makes no more passes.
@compute @workgroup_size(128)
fn finish_solve(@builtin(local_invocation_index) t: u32) {
    if solve_stopped(t) {
        return;
    }
    reduce_partials(t);
    if t == 0u {
        var state = partials[solve_state_index()];
        // The first residual comes after the warm start, before any iteration.
        let iterations = select(0.0, state.x + 1.0, state.w == 1.0);
        let mean = red[0].x / p.solve.w;
        let go_on = (mean > p.solve.x || iterations < p.solve.y) && iterations < p.solve.z;
        partials[solve_state_index()] = vec4f(iterations, select(1.0, 0.0, go_on), mean, 1.0);
    }
}

// (Σ, max, Σ, max) per component: the one reduction every pass uses.
fn combine(a: vec4f, b: vec4f) -> vec4f {
    return vec4f(a.x + b.x, max(a.y, b.y), a.z + b.z, max(a.w, b.w));
}

// Reduces `value` over the workgroup into partials[wgi]; every invocation must call it.
fn reduce_workgroup(t: u32, wgi: u32, value: vec4f) {
    red[t] = value;
    for (var s = WG / 2u; s > 0u; s >>= 1u) {
        workgroupBarrier();
        if t < s {
            red[t] = combine(red[t], red[t + s]);
        }
    }
    if t == 0u {
        partials[wgi] = red[0];
    }
}

// Combines partials[0 .. counts.w] into partials[counts.w], in one workgroup, in a fixed order.
@compute @workgroup_size(128)
fn finish(@builtin(local_invocation_index) t: u32) {
    reduce_partials(t);
}

// Combines partials[0 .. counts.w] into partials[counts.w] (and red[0]), each invocation a fixed stride of them,
// then the workgroup's tree; every invocation of the single workgroup must call it.
fn reduce_partials(t: u32) {
    var v = vec4f(0.0);
    for (var k = t; k < p.counts.w; k += WG) {
        v = combine(v, partials[k]);
    }
    reduce_workgroup(t, p.counts.w, v);
}

// Step 1: ρᵢ = m W(0) + Σⱼ m Wᵢⱼ + Σᵦ ψᵦ Wᵢᵦ; αᵢ = 1/(|Σⱼ m∇Wᵢⱼ + Σᵦ ψᵦ∇Wᵢᵦ|² + Σⱼ |m∇Wᵢⱼ|²); the pressure reset.
@compute @workgroup_size(128)
fn densities(@builtin(workgroup_id) wg: vec3u, @builtin(local_invocation_index) t: u32) {
    let i = flat_workgroup(wg) * WG + t;
    if i >= p.dims_n.w {
        return;
    }
    let m = p.fluid.x;
    let h2 = p.kernel.x * p.kernel.x;
    let xi = pos[i].xyz;
    let c = cell_of(xi);
    var rho = m * p.kernel.z;
    var grad_sum = vec3f(0.0);
    var grad_sq = 0.0;
    var bgrad = vec3f(0.0);
    var source = 0.0;
    var count = 0u;
    var fluid = 0u;
    for (var r = 0u; r < 9u; r++) {
        let first = row_first_cell(c, r);
        for (var j = cells[first]; j < cells[first + 3u]; j++) {
            let d = xi - pos[j].xyz;
            let r2 = dot(d, d);
            if r2 <= h2 && j != i {
                let len = sqrt(r2);
                let g = m * kernel_grad(d, len);
                rho += m * kernel_w(len * p.kernel.y);
                grad_sum += g;
                grad_sq += dot(g, g);
                if fluid < MAX_NEIGHBORS {
                    set_neighbor(fluid, i, j);
                }
                fluid++;
            }
        }
        for (var part = 0u; part < 2u; part++) {
            let row = boundary_row(first, part);
            for (var b = row.x; b < row.y; b++) {
                let xb = bpos[b];
                let d = xi - xb.xyz;
                let r2 = dot(d, d);
                if r2 <= h2 {
                    let len = sqrt(r2);
                    let g = xb.w * kernel_grad(d, len);
                    rho += xb.w * kernel_w(len * p.kernel.y);
                    bgrad += g;
                    source += dot(bvel[b].xyz, g);
                    count++;
                }
            }
        }
    }
    let s = grad_sum + bgrad;
    let denom = dot(s, s) + grad_sq;
    var alpha = 0.0;
    if denom > 1.0e-9 * max(grad_sq, 1.17549435e-38) {
        alpha = 1.0 / denom;
    }
    if fluid > MAX_NEIGHBORS {
        atomicMax(&faults[2], fluid);
    }
    site[i] = vec4f(bgrad, alpha);
    bterms[i] = vec2f(source, 0.0);
    dens[i] = vec4f(rho, f32(count + fluid), f32(min(fluid, MAX_NEIGHBORS)), 0.0);
    acc[i].w = 0.0;
}

// Dρᵢ/Dt = Σⱼ m (vᵢ − vⱼ)·∇Wᵢⱼ + Σᵦ ψᵦ (vᵢ − vᵦ)·∇Wᵢᵦ, the boundary's sums taken by the density pass.
fn density_rate(i: u32) -> f32 {
    let m = p.fluid.x;
    let xi = pos[i].xyz;
    let vi = vel[i].xyz;
    var rate = dot(vi, site[i].xyz) - bterms[i].x;
    let listed = u32(dens[i].z);
    for (var k = 0u; k < listed; k++) {
        let j = neighbor(k, i);
        let d = xi - pos[j].xyz;
        rate += m * dot(vi - vel[j].xyz, kernel_grad(d, length(d)));
    }
    return rate;
}

// One residual pass of a solve, reduced (Σ) into partials. Divergence-free: Dρᵢ/Dt (0 with fewer than `counts.z`
// neighbours), κ̃ᵢ = residual αᵢ / Δt_prev. Constant density (`density`): ρ*ᵢ − ρ₀ with ρ*ᵢ = ρᵢ + Δt Dρᵢ/Dt,
// κ̃ᵢ = residual αᵢ / Δt². Only compression counts (residuals clamp at 0).
fn residual_pass(wg: vec3u, t: u32, density: bool) {
    if solve_stopped(t) {
        return;
    }
    let wgi = flat_workgroup(wg);
    let i = wgi * WG + t;
    var value = 0.0;
    if i < p.dims_n.w {
        let dt = p.fluid.z;
        if density {
            value = max(dens[i].x + dt * density_rate(i) - p.fluid.y, 0.0);
            dens[i].w = value * site[i].w / (dt * dt);
        } else {
            if dens[i].y >= f32(p.counts.z) {
                value = max(density_rate(i), 0.0);
            }
            dens[i].w = value * site[i].w / p.fluid.w;
        }
    }
    reduce_workgroup(t, wgi, vec4f(value, 0.0, 0.0, 0.0));
}

@compute @workgroup_size(128)
fn residual_divergence(@builtin(workgroup_id) wg: vec3u, @builtin(local_invocation_index) t: u32) {
    residual_pass(wg, t, false);
}

@compute @workgroup_size(128)
fn residual_density(@builtin(workgroup_id) wg: vec3u, @builtin(local_invocation_index) t: u32) {
    residual_pass(wg, t, true);
}

// vᵢ −= Δt (κ̃ᵢ Σᵦ ψᵦ∇Wᵢᵦ + Σⱼ (κ̃ᵢ + κ̃ⱼ) m∇Wᵢⱼ); the pressure gains κ̃ᵢ ρᵢ². Returns κ̃ᵢ.
fn velocity_update(i: u32, dt: f32) -> f32 {
    let m = p.fluid.x;
    let xi = pos[i].xyz;
    let ki = dens[i].w;
    var a = ki * site[i].xyz;
    let listed = u32(dens[i].z);
    for (var k = 0u; k < listed; k++) {
        let j = neighbor(k, i);
        let d = xi - pos[j].xyz;
        a += (m * (ki + dens[j].w)) * kernel_grad(d, length(d));
    }
    vel[i] = vec4f(vel[i].xyz - dt * a, 0.0);
    bterms[i].y += dt * ki;
    let rho = dens[i].x;
    acc[i].w += ki * rho * rho;
    return ki;
}

// Warm starts ([BK17]): κ̃ᵢ = ½ · last step's summed increments, which then start again from 0.
@compute @workgroup_size(128)
fn warm_divergence(@builtin(workgroup_id) wg: vec3u, @builtin(local_invocation_index) t: u32) {
    let i = flat_workgroup(wg) * WG + t;
    if i >= p.dims_n.w {
        return;
    }
    dens[i].w = 0.5 * warm[i].x;
    warm[i].x = 0.0;
}

// The same for the constant-density solve, after the prediction v* = v + Δt a.
@compute @workgroup_size(128)
fn warm_density(@builtin(workgroup_id) wg: vec3u, @builtin(local_invocation_index) t: u32) {
    let i = flat_workgroup(wg) * WG + t;
    if i >= p.dims_n.w {
        return;
    }
    vel[i] = vec4f(vel[i].xyz + p.fluid.z * acc[i].xyz, 0.0);
    dens[i].w = 0.5 * warm[i].y;
    warm[i].y = 0.0;
}

// One velocity pass of a solve (the constant-density one when `density`, at Δt, else the divergence-free one at
// Δt_prev); `accumulate` adds κ̃ᵢ to the next step's warm start (the iterations, not the warm start itself).
fn velocity_pass(wg: vec3u, t: u32, density: bool, accumulate: bool) {
    if solve_stopped(t) {
        return;
    }
    let i = flat_workgroup(wg) * WG + t;
    if i >= p.dims_n.w {
        return;
    }
    let k = velocity_update(i, select(p.fluid.w, p.fluid.z, density));
    if accumulate && density {
        warm[i].y += k;
    } else if accumulate {
        warm[i].x += k;
    }
}

@compute @workgroup_size(128)
fn velocity_warm_divergence(@builtin(workgroup_id) wg: vec3u, @builtin(local_invocation_index) t: u32) {
    velocity_pass(wg, t, false, false);
}

@compute @workgroup_size(128)
fn velocity_divergence(@builtin(workgroup_id) wg: vec3u, @builtin(local_invocation_index) t: u32) {
    velocity_pass(wg, t, false, true);
}

@compute @workgroup_size(128)
fn velocity_warm_density(@builtin(workgroup_id) wg: vec3u, @builtin(local_invocation_index) t: u32) {
    velocity_pass(wg, t, true, false);
}

@compute @workgroup_size(128)
fn velocity_density(@builtin(workgroup_id) wg: vec3u, @builtin(local_invocation_index) t: u32) {
    velocity_pass(wg, t, true, true);
}

// Morris et al. 1997 no-slip factor β = min(β_max, 1 + d_B/d_A) (see `boundary/morris.rs`); `NO_SLIP_BETA_MAX` is
// prepended from the CPU code's constant (`pipelines.rs`).
fn morris_beta(xa: vec3f, xb: vec3f, frame: vec4f) -> f32 {
    let n = frame.xyz;
    let db = frame.w;
    if db <= 0.0 || all(n == vec3f(0.0)) {
        return 1.0;
    }
    let da = dot(n, xa - xb) - db;
    if da * (NO_SLIP_BETA_MAX - 1.0) <= db {
        return NO_SLIP_BETA_MAX;
    }
    return 1.0 + db / da;
}

// Step 3: gravity, viscosity (Koschier et al. 2019 Sec. 5.1, or Morris et al. 1997 between fluid particles), XSPH
// and the walls' friction; reduces the CFL
// speed² |vᵢ + Δt_prev aᵢ|² (max, in y).
@compute @workgroup_size(128)
fn non_pressure(@builtin(workgroup_id) wg: vec3u, @builtin(local_invocation_index) t: u32) {
    let wgi = flat_workgroup(wg);
    let i = wgi * WG + t;
    var speed2 = 0.0;
    if i < p.dims_n.w {
        let m = p.fluid.x;
        let h2 = p.kernel.x * p.kernel.x;
        let visc = p.viscous.x;
        let bvisc = p.viscous.y;
        let xsph = p.viscous.z;
        let eps = p.viscous.w;
        let xi = pos[i].xyz;
        let vi = vel[i].xyz;
        let c = cell_of(xi);
        var a = p.gravity.xyz;
        if visc > 0.0 || xsph > 0.0 {
            let listed = u32(dens[i].z);
            for (var k = 0u; k < listed; k++) {
                let j = neighbor(k, i);
                let d = xi - pos[j].xyz;
                let r2 = dot(d, d);
                let len = sqrt(r2);
                let vij = vi - vel[j].xyz;
                let rho_j = dens[j].x;
                let grad = m * kernel_grad(d, len);
                if p.gravity.w > 0.5 {
                    // Morris, Fox & Zhu 1997 eq. 10.
                    a += (dot(d, grad) * visc / (rho_j * (r2 + eps))) * vij;
                } else {
                    a += (dot(vij, d) * visc / (rho_j * (r2 + eps))) * grad;
                }
                a -= (kernel_w(len * p.kernel.y) * xsph / rho_j) * vij;
            }
        }
        if bvisc > 0.0 {
            var f = vec3f(0.0);
            for (var r = 0u; r < 9u; r++) {
                let first = row_first_cell(c, r);
                for (var part = 0u; part < 2u; part++) {
                    let row = boundary_row(first, part);
                    for (var b = row.x; b < row.y; b++) {
                        let xb = bpos[b];
                        let d = xi - xb.xyz;
                        let r2 = dot(d, d);
                        if r2 <= h2 {
                            let beta = morris_beta(xi, xb.xyz, bframe[b]);
                            let vib = vi - bvel[b].xyz;
                            // bvel.w: 1 where the wall friction acts (the static walls, no-slip moving solids).
                            let psi = xb.w * bvel[b].w;
                            f += (psi * beta * dot(vib, d) / (r2 + eps)) * kernel_grad(d, sqrt(r2));
                        }
                    }
                }
            }
            a += (bvisc / dens[i].x) * f;
        }
        acc[i] = vec4f(a, acc[i].w);
        let v = vi + p.fluid.w * a;
        speed2 = dot(v, v);
    }
    reduce_workgroup(t, wgi, vec4f(0.0, speed2, 0.0, 0.0));
}

fn finite3(v: vec3f) -> bool {
    // NaN fails every comparison; ±∞ exceeds the largest finite f32.
    return all(abs(v) <= vec3f(3.4028235e38));
}

// Step 5: x += Δt v, the last-resort guard at the container faces; reduces the after-step scan
// (Σ compression, max speed², guard hits, max compression) and flags the first non-finite particle.
@compute @workgroup_size(128)
fn advect(@builtin(workgroup_id) wg: vec3u, @builtin(local_invocation_index) t: u32) {
    let wgi = flat_workgroup(wg);
    let i = wgi * WG + t;
    var stats = vec4f(0.0);
    if i < p.dims_n.w {
        var v = vel[i].xyz;
        var x = pos[i].xyz + p.fluid.z * v;
        var hit = false;
        for (var k = 0; k < 3; k++) {
            if x[k] < p.box_min[k] {
                x[k] = p.box_min[k];
                v[k] = max(v[k], 0.0);
                hit = true;
            } else if x[k] > p.box_max[k] {
                x[k] = p.box_max[k];
                v[k] = min(v[k], 0.0);
                hit = true;
            }
        }
        pos[i] = vec4f(x, 0.0);
        vel[i] = vec4f(v, 0.0);
        if !finite3(x) {
            atomicMax(&faults[0], 0xffffffffu - i);
        }
        if !finite3(v) {
            atomicMax(&faults[1], 0xffffffffu - i);
        }
        let rho0 = p.fluid.y;
        let e = max((dens[i].x - rho0) / rho0, 0.0);
        stats = vec4f(e, dot(v, v), select(0.0, 1.0, hit), e);
    }
    reduce_workgroup(t, wgi, stats);
}

// For the tests (after `densities`): each particle's fluid (x) and boundary (y) neighbours within h by the cell
// sweep, its listed fluid neighbours (z) and how many of those lie within h (w).
@compute @workgroup_size(128)
fn neighbor_counts(@builtin(workgroup_id) wg: vec3u, @builtin(local_invocation_index) t: u32) {
    let i = flat_workgroup(wg) * WG + t;
    if i >= p.dims_n.w {
        return;
    }
    let h2 = p.kernel.x * p.kernel.x;
    let xi = pos[i].xyz;
    let c = cell_of(xi);
    var fluid = 0u;
    var boundary = 0u;
    for (var r = 0u; r < 9u; r++) {
        let first = row_first_cell(c, r);
        for (var j = cells[first]; j < cells[first + 3u]; j++) {
            let d = xi - pos[j].xyz;
            fluid += select(0u, 1u, dot(d, d) <= h2 && j != i);
        }
        for (var part = 0u; part < 2u; part++) {
            let row = boundary_row(first, part);
            for (var b = row.x; b < row.y; b++) {
                let d = xi - bpos[b].xyz;
                boundary += select(0u, 1u, dot(d, d) <= h2);
            }
        }
    }
    let listed = u32(dens[i].z);
    var within = 0u;
    for (var k = 0u; k < listed; k++) {
        let j = neighbor(k, i);
        let d = xi - pos[j].xyz;
        within += select(0u, 1u, dot(d, d) <= h2 && j != i);
    }
    acc[i] = vec4f(f32(fluid), f32(boundary), f32(listed), f32(within));
}
