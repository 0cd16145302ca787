//! Atomic writes, PVD collections, CSV time series, JSON summary, PNG plots.

use mpsbem::output::vtk_read::parse_xml;
use mpsbem::output::{
    plot_xy, read_csv, write_atomic, write_json, AtomicWriter, PvdCollection, RunSummary, Series,
    TimeSeriesCsv,
};
use std::io::Write;

mod common;
use common::tmp::tmpdir;

fn no_tmp_files(dir: &std::path::Path) {
    for e in std::fs::read_dir(dir).unwrap() {
        let name = e.unwrap().file_name().into_string().unwrap();
        assert!(!name.contains(".tmp"), "leftover {name}");
    }
}

#[test]
fn atomic_write_replaces_and_cleans_up() {
    let dir = tmpdir("atomic");
    let p = dir.join("f.txt");
    write_atomic(&p, b"one").unwrap();
    write_atomic(&p, b"two").unwrap();
    assert_eq!(std::fs::read(&p).unwrap(), b"two");
    no_tmp_files(&dir);

    // Abandoned writer: target keeps its old content, tmp removed.
    {
        let mut w = AtomicWriter::create(&p).unwrap();
        w.write_all(b"partial garbage").unwrap();
    }
    assert_eq!(std::fs::read(&p).unwrap(), b"two");
    no_tmp_files(&dir);

    // Synced variant works the same.
    let mut w = AtomicWriter::create(&p).unwrap().fsync(true);
    w.write_all(b"three").unwrap();
    w.commit().unwrap();
    assert_eq!(std::fs::read(&p).unwrap(), b"three");
}

#[test]
fn atomic_write_errors_mention_path() {
    let dir = tmpdir("atomic_err");
    let missing = dir.join("no_such_dir").join("f.txt");
    let err = write_atomic(&missing, b"x").unwrap_err();
    assert!(format!("{err:#}").contains("no_such_dir"), "{err:#}");

    // Rename fails (target is a non-empty directory): error, target intact, no tmp.
    let target = dir.join("occupied");
    std::fs::create_dir(&target).unwrap();
    std::fs::write(target.join("keep"), b"k").unwrap();
    let err = write_atomic(&target, b"x").unwrap_err();
    assert!(format!("{err:#}").contains("occupied"), "{err:#}");
    assert_eq!(std::fs::read(target.join("keep")).unwrap(), b"k");
    no_tmp_files(&dir);
}

#[test]
fn pvd_lists_frames_in_order_and_stays_valid() {
    let dir = tmpdir("pvd");
    let path = dir.join("particles.pvd");
    let mut pvd = PvdCollection::new(&path);
    let times = [0.0, 1e-3, 0.1, 0.30000000000000004, 2.5];
    for (k, &t) in times.iter().enumerate() {
        let file = if k == 4 {
            "frames/p_4.pvtu".to_string()
        } else {
            format!("frames/p_{k}.vtu")
        };
        pvd.push(t, &file).unwrap();
        // Valid XML after every append, listing exactly the frames so far.
        let root = parse_xml(&std::fs::read_to_string(&path).unwrap()).unwrap();
        assert_eq!(root.attr("type"), Some("Collection"));
        let sets: Vec<_> = root
            .req_child("Collection")
            .unwrap()
            .children_named("DataSet")
            .collect();
        assert_eq!(sets.len(), k + 1);
        for (j, s) in sets.iter().enumerate() {
            assert_eq!(
                s.attr("timestep").unwrap().parse::<f64>().unwrap(),
                times[j]
            );
            assert!(s
                .attr("file")
                .unwrap()
                .starts_with(&format!("frames/p_{j}.")));
        }
    }
    no_tmp_files(&dir);
    assert!(pvd.push(f64::NAN, "x.vtu").is_err());
    // Restart: reload, keeping frames up to t = 0.1, then continue.
    let mut again = PvdCollection::load(&path, 0.1).unwrap();
    assert_eq!(again.entries(), &pvd.entries()[..3]);
    again.push(0.2, "frames/p_r.vtu").unwrap();
    assert_eq!(
        PvdCollection::load(&path, f64::INFINITY)
            .unwrap()
            .entries()
            .len(),
        4
    );
    assert!(PvdCollection::load(dir.join("missing.pvd"), 1.0).is_err());
    // Special characters in names are escaped, and round-trip through XML.
    let mut p2 = PvdCollection::new(dir.join("odd.pvd"));
    p2.push(1.0, "a&b \"c\".vtu").unwrap();
    let root = parse_xml(&std::fs::read_to_string(dir.join("odd.pvd")).unwrap()).unwrap();
    let ds = root
        .req_child("Collection")
        .unwrap()
        .req_child("DataSet")
        .unwrap();
    assert_eq!(ds.attr("file"), Some("a&b \"c\".vtu"));
}

#[test]
fn csv_rewrites_keep_rows_and_round_trip() {
    let dir = tmpdir("csv");
    let path = dir.join("probes.csv");
    let mut csv = TimeSeriesCsv::create(&path, &["p1", "front"])
        .unwrap()
        .flush_every(3);
    let (h, rows) = read_csv(&path).unwrap();
    assert_eq!(h, ["time", "p1", "front"]);
    assert!(rows.is_empty());

    let vals = [
        0.1,
        1.0 / 3.0,
        -2.5e-300,
        6.02214076e23,
        f64::MIN_POSITIVE,
        12345.678901234567,
        1e-5,
        9.999e15,
    ];
    let mut expect = Vec::new();
    for (i, &v) in vals.iter().enumerate() {
        let t = i as f64 * 0.1;
        csv.push(t, &[v, -v]).unwrap();
        expect.push(vec![t, v, -v]);
        let (_, rows) = read_csv(&path).unwrap();
        // Flushed every 3 rows: earlier rows always kept, exactly.
        assert_eq!(rows.len(), (i + 1) / 3 * 3);
        assert_eq!(rows[..], expect[..rows.len()]);
    }
    csv.flush().unwrap();
    let (_, rows) = read_csv(&path).unwrap();
    assert_eq!(rows, expect);
    assert!(csv.push(1.0, &[1.0]).is_err());
    assert!(TimeSeriesCsv::create(dir.join("bad.csv"), &["a,b"]).is_err());
    no_tmp_files(&dir);

    // Drop flushes pending rows (best effort).
    let p2 = dir.join("drop.csv");
    {
        let mut c = TimeSeriesCsv::create(&p2, &["x"]).unwrap().flush_every(0);
        c.push(1.0, &[2.0]).unwrap();
    }
    assert_eq!(read_csv(&p2).unwrap().1, vec![vec![1.0, 2.0]]);
}

#[test]
fn summary_json_is_pretty_and_parses() {
    let dir = tmpdir("summary");
    let path = dir.join("summary.json");
    let mut s = RunSummary::new(200, 4.0, 1000, 3000, 0.5);
    s.warnings.push("dt clamped".into());
    s.insert_extra("bem_seconds", 0.25);
    write_json(&path, &s).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("\n  \"steps\": 200"), "{text}");
    let back: RunSummary = serde_json::from_str(&text).unwrap();
    assert_eq!(back, s);
    assert_eq!(back.particle_steps_per_second, 50_000.0);
    assert_eq!(back.mean_ppe_iterations, 15.0);
    assert_eq!(back.extra["bem_seconds"], 0.25);
    let zero = RunSummary::new(0, 0.0, 0, 0, 0.0);
    assert_eq!(zero.particle_steps_per_second, 0.0);
    assert!(write_json(&dir.join("x").join("s.json"), &s).is_err());
}

#[test]
fn plot_produces_png() {
    let dir = tmpdir("plot");
    let path = dir.join("front.png");
    let sim: Vec<(f64, f64)> = (0..100)
        .map(|i| (i as f64 * 0.03, 1.0 + (i as f64 * 0.03).powf(1.5)))
        .collect();
    let mut gap = sim.clone();
    gap[50].1 = f64::NAN;
    let exp: Vec<(f64, f64)> = (0..10)
        .map(|i| (i as f64 * 0.3, 1.0 + (i as f64 * 0.3).powf(1.4)))
        .collect();
    plot_xy(
        &path,
        "Dam break: surge front",
        "t (g/L)^0.5",
        "Z/L",
        &[
            Series::line("MPS", gap),
            Series::markers("Martin & Moyce", exp),
        ],
    )
    .unwrap();
    let png = std::fs::read(&path).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    // IHDR: width and height, big-endian, at bytes 16..24.
    let w = u32::from_be_bytes(png[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(png[20..24].try_into().unwrap());
    assert_eq!((w, h), (1024, 768));
    assert!(png.len() > 5_000);
    no_tmp_files(&dir);

    // Degenerate input (single point, empty series) still renders.
    plot_xy(
        &dir.join("one.png"),
        "one",
        "x",
        "y",
        &[
            Series::markers("p", vec![(1.0, 1.0)]),
            Series::line("e", vec![]),
        ],
    )
    .unwrap();
    // Missing directory: error naming the path.
    let err = plot_xy(&dir.join("nope").join("a.png"), "t", "x", "y", &[]).unwrap_err();
    assert!(format!("{err:#}").contains("a.png"), "{err:#}");
}

/// Category names that fit side by side keep the standard picture; long
/// ones (a study's variant names) are drawn upright below the axis, and
/// the picture grows to hold them rather than letting them overlap.
#[test]
fn categorical_plot_makes_room_for_long_names() {
    use mpsbem::output::plot::plot_xy_categorical;
    let dir = tmpdir("plot_categories");
    let size = |path: &std::path::Path| {
        let png = std::fs::read(path).unwrap();
        (
            u32::from_be_bytes(png[16..20].try_into().unwrap()),
            u32::from_be_bytes(png[20..24].try_into().unwrap()),
        )
    };
    let pts = vec![(0.0, 1.0), (1.0, 2.0), (2.0, 0.5)];
    let short: Vec<String> = ["a", "b", "c"].iter().map(|s| s.to_string()).collect();
    let long: Vec<String> = (0..3)
        .map(|k| format!("{k:02}_gradient_Corrected_wall_pressure_Hydrostatic_shifting_10"))
        .collect();
    let (p_short, p_long) = (dir.join("short.png"), dir.join("long.png"));
    for (path, labels) in [(&p_short, &short), (&p_long, &long)] {
        plot_xy_categorical(
            path,
            "t",
            "variant",
            "y",
            &[Series::markers("m", pts.clone())],
            labels,
        )
        .unwrap();
    }
    assert_eq!(size(&p_short), (1024, 768));
    let (w, h) = size(&p_long);
    assert_eq!(w, 1024);
    // Cut to 48 characters at about 8 px each, below the axis.
    assert!(h > 768 + 300, "height {h}: no room made for the names");
    no_tmp_files(&dir);
}
