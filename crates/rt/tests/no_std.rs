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
    assert_eq!(deps, ["libm.workspace = true"]);
    for file in [
        "blend",
        "controller",
        "detector",
        "error",
        "feedthrough",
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
