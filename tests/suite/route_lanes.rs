//! The route objectives on the command line: a ranking's table names the route it was ranked on.
//! (The lock-step kernel against the fused kernel and the reference is a unit test of
//! `objective::route`, where the kernels are.)

use crate::common;

use common::{run_ok, scratch};

#[test]
fn the_rank_table_names_the_route() {
    let dir = scratch("route-lanes-header");
    let file = dir.join("trip.toml");
    std::fs::write(
        &file,
        "[route]\nname = \"to the shop\"\ntrips_per_day = 4\nseed = 5\n\
         [[segment]]\nprofile = \"iso8608:C:3m\"\nspeed = \"1m/s\"\n",
    )
    .unwrap();
    let path = file.to_str().unwrap();
    let out = run_ok(&[
        "rank",
        "--route",
        path,
        "--objective",
        "seat-vdv",
        "--objective",
        "head-mtvv",
    ]);
    let line = out
        .lines()
        .find(|l| l.starts_with("# the route objectives over the route"))
        .unwrap_or_else(|| panic!("no route line in\n{out}"));
    assert!(line.contains(path), "{line}");
    assert!(line.contains("(\"to the shop\")"), "{line}");
    assert!(line.contains("seed 5, 4 trips a day"), "{line}");
}
