//! The output folder and the journal never lose or corrupt a user's data (issue: output
//! folders and the journal): `--force` removes only what lbsweep wrote; tables of another
//! sweep, or without a journal, are refused; every kind of journal damage is detected and
//! recomputed, giving tables identical to an undisturbed run; one writer per folder; bad
//! output paths are input errors. Issue 32: a map's tables are protected like the others,
//! a refusal leaves nothing behind, and what cannot be read or checked (an unfinished
//! folder's tables, an undecodable record, a seed folder's tables) is named.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

mod common;
use common::{
    Guard, ORBITS_THREE_UNITS, deterministic, f64s, journal_records, lbsweep, ok, read, run_sweep, same_tables, stderr, strs,
    tmp, u64s,
};

const SMALL: &str = "[run]\ntransient = 300.0\nrecord = 200.0\n[bifurcation]\nmach = { from = 0.315, to = 0.325, points = 8 }\nseeds = [{ alpha0 = 0.05 }]\nchunk = 1\n[output]\ntables = [\"runs\", \"maxima\", \"poincare\", \"events\"]\n";

fn write_sweep(dir: &Path, name: &str, toml: &str) -> PathBuf {
    let f = dir.join(format!("{name}.toml"));
    std::fs::write(&f, toml).unwrap();
    f
}

fn run(file: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["run", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "--threads", "2"];
    args.extend_from_slice(extra);
    lbsweep(&args)
}

#[test]
fn force_removes_only_what_lbsweep_wrote() {
    let d = tmp("force-user-files");
    let out = d.join("out");
    ok(&run(&write_sweep(&d, "a", SMALL), &out, &[]));
    // The user's files beside the results: a copy of an lbsweep table under their own
    // name, and figures of their own.
    std::fs::copy(out.join("runs.parquet"), out.join("my_analysis.parquet")).unwrap();
    std::fs::write(out.join("thesis_fig.png"), b"\x89PNG user figure").unwrap();
    std::fs::write(out.join("thesis_fig.svg"), b"<svg/>").unwrap();
    let other = SMALL.replace("points = 8", "points = 3");
    let b = write_sweep(&d, "b", &other);
    let o = run(&b, &out, &[]);
    assert_eq!(o.status.code(), Some(2), "another sweep is refused: {}", stderr(&o));
    let o = run(&b, &out, &["--force"]);
    ok(&o);
    for f in ["my_analysis.parquet", "thesis_fig.png", "thesis_fig.svg"] {
        assert!(out.join(f).exists(), "--force removed the user's {f}");
        assert!(stderr(&o).contains(f), "the warning names {f}: {}", stderr(&o));
    }
    assert_eq!(read(&out.join("runs.parquet")).num_rows(), 3, "the new sweep's table");
    // The user's copy of the old table is not taken for a stale result: a resume is fine.
    ok(&run(&b, &out, &[]));
}

#[test]
fn tables_without_a_journal_or_of_another_plan_are_refused() {
    let d = tmp("stale-tables");
    // A simulate folder: events.parquet and trajectory.parquet, no journal.
    let out = d.join("out");
    ok(&lbsweep(&[
        "simulate",
        "--mach",
        "0.325",
        "--alpha0",
        "0.3",
        "--xi0",
        "0.1",
        "--span",
        "100",
        "--out",
        out.to_str().unwrap(),
    ]));
    let f = write_sweep(&d, "a", SMALL);
    let o = run(&f, &out, &["--no-plots"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("without a journal") && stderr(&o).contains("events.parquet"), "{}", stderr(&o));
    assert_eq!(stderr(&o).lines().count(), 1, "one line: {}", stderr(&o));
    ok(&run(&f, &out, &["--force", "--no-plots"]));
    assert!(!out.join("trajectory.parquet").exists(), "a stale lbsweep table does not survive --force");
    // Its plan's tables: a sweep that drops the events table removes the old events.parquet.
    let fewer = SMALL.replace(", \"events\"]", "]");
    let g = write_sweep(&d, "a", &fewer);
    ok(&run(&g, &out, &["--force", "--no-plots"]));
    assert!(!out.join("events.parquet").exists(), "a table this sweep does not write must not survive");
    // A journal of this plan beside tables of another plan: refused.
    let other = d.join("other");
    ok(&run(&write_sweep(&d, "c", SMALL), &other, &["--no-plots"]));
    std::fs::copy(other.join("maxima.parquet"), out.join("maxima.parquet")).unwrap();
    let o = run(&g, &out, &["--no-plots"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("tables of another plan: maxima.parquet"), "{}", stderr(&o));
}

/// Each kind of damage to the journal of a finished sweep; the resumed sweep must report
/// it, recompute what it lost, and give tables identical to the undisturbed run.
#[test]
fn every_kind_of_journal_damage_is_detected_and_recomputed() {
    let d = tmp("journal-damage");
    let f = write_sweep(&d, "s", SMALL);
    let clean = d.join("clean");
    ok(&run(&f, &clean, &["--no-plots"]));
    let recs = journal_records(&clean);
    assert_eq!(recs.len(), 8);
    type Damage = fn(&mut Vec<u8>, &[common::JournalRecord]);
    let cases: [(&str, Damage, &str); 7] = [
        ("body-flip", |b, r| b[r[3].offset + r[3].len - 7] ^= 0x01, "checksum mismatch"),
        ("header-length", |b, r| b[r[2].offset + 24] ^= 0x04, "damaged record"),
        ("magic", |b, r| b[r[5].offset] = b'X', "damaged record"),
        ("torn-tail", |b, r| b.truncate(r[7].offset + 40), "not a whole record"),
        ("garbage-tail", |b, _| b.extend_from_slice(b"LBSR\x01\x00garbage after the last record"), "not a whole record"),
        ("zeroed-middle", |b, r| b[r[1].offset..r[1].offset + r[1].len].fill(0), "damaged record"),
        ("empty-segment", |b, _| b.clear(), ""),
    ];
    for (name, damage, says) in cases {
        let out = d.join(name);
        let _ = std::fs::remove_dir_all(&out);
        copy_dir(&clean, &out);
        let seg = out.join("journal").join(recs[0].segment.file_name().unwrap());
        let mut bytes = std::fs::read(&seg).unwrap();
        damage(&mut bytes, &recs);
        std::fs::write(&seg, &bytes).unwrap();
        let o = run(&f, &out, &["--no-plots"]);
        ok(&o);
        assert!(stderr(&o).contains(says), "{name}: expected {says:?} in: {}", stderr(&o));
        same_tables(&clean, &out);
        // Reported once: the damaged segment was compacted.
        let again = run(&f, &out, &["--no-plots"]);
        ok(&again);
        assert!(!stderr(&again).contains("warning"), "{name}: damage reported again: {}", stderr(&again));
        assert!(String::from_utf8_lossy(&again.stdout).contains("(8 tasks from the journal)"), "{name}");
    }
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let p = e.path();
        if p.is_dir() {
            copy_dir(&p, &to.join(e.file_name()));
        } else {
            std::fs::copy(&p, to.join(e.file_name())).unwrap();
        }
    }
}

#[test]
fn a_second_writer_is_refused_naming_the_holder() {
    let d = tmp("lock");
    let long = "[run]\ntransient = 20000.0\nrecord = 2000.0\n[bifurcation]\nmach = { from = 0.315, to = 0.325, points = 40 }\nchunk = 1\n";
    let f = write_sweep(&d, "long", long);
    let out = d.join("out");
    let mut first = Guard::spawn(
        Command::new(env!("CARGO_BIN_EXE_lbsweep"))
            .args(["run", f.to_str().unwrap(), "--out", out.to_str().unwrap(), "--threads", "1", "--no-plots"])
            .stdout(Stdio::null())
            .stderr(Stdio::null()),
    );
    // Wait until the first run holds the lock (its PID is in the lock file).
    let lock = out.join(".lbsweep.lock");
    let pid = first.pid().to_string();
    let t0 = std::time::Instant::now();
    while std::fs::read_to_string(&lock).map(|s| s.trim() != pid).unwrap_or(true) {
        assert!(t0.elapsed().as_secs() < 30, "the first run never took the lock");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let o = run(&f, &out, &["--no-plots"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains(&format!("in use by another lbsweep (pid {pid})")), "{}", stderr(&o));
    let o = lbsweep(&["plot", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "plot waits its turn too: {}", stderr(&o));
    first.signal("-9");
    first.wait_secs(10);
    // The OS released the killed holder's lock: the same command resumes.
    let o = run(&f, &out, &["--no-plots", "--stop-after", "1"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
}

#[test]
fn output_paths_that_cannot_be_folders_are_input_errors() {
    let d = tmp("bad-out");
    let f = write_sweep(&d, "s", SMALL);
    let file = d.join("a-file");
    std::fs::write(&file, "x").unwrap();
    let o = run(&f, &file, &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("is a file; the output must be a folder"), "{}", stderr(&o));
    // A folder nobody can write into (even root: /proc takes no new files).
    let o = run(&f, Path::new("/proc"), &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).starts_with("error: cannot write to the output folder /proc"), "{}", stderr(&o));
    assert_eq!(stderr(&o).lines().count(), 1);
}

#[test]
fn a_journal_of_another_build_is_refused_and_kept() {
    let d = tmp("other-build");
    let f = write_sweep(&d, "s", SMALL);
    let out = d.join("out");
    ok(&run(&f, &out, &["--no-plots"]));
    // The stamp says which build computed the journal: pretend another one did.
    let stamp = out.join("journal").join("plan");
    let text = std::fs::read_to_string(&stamp).unwrap();
    let parts: Vec<&str> = text.split_whitespace().collect();
    let (plan, model) = (parts[0], parts[1]);
    assert_eq!(model.len(), 16);
    assert_eq!(parts.get(2), Some(&"8"), "the stamp counts the plan's tasks");
    std::fs::write(&stamp, format!("{plan} 0123456789abcdef 8\n")).unwrap();
    let before = journal_records(&out).len();
    let o = run(&f, &out, &["--no-plots"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("another build of lbsweep") && stderr(&o).contains("--force"), "{}", stderr(&o));
    assert_eq!(journal_records(&out).len(), before, "the other build's journal is kept");
    ok(&run(&f, &out, &["--no-plots", "--force"]));
}

/// A user's file where lbsweep would write is never replaced, with or without --force,
/// and --force removes from the journal folder only what lbsweep wrote there.
#[test]
fn a_users_file_is_never_replaced_or_removed() {
    let d = tmp("user-file-in-the-way");
    let f = write_sweep(&d, "a", SMALL);
    // A new folder holding the user's own maxima.parquet: refused before anything runs.
    let out = d.join("new");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("maxima.parquet"), b"the user's own table").unwrap();
    let o = run(&f, &out, &["--no-plots"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("maxima.parquet") && stderr(&o).contains("did not write"), "{}", stderr(&o));
    assert_eq!(std::fs::read(out.join("maxima.parquet")).unwrap(), b"the user's own table");
    assert!(!out.join("runs.parquet").exists(), "nothing was computed");

    // After a sweep, the user adds a table and a note; another sweep with --force.
    // (The first sweep writes no maxima table, so the name is not in its manifest.)
    let runs_only = write_sweep(&d, "r", &SMALL.replace("[\"runs\", \"maxima\", \"poincare\", \"events\"]", "[\"runs\"]"));
    let out = d.join("after");
    ok(&run(&runs_only, &out, &["--no-plots"]));
    assert!(!out.join("maxima.parquet").exists());
    std::fs::write(out.join("maxima.parquet"), b"mine").unwrap();
    std::fs::write(out.join("journal").join("my_note.txt"), b"notes").unwrap();
    let other = write_sweep(&d, "b", &SMALL.replace("points = 8", "points = 3"));
    let o = run(&other, &out, &["--force", "--no-plots"]);
    assert_eq!(o.status.code(), Some(2), "the user's maxima.parquet is in the way: {}", stderr(&o));
    assert_eq!(std::fs::read(out.join("maxima.parquet")).unwrap(), b"mine");
    assert!(out.join("runs.parquet").exists(), "nothing was removed by the refused --force");
    std::fs::rename(out.join("maxima.parquet"), d.join("mine.parquet")).unwrap();
    let o = run(&other, &out, &["--force", "--no-plots"]);
    ok(&o);
    assert_eq!(std::fs::read(out.join("journal").join("my_note.txt")).unwrap(), b"notes", "--force kept the note");
    assert!(stderr(&o).contains("journal/my_note.txt"), "the warning names it: {}", stderr(&o));
    assert_eq!(read(&out.join("runs.parquet")).num_rows(), 3);
}

/// Another sweep's segment copied into the journal, and a duplicated segment of its own:
/// reported once (one line each), the foreign bytes kept in a named file, the repeats
/// dropped; `inspect` counts each of the plan's tasks once.
#[test]
fn foreign_and_repeated_journal_records_are_reported_once() {
    let d = tmp("journal-foreign");
    let f = write_sweep(&d, "a", SMALL);
    let out = d.join("out");
    ok(&run(&f, &out, &["--no-plots"]));
    let other = d.join("other");
    ok(&run(&write_sweep(&d, "b", &SMALL.replace("points = 8", "points = 3")), &other, &["--no-plots"]));
    let seg = |o: &Path| journal_records(o)[0].segment.clone();
    std::fs::copy(seg(&other), out.join("journal").join("seg-000050.lbj")).unwrap();
    std::fs::copy(seg(&out), out.join("journal").join("seg-000051.lbj")).unwrap();
    let inspect = |o: &Path| String::from_utf8_lossy(&lbsweep(&["inspect", o.to_str().unwrap()]).stdout).into_owned();
    let before = inspect(&out);
    assert!(before.contains("journal: 8 of 8 tasks finished") && before.contains("3 records of another sweep"), "{before}");
    let o = run(&f, &out, &["--no-plots"]);
    ok(&o);
    let warnings: Vec<&str> = std::str::from_utf8(&o.stderr).unwrap().lines().filter(|l| l.starts_with("warning:")).collect();
    assert_eq!(warnings.len(), 2, "one line per segment: {warnings:?}");
    assert!(warnings.iter().any(|w| w.contains("3 records are not this sweep's")), "{warnings:?}");
    assert!(warnings.iter().any(|w| w.contains("8 records repeat")), "{warnings:?}");
    let kept = out.join("journal").join("foreign-seg-000050.lbj");
    assert_eq!(std::fs::read(&kept).unwrap(), std::fs::read(seg(&other)).unwrap(), "the foreign bytes are kept");
    let o = run(&f, &out, &["--no-plots"]);
    ok(&o);
    assert!(!stderr(&o).contains("warning"), "reported once: {}", stderr(&o));
    let after = inspect(&out);
    assert!(after.contains("journal: 8 of 8 tasks finished") && !after.contains("another sweep"), "{after}");
    assert_eq!(read(&out.join("runs.parquet")).num_rows(), 8);
}

/// A journal whose plan stamp was deleted is still recognised by its records: the same
/// sweep resumes it, another sweep is told whose records they are.
#[test]
fn a_journal_without_its_stamp_resumes() {
    let d = tmp("journal-no-stamp");
    let f = write_sweep(&d, "a", SMALL);
    let out = d.join("out");
    ok(&run(&f, &out, &["--no-plots"]));
    std::fs::remove_file(out.join("journal").join("plan")).unwrap();
    let o = run(&f, &out, &["--no-plots"]);
    ok(&o);
    assert!(String::from_utf8_lossy(&o.stdout).contains("(8 tasks from the journal)"), "{}", String::from_utf8_lossy(&o.stdout));
    std::fs::remove_file(out.join("journal").join("plan")).unwrap();
    let o = run(&write_sweep(&d, "b", &SMALL.replace("points = 8", "points = 3")), &out, &["--no-plots"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("lost its plan stamp"), "{}", stderr(&o));
}

/// A map of 2 × 2 points over (M, ζ_ξ): it writes `map.parquet` and `hopf_curve.parquet`.
const MAP: &str = "[run]\ntransient = 300.0\nrecord = 200.0\n[map]\nx = { parameter = \"mach\", from = 0.318, to = 0.326, points = 2 }\ny = { parameter = \"zeta_xi\", from = 0.0, to = 0.02, points = 2 }\nseed = { alpha0 = 0.1 }\n[output]\ntables = [\"runs\"]\n";

/// The names in `dir`, sorted.
fn names_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

/// Regression, issue 32 §A: a map's tables are lbsweep's tables like every other: another
/// sweep's without a journal are refused (and removed by `--force`, never mixed with the
/// new ones), and a user's file under their names is refused before anything is computed.
#[test]
fn a_maps_tables_are_protected_like_every_other_table() {
    let d = tmp("map-tables");
    let map = d.join("map");
    ok(&run(&write_sweep(&d, "m", MAP), &map, &["--no-plots"]));
    let map_tables = ["hopf_curve.parquet", "map.parquet"];
    let out = d.join("out");
    std::fs::create_dir_all(&out).unwrap();
    for t in map_tables {
        std::fs::copy(map.join(t), out.join(t)).unwrap();
    }
    let f = write_sweep(&d, "a", SMALL);
    let o = run(&f, &out, &["--no-plots"]);
    assert_eq!(o.status.code(), Some(2), "another sweep's map tables are refused: {}", stderr(&o));
    assert!(stderr(&o).contains("without a journal: hopf_curve.parquet, map.parquet"), "{}", stderr(&o));
    assert_eq!(names_in(&out), map_tables, "nothing was changed");
    ok(&run(&f, &out, &["--force", "--no-plots"]));
    for t in map_tables {
        assert!(!out.join(t).exists(), "--force kept the other sweep's {t} beside the new tables");
    }
    // The user's own hopf_curve.parquet: refused up front, the map never computed.
    let mine = d.join("mine");
    std::fs::create_dir_all(&mine).unwrap();
    std::fs::write(mine.join("hopf_curve.parquet"), b"my own curve").unwrap();
    let o = run(&write_sweep(&d, "m", MAP), &mine, &["--no-plots"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("(hopf_curve.parquet)") && stderr(&o).contains("nothing was changed"), "{}", stderr(&o));
    assert_eq!(names_in(&mine), ["hopf_curve.parquet"], "refused before the map was computed");
    assert_eq!(std::fs::read(mine.join("hopf_curve.parquet")).unwrap(), b"my own curve");
}

/// Regression, issue 32 §B: a refused command leaves a folder as it found it (no
/// `journal/`, no lock file), so "nothing was changed" is true.
#[test]
fn a_refused_command_leaves_the_folder_as_it_found_it() {
    let d = tmp("refusal-leaves-nothing");
    let out = d.join("out");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("runs.parquet"), b"the user's own table").unwrap();
    let o = run(&write_sweep(&d, "a", SMALL), &out, &["--no-plots"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("nothing was changed"), "{}", stderr(&o));
    assert_eq!(names_in(&out), ["runs.parquet"], "the refused run left files behind");
    // `plot` on a folder that is no sweep's.
    let theirs = d.join("theirs");
    std::fs::create_dir_all(&theirs).unwrap();
    std::fs::write(theirs.join("notes.txt"), b"notes").unwrap();
    let o = lbsweep(&["plot", theirs.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("not a sweep output folder"), "{}", stderr(&o));
    assert_eq!(names_in(&theirs), ["notes.txt"], "the refused plot left files behind");
}

/// Regression, issue 32 §B: `plot` on an interrupted `[orbits]` sweep names the table an
/// orbits folder lacks and how far its journal got (it asked for runs.parquet).
#[test]
fn plot_names_what_an_unfinished_orbits_folder_lacks() {
    let d = tmp("plot-unfinished-orbits");
    let (o, out) = run_sweep(&d, "orbits", ORBITS_THREE_UNITS, &["--stop-after", "1", "--threads", "1"]);
    assert_eq!(o.status.code(), Some(1), "stopped by the test hook: {}", stderr(&o));
    let plot = || lbsweep(&["plot", out.to_str().unwrap()]);
    let o = plot();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("no orbits.parquet") && e.contains("holds 1 of 3 tasks") && !e.contains("runs.parquet"), "{e}");
    // Finished, then its orbits table removed: the other table still says what it was.
    ok(&run_sweep(&d, "orbits", ORBITS_THREE_UNITS, &["--no-plots"]).0);
    std::fs::remove_file(out.join("orbits.parquet")).unwrap();
    let e = stderr(&plot());
    assert!(e.contains("no orbits.parquet") && e.contains("holds 3 of 3 tasks"), "{e}");
}

/// Regression, issue 32 §B: a record with a sound checksum and this sweep's header whose
/// body cannot be decoded is named as unreadable, not as another sweep's.
#[test]
fn a_sound_record_that_cannot_be_decoded_is_named_unreadable() {
    let d = tmp("journal-unreadable");
    let f = write_sweep(&d, "s", SMALL);
    let out = d.join("out");
    ok(&run(&f, &out, &["--no-plots"]));
    let clean = read(&out.join("runs.parquet"));
    let stamp = std::fs::read_to_string(out.join("journal").join("plan")).unwrap();
    let hex: Vec<u64> = stamp.split_whitespace().take(2).map(|h| u64::from_str_radix(h, 16).unwrap()).collect();
    let body = b"\xff\xff\xff\xff the body of another version's result";
    let rec = lbsweep::record::frame(lbsweep::record::RecordKind::TaskResult, hex[0], hex[1], body);
    assert!(lbsweep::record::parse(&rec).is_ok(), "a sound record");
    std::fs::write(out.join("journal").join("seg-000900.lbj"), &rec).unwrap();
    let o = run(&f, &out, &["--no-plots"]);
    ok(&o);
    let e = stderr(&o);
    assert!(e.contains("seg-000900.lbj: 1 records of this sweep's plan and build") && e.contains("cannot be decoded"), "{e}");
    assert!(!e.contains("not this sweep's"), "{e}");
    assert_eq!(std::fs::read(out.join("journal").join("foreign-seg-000900.lbj")).unwrap(), rec, "kept aside, byte for byte");
    assert_eq!(deterministic(&read(&out.join("runs.parquet"))), deterministic(&clean));
}

/// Regression, issue 32 §C: a seed folder's `runs.parquet` that cannot be checked against
/// its checksum is read with a warning saying so; a seed folder's unreadable
/// `maxima.parquet` is named when the orbits figure leaves its points out.
#[test]
fn a_seed_folder_read_unverified_or_unreadable_is_named() {
    let d = tmp("seed-folders");
    let (o, quick) = run_sweep(&d, "quick", &std::fs::read_to_string("../sweeps/quick.toml").unwrap(), &["--no-plots"]);
    ok(&o);
    let b = read(&quick.join("runs.parquet"));
    let (ids, mach, dir) = (u64s(&b, "run_id"), f64s(&b, "mach"), strs(&b, "direction"));
    let i = (0..ids.len()).find(|&i| (mach[i] - 0.322).abs() < 1e-9 && dir[i] == "down").expect("M = 0.322 going down");
    let toml = format!(
        "[orbits]\nmach = {{ from = 0.3215, to = 0.3225 }}\nmax_points = 3\nseeds = [{{ sweep = \"{}\", run_id = {} }}]\n",
        quick.display(),
        ids[i].unwrap()
    );
    let (o, orbits) = run_sweep(&d, "upper", &toml, &["--no-plots"]);
    ok(&o);
    assert!(!stderr(&o).contains("unverified"), "its checksum was checked: {}", stderr(&o));
    std::fs::remove_file(quick.join("journal").join("checksums")).unwrap();
    let (o, _) = run_sweep(&d, "upper", &toml, &["--no-plots"]);
    ok(&o);
    let table = quick.join("runs.parquet");
    assert!(stderr(&o).contains(&format!("warning: {} is read unverified", table.display())), "{}", stderr(&o));
    // The figure over the seed folder's brute force: a garbage maxima table is named.
    let plot = || lbsweep(&["plot", orbits.to_str().unwrap()]);
    let o = plot();
    ok(&o);
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
    std::fs::write(quick.join("maxima.parquet"), b"not a table").unwrap();
    let o = plot();
    ok(&o);
    let maxima = quick.join("maxima.parquet");
    assert!(
        stderr(&o).contains("has no brute-force points from")
            && stderr(&o).contains(&format!("{}: not a readable Parquet file", maxima.display())),
        "{}",
        stderr(&o)
    );
}
