fn main() {
    for (path, text) in [
        (
            boxfish_model_spec::BOXFISH_SPEC_PATH,
            boxfish_model_spec::BOXFISH_SPEC,
        ),
        (
            boxfish_model_spec::CART_ARM_SPEC_PATH,
            boxfish_model_spec::CART_ARM_SPEC,
        ),
    ] {
        match boxfish_codegen::generate(path, text) {
            Ok(g) => {
                println!("{path}: {:?} {:?}", g.elapsed, g.stats);
                let stem = std::path::Path::new(path)
                    .file_stem()
                    .unwrap()
                    .to_str()
                    .unwrap()
                    .to_string();
                std::fs::write(format!("/tmp/{stem}.rs"), &g.rust).unwrap();
                std::fs::write(format!("/tmp/{stem}.md"), &g.math).unwrap();
                std::fs::write(format!("/tmp/{stem}.txt"), &g.derivatives).unwrap();
            }
            Err(e) => println!("{e}"),
        }
    }
}
