//! The block catalogue (`jcservo_hdl::blocks`) against the tree: every
//! file it names exists, every rust-hdl block in `hdl/src/` is in it, its
//! modules are exactly the emitted core's, its parts are what each module
//! instantiates, and `docs/blocks.md` shows it.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use jcservo_hdl::blocks::{self, Info, Visit, ALL};
use jcservo_hdl::emit::{Emitted, Header, Lang};
use jcservo_hdl::harness::Clocked;
use jcservo_model::config::CoreConfig;
use rust_hdl::prelude::Block;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn core_verilog() -> Emitted {
    let cfg = CoreConfig::default();
    let v = jcservo_hdl::flow::core_io::emit_core_langs(&cfg, &[Lang::Verilog], &Header::default());
    v.unwrap().remove(0)
}

#[test]
fn every_named_file_exists() {
    let mut missing = vec![];
    for b in ALL {
        let files = [b.model, b.description]
            .into_iter()
            .chain(b.tests.iter().copied());
        for f in files {
            if !root().join(f).is_file() {
                missing.push(format!("{}: {f}", b.name));
            }
        }
    }
    assert!(missing.is_empty(), "missing files: {missing:?}");
}

#[test]
fn every_rust_hdl_block_is_catalogued() {
    let described: BTreeSet<&str> = ALL.iter().map(|b| b.description).collect();
    let mut uncatalogued = vec![];
    for e in std::fs::read_dir(root().join("hdl/src")).unwrap() {
        let p = e.unwrap().path();
        let text = std::fs::read_to_string(&p).unwrap_or_default();
        let name = format!("hdl/src/{}", p.file_name().unwrap().to_string_lossy());
        if text.contains("#[derive(LogicBlock") && !described.contains(name.as_str()) {
            uncatalogued.push(name);
        }
    }
    assert!(
        uncatalogued.is_empty(),
        "not in blocks::ALL: {uncatalogued:?}"
    );
}

#[test]
fn the_modules_are_the_emitted_cores_and_the_parts_are_instantiated() {
    let v = core_verilog();
    let emitted: BTreeSet<&str> = v.files.iter().map(|f| f.module.as_str()).collect();
    let modules: Vec<String> = ALL.iter().map(|b| b.core_module()).collect();
    let catalogued: BTreeSet<&str> = modules.iter().map(String::as_str).collect();
    assert_eq!(emitted, catalogued, "emitted core modules vs blocks::ALL");
    for (k, b) in ALL.iter().enumerate() {
        let text = &v
            .files
            .iter()
            .find(|f| f.module == modules[k])
            .unwrap()
            .contents;
        for part in b.parts {
            let p = ALL.iter().position(|x| x.name == *part);
            let p = p.unwrap_or_else(|| panic!("{}: part {part} is not catalogued", b.name));
            assert!(
                p < k,
                "{}: part {part} is listed after it (leaves first)",
                b.name
            );
            let instantiates = text
                .lines()
                .any(|l| l.trim_start().starts_with(&format!("{} ", modules[p])));
            assert!(
                instantiates,
                "{} does not instantiate {}",
                modules[k], modules[p]
            );
        }
    }
}

#[test]
fn for_each_builds_every_block_in_catalogue_order() {
    struct Names(Vec<&'static str>);
    impl Visit for Names {
        fn block<B: Block + Clocked + 'static>(&mut self, info: &'static Info, _: B) {
            self.0.push(info.name);
        }
    }
    let mut n = Names(vec![]);
    blocks::for_each(&mut n);
    let all: Vec<&str> = ALL.iter().map(|b| b.name).collect();
    assert_eq!(n.0, all);
    // modules are named after the block, not after where it sits
    let divider = blocks::get("divider").unwrap();
    assert_eq!(divider.path, "sampler.est.div");
    assert_eq!(divider.core_module(), "jcservo_core_divider");
    assert_eq!(blocks::get("core").unwrap().core_module(), "jcservo_core");
    assert!(blocks::get("nonesuch").is_none());
}

/// Each entry's `ty` is the type `for_each` builds, its `source` the text of
/// its `description` file, and that struct's fields have docs (what the
/// emitter prints as the HDL's comments).
#[test]
fn each_entry_names_its_struct_and_carries_its_source() {
    struct Types(Vec<(&'static str, String)>);
    impl Visit for Types {
        fn block<B: Block + Clocked + 'static>(&mut self, info: &'static Info, _: B) {
            self.0
                .push((info.ty, std::any::type_name::<B>().to_string()));
        }
    }
    let mut t = Types(vec![]);
    blocks::for_each(&mut t);
    for (ty, full) in &t.0 {
        assert!(
            full.ends_with(&format!("::{ty}")),
            "catalogue `{ty}`, built `{full}`"
        );
    }
    for b in ALL {
        let text = std::fs::read_to_string(root().join(b.description)).unwrap();
        assert!(
            text == b.source,
            "{}: `source` is not {}",
            b.name,
            b.description
        );
        let docs = jcservo_hdl::emit::docs::field_docs(b.source, b.ty).unwrap();
        assert!(docs.contains_key("rst"), "{}: {docs:?}", b.name);
    }
}

#[test]
fn docs_blocks_md_shows_the_catalogue() {
    let doc = std::fs::read_to_string(root().join("docs/blocks.md")).unwrap();
    let table = blocks::markdown_table();
    assert!(
        doc.contains(&table),
        "docs/blocks.md lacks the current table; put this in it:\n{table}"
    );
}

/// Every block names a test of its rust-hdl description against its model
/// (a `hdl/tests/*_equiv.rs` proptest, or for the core the `tests/` crate's
/// `core_equiv.rs`), so a block added to the catalogue cannot skip it.
#[test]
fn every_block_names_a_model_equivalence_test() {
    let lacking: Vec<&str> = ALL
        .iter()
        .filter(|b| !b.tests.iter().any(|t| t.ends_with("_equiv.rs")))
        .map(|b| b.name)
        .collect();
    assert!(lacking.is_empty(), "no *_equiv.rs test: {lacking:?}");
}
