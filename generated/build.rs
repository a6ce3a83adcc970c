fn main() {
    let out = std::path::PathBuf::from(std::env::var_os("OUT_DIR").unwrap()).join("robots.rs");
    std::fs::write(
        out,
        "pub static ROBOTS: &[crate::RobotInfo] = &[];\npub fn visit_robot<V: crate::RobotVisitor>(_name: &str, _visitor: V) -> Option<V::Output> { None }\n",
    )
    .unwrap();
}
