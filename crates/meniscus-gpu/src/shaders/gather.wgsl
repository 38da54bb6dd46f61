// Reorders the persistent particle arrays into cell order: dst[k] = src[perm[k]].

@group(0) @binding(1) var<storage, read> perm: array<u32>;
@group(0) @binding(2) var<storage, read> pos_src: array<vec4f>;
@group(0) @binding(3) var<storage, read> vel_src: array<vec4f>;
@group(0) @binding(4) var<storage, read> warm_src: array<vec2f>;
@group(0) @binding(5) var<storage, read_write> pos_dst: array<vec4f>;
@group(0) @binding(6) var<storage, read_write> vel_dst: array<vec4f>;
@group(0) @binding(7) var<storage, read_write> warm_dst: array<vec2f>;

@compute @workgroup_size(128)
fn gather(@builtin(workgroup_id) wg: vec3u, @builtin(local_invocation_index) t: u32) {
    let k = flat_workgroup(wg) * WG + t;
    if k >= p.dims_n.w {
        return;
    }
    let o = perm[k];
    pos_dst[k] = pos_src[o];
    vel_dst[k] = vel_src[o];
    warm_dst[k] = warm_src[o];
}
