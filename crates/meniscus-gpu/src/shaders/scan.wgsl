// Exclusive prefix sum of u32 counts in blocks of 512 (Blelloch's work-efficient scan in workgroup memory),
// one level of a hierarchy: each block's total goes to the next level, which is scanned the same way and
// added back by `add_block_sums`.

struct Level {
    // First element of this level in `data`, its length, where its block totals go (next level's first element),
    // 1 when there is a next level.
    offset: u32,
    len: u32,
    sums: u32,
    has_sums: u32,
}

@group(0) @binding(0) var<uniform> level: Level;
@group(0) @binding(1) var<storage, read_write> data: array<u32>;

var<workgroup> tile: array<u32, 512>;

@compute @workgroup_size(256)
fn scan_blocks(@builtin(workgroup_id) wg: vec3u, @builtin(local_invocation_index) t: u32) {
    let base = wg.x * 512u;
    let a = base + 2u * t;
    let b = a + 1u;
    tile[2u * t] = select(0u, data[level.offset + a], a < level.len);
    tile[2u * t + 1u] = select(0u, data[level.offset + b], b < level.len);
    var stride = 1u;
    for (var d = 256u; d > 0u; d >>= 1u) {
        workgroupBarrier();
        if t < d {
            let ai = stride * (2u * t + 1u) - 1u;
            let bi = stride * (2u * t + 2u) - 1u;
            tile[bi] += tile[ai];
        }
        stride <<= 1u;
    }
    workgroupBarrier();
    if t == 0u {
        if level.has_sums == 1u {
            data[level.sums + wg.x] = tile[511];
        }
        tile[511] = 0u;
    }
    for (var d = 1u; d < 512u; d <<= 1u) {
        stride >>= 1u;
        workgroupBarrier();
        if t < d {
            let ai = stride * (2u * t + 1u) - 1u;
            let bi = stride * (2u * t + 2u) - 1u;
            let left = tile[ai];
            tile[ai] = tile[bi];
            tile[bi] += left;
        }
    }
    workgroupBarrier();
    if a < level.len {
        data[level.offset + a] = tile[2u * t];
    }
    if b < level.len {
        data[level.offset + b] = tile[2u * t + 1u];
    }
}

@compute @workgroup_size(256)
fn add_block_sums(@builtin(workgroup_id) wg: vec3u, @builtin(local_invocation_index) t: u32) {
    let add = data[level.sums + wg.x];
    let a = wg.x * 512u + 2u * t;
    if a < level.len {
        data[level.offset + a] += add;
    }
    if a + 1u < level.len {
        data[level.offset + a + 1u] += add;
    }
}
