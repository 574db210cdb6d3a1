use std::process::ExitCode;

/// mimalloc rather than glibc's allocator: the server allocates and frees on many threads
/// (the async workers, SQLite's, the blocking pool), where glibc's arenas spent a fifth of
/// its CPU at saturation (docs/server.md).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> ExitCode {
    tandem::cli::run()
}
