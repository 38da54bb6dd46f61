// Particle instances for a renderer on the same device: xyz the position (m), w the colour-mapped value, and
// that value's range over all particles, so a viewer draws the particles without copying them to the host.

@group(0) @binding(1) var<storage, read> pos: array<vec4f>;
@group(0) @binding(2) var<storage, read> vel: array<vec4f>;
@group(0) @binding(3) var<storage, read> dens: array<vec4f>;
@group(0) @binding(4) var<storage, read> acc: array<vec4f>;
@group(0) @binding(5) var<storage, read_write> instances: array<vec4f>;
// Order-preserving keys (see `ordered_key`) of the smallest and the largest finite value.
@group(0) @binding(6) var<storage, read_write> range: array<atomic<u32>, 2>;

var<workgroup> group_min: atomic<u32>;
var<workgroup> group_max: atomic<u32>;

// A u32 whose unsigned order is the order of the finite f32 `v` (sign bit flipped for v >= 0, all bits for v < 0).
fn ordered_key(v: f32) -> u32 {
    let bits = bitcast<u32>(v);
    return select(bits | 0x80000000u, ~bits, (bits & 0x80000000u) != 0u);
}

fn is_finite(v: f32) -> bool {
    return (bitcast<u32>(v) & 0x7f800000u) != 0x7f800000u;
}

// Writes instance `i` with `value` and folds the value into the workgroup's, then the global, range.
fn write_instance(wg: vec3u, t: u32, value_of: u32) {
    if t == 0u {
        atomicStore(&group_min, 0xffffffffu);
        atomicStore(&group_max, 0u);
    }
    workgroupBarrier();
    let i = flat_workgroup(wg) * WG + t;
    if i < p.dims_n.w {
        var value = length(vel[i].xyz);
        if value_of == 1u {
            value = dens[i].x;
        } else if value_of == 2u {
            value = acc[i].w;
        }
        instances[i] = vec4f(pos[i].xyz, value);
        if is_finite(value) {
            let key = ordered_key(value);
            atomicMin(&group_min, key);
            atomicMax(&group_max, key);
        }
    }
    workgroupBarrier();
    if t == 0u {
        atomicMin(&range[0], atomicLoad(&group_min));
        atomicMax(&range[1], atomicLoad(&group_max));
    }
}

@compute @workgroup_size(128)
fn display_speed(@builtin(workgroup_id) wg: vec3u, @builtin(local_invocation_index) t: u32) {
    write_instance(wg, t, 0u);
}

@compute @workgroup_size(128)
fn display_density(@builtin(workgroup_id) wg: vec3u, @builtin(local_invocation_index) t: u32) {
    write_instance(wg, t, 1u);
}

@compute @workgroup_size(128)
fn display_pressure(@builtin(workgroup_id) wg: vec3u, @builtin(local_invocation_index) t: u32) {
    write_instance(wg, t, 2u);
}
