//! What the diagnostic examples share: their command line.

use levee::scene::Scene;

/// The scene of `[SCENE.toml] [--set section.key=value]...` (the built-in scene without a
/// file); a bad argument or scene ends the program with its message.
pub fn scene_from_args() -> Scene {
    let mut sets = Vec::new();
    let mut path = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        if a == "--set" {
            match args.next() {
                Some(kv) => sets.push(kv),
                None => exit("--set needs section.key=value"),
            }
        } else {
            path = Some(a);
        }
    }
    Scene::load(path.as_deref().map(std::path::Path::new), &sets)
        .unwrap_or_else(|e| exit(&e.to_string()))
}

fn exit(msg: &str) -> ! {
    eprintln!("{msg}");
    std::process::exit(2)
}
