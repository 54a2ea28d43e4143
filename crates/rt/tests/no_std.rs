//! The library is `#![no_std]` unconditionally (the tests link `std`
//! themselves), so any use of `std` in it fails to compile; its only
//! dependency is `libm`, itself `no_std`.

#[test]
fn the_crate_root_is_no_std_and_depends_only_on_libm() {
    let lib = include_str!("../src/lib.rs");
    assert!(lib.lines().any(|l| l.trim() == "#![no_std]"));
    assert!(!lib.contains("cfg_attr(not(test), no_std)"));
    let manifest = include_str!("../Cargo.toml");
    let deps: Vec<&str> = manifest
        .split("[dependencies]")
        .nth(1)
        .unwrap()
        .split("\n[")
        .next()
        .unwrap()
        .lines()
        .filter(|l| !l.trim().is_empty())
        .collect();
    // Optional dependencies (`serde` for the names a design file carries)
    // are off unless a feature asks for them, and no default feature does.
    let (optional, required): (Vec<&str>, Vec<&str>) =
        deps.iter().partition(|l| l.contains("optional = true"));
    assert_eq!(required, ["libm.workspace = true"]);
    assert!(
        optional.iter().all(|l| l.starts_with("serde ")),
        "{optional:?}"
    );
    assert!(!manifest.contains("default ="), "a default feature");
    for file in [
        "blend",
        "controller",
        "detector",
        "error",
        "observer",
        "real",
        "weights",
    ] {
        let src = std::fs::read_to_string(format!("{}/src/{file}.rs", env!("CARGO_MANIFEST_DIR")))
            .unwrap();
        assert!(!src.contains("extern crate std"), "{file} links std");
        assert!(
            !src.contains("alloc::") && !src.contains("Vec<"),
            "{file} allocates"
        );
    }
}
