// Counting sort of the fluid particles into grid cells: count (atomic), [scan.wgsl], scatter, then each cell's
// particles in their previous order (so the sort, and every sum after it, is deterministic).

@group(0) @binding(1) var<storage, read> pos: array<vec4f>;
@group(0) @binding(2) var<storage, read_write> cells: array<atomic<u32>>;
@group(0) @binding(3) var<storage, read_write> key_rank: array<vec2u>;
@group(0) @binding(4) var<storage, read_write> perm: array<u32>;

@compute @workgroup_size(128)
fn count(@builtin(workgroup_id) wg: vec3u, @builtin(local_invocation_index) t: u32) {
    let i = flat_workgroup(wg) * WG + t;
    if i >= p.dims_n.w {
        return;
    }
    let c = cell_index(cell_of(pos[i].xyz));
    key_rank[i] = vec2u(c, atomicAdd(&cells[c], 1u));
}

@compute @workgroup_size(128)
fn scatter(@builtin(workgroup_id) wg: vec3u, @builtin(local_invocation_index) t: u32) {
    let i = flat_workgroup(wg) * WG + t;
    if i >= p.dims_n.w {
        return;
    }
    let kr = key_rank[i];
    perm[atomicLoad(&cells[kr.x]) + kr.y] = i;
}

// One invocation per cell: insertion sort of its slots by previous index (cells hold a few dozen particles).
@compute @workgroup_size(128)
fn order_cells(@builtin(workgroup_id) wg: vec3u, @builtin(local_invocation_index) t: u32) {
    let c = flat_workgroup(wg) * WG + t;
    let n_cells = p.dims_n.x * p.dims_n.y * p.dims_n.z;
    if c >= n_cells {
        return;
    }
    let start = atomicLoad(&cells[c]);
    let end = atomicLoad(&cells[c + 1u]);
    for (var a = start + 1u; a < end; a++) {
        let v = perm[a];
        var b = a;
        while b > start && perm[b - 1u] > v {
            perm[b] = perm[b - 1u];
            b--;
        }
        perm[b] = v;
    }
}
