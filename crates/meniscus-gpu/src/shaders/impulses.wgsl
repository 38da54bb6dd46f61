// The impulse the fluid gives each moving boundary particle b in this step's solves (Akinci et al. 2012, §5):
// Jᵦ = Σᵢ m (Σ Δt κ̃ᵢ) ψᵦ ∇W(xᵢ − xᵦ), the reaction to the pressure impulses particle i took through b. The host
// adds the few Jᵦ per body into its impulse and angular impulse; no fluid particle comes back to the host.

@group(0) @binding(1) var<storage, read> pos: array<vec4f>;
@group(0) @binding(2) var<storage, read> cells: array<u32>;
@group(0) @binding(3) var<storage, read> bpos: array<vec4f>;
@group(0) @binding(4) var<storage, read> bterms: array<vec2f>;
@group(0) @binding(5) var<storage, read_write> impulses: array<vec4f>;

// Slot k of the moving boundary: bpos[counts.x + k], for k < the moving particles binned this step (`moving.x`).
@group(0) @binding(6) var<uniform> moving: vec4u;

@compute @workgroup_size(128)
fn boundary_impulses(@builtin(global_invocation_id) gid: vec3u) {
    let k = gid.x;
    if k >= moving.x {
        return;
    }
    let xb = bpos[p.counts.x + k];
    let h2 = p.kernel.x * p.kernel.x;
    let c = cell_of(xb.xyz);
    var j = vec3f(0.0);
    for (var r = 0u; r < 9u; r++) {
        let first = row_first_cell(c, r);
        for (var i = cells[first]; i < cells[first + 3u]; i++) {
            let d = pos[i].xyz - xb.xyz;
            let r2 = dot(d, d);
            if r2 <= h2 {
                j += (p.fluid.x * bterms[i].y * xb.w) * kernel_grad(d, sqrt(r2));
            }
        }
    }
    impulses[k] = vec4f(j, 0.0);
}
