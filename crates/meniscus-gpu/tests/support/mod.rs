//! What the GPU tests share.

/// True (and said on stderr) when `MENISCUS_SKIP_GPU_TESTS=1` asks to skip the GPU tests; without it a missing
/// adapter fails them.
pub fn skip_without_gpu() -> bool {
    let skip = std::env::var("MENISCUS_SKIP_GPU_TESTS").is_ok_and(|v| v == "1");
    if skip {
        eprintln!("MENISCUS_SKIP_GPU_TESTS=1: skipping this test (it needs a GPU adapter)");
    }
    skip
}
