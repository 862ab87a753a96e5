//! Helpers shared by the binary's end-to-end tests: run the real `lbsweep`, make a fresh
//! temporary folder per test, find the records of a journal, and end every process a test
//! starts (also when the test fails).

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output};

use arrow_array::{Array, Float64Array, RecordBatch, StringArray, UInt64Array};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

/// Periodic orbits: two seeds, three units (the Hopf branch up; a state on it, up and
/// down), five orbits each.
pub const ORBITS_THREE_UNITS: &str = "[orbits]\nmach = { from = 0.31, to = 0.3215 }\nmax_points = 5\nseeds = [\"hopf\", { state = [0.6028, 0.4126, 0.1229, 0.00626, 0.04897, 0.01959, 0.09507, 0.00418, 1.0323, 0.9963, 0, 0.9955, 0.2207, 0, 0.07018, -0.0096], mach = 0.3166 }]\n";
/// Runs the `lbsweep` binary built for these tests.
pub fn lbsweep(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lbsweep")).args(args).output().expect("run lbsweep")
}

/// A loopback port nobody listens on now (the OS picks it).
pub fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
}

/// A fresh, empty folder named after the test and this process.
pub fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("lbsweep-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Asserts that a command succeeded, showing its output if not.
pub fn ok(o: &Output) {
    assert!(
        o.status.success(),
        "exit {:?}\nstdout: {}\nstderr: {}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A whole Parquet table (test tables fit one batch).
pub fn read(path: &Path) -> RecordBatch {
    let f = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let b = ParquetRecordBatchReaderBuilder::try_new(f).unwrap().with_batch_size(1 << 22);
    let schema = b.schema().clone();
    let mut batches: Vec<RecordBatch> = b.build().unwrap().collect::<Result<_, _>>().unwrap();
    assert!(batches.len() <= 1, "test tables fit one batch");
    batches.pop().unwrap_or_else(|| RecordBatch::new_empty(schema))
}

/// Writes `toml` into `dir/NAME.toml` and runs it into `dir/out-NAME` with extra args.
pub fn run_sweep(dir: &Path, name: &str, toml: &str, extra: &[&str]) -> (Output, PathBuf) {
    let file = dir.join(format!("{name}.toml"));
    std::fs::write(&file, toml).unwrap();
    let out = dir.join(format!("out-{name}"));
    let mut args = vec!["run", file.to_str().unwrap(), "--out", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    (lbsweep(&args), out)
}

/// A column of a batch as its Arrow array type.
pub fn col<'a, T: 'static>(b: &'a RecordBatch, c: &str) -> &'a T {
    b.column_by_name(c).unwrap_or_else(|| panic!("column {c}")).as_any().downcast_ref::<T>().unwrap()
}

/// A float column, null as NaN.
pub fn f64s(b: &RecordBatch, c: &str) -> Vec<f64> {
    let a = col::<Float64Array>(b, c);
    (0..a.len()).map(|i| if a.is_null(i) { f64::NAN } else { a.value(i) }).collect()
}

pub fn strs(b: &RecordBatch, c: &str) -> Vec<String> {
    let a = col::<StringArray>(b, c);
    (0..a.len()).map(|i| a.value(i).to_string()).collect()
}

pub fn u64s(b: &RecordBatch, c: &str) -> Vec<Option<u64>> {
    let a = col::<UInt64Array>(b, c);
    (0..a.len()).map(|i| (!a.is_null(i)).then(|| a.value(i))).collect()
}

/// A table without its wall-time columns (the only ones that measure the machine).
pub fn deterministic(b: &RecordBatch) -> RecordBatch {
    let keep: Vec<usize> =
        (0..b.num_columns()).filter(|i| !["wall_time_s", "cost_ratio"].contains(&b.schema().field(*i).name().as_str())).collect();
    b.project(&keep).unwrap()
}

/// Every table of `a` equals `b`'s, except the wall-time columns.
pub fn same_tables(a: &Path, b: &Path) {
    let mut names: Vec<String> = std::fs::read_dir(a)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".parquet"))
        .collect();
    names.sort();
    assert!(names.iter().any(|n| n == "runs.parquet"), "{names:?}");
    for n in names {
        assert_eq!(deterministic(&read(&a.join(&n))), deterministic(&read(&b.join(&n))), "{n} differs");
    }
}

/// One record of a journal segment: where it is and which task it holds.
#[derive(Debug, Clone)]
pub struct JournalRecord {
    pub segment: PathBuf,
    pub offset: usize,
    pub len: usize,
    pub task: u64,
}

/// The sound records of `out/journal`, in segment and file order.
pub fn journal_records(out: &Path) -> Vec<JournalRecord> {
    let mut segs: Vec<PathBuf> = std::fs::read_dir(out.join("journal"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "lbj"))
        .collect();
    segs.sort();
    let mut out = Vec::new();
    for s in segs {
        let b = std::fs::read(&s).unwrap();
        let mut pos = 0;
        while let Ok((_, body, used)) = lbsweep::record::parse(&b[pos..]) {
            let r: lbsweep::sweep::TaskResult = lbsweep::codec::decode(body).unwrap();
            out.push(JournalRecord { segment: s.clone(), offset: pos, len: used, task: r.id });
            pos += used;
        }
    }
    out
}

/// A child process that is killed when dropped: a failing test ends what it started.
pub struct Guard(pub Option<Child>);

impl Guard {
    pub fn spawn(cmd: &mut Command) -> Guard {
        Guard(Some(cmd.spawn().expect("spawn")))
    }
    pub fn pid(&self) -> u32 {
        self.0.as_ref().expect("running").id()
    }
    /// Waits for the process to exit within `secs`; kills it and panics if it does not.
    pub fn wait_secs(&mut self, secs: u64) -> std::process::ExitStatus {
        let child = self.0.as_mut().expect("running");
        let until = std::time::Instant::now() + std::time::Duration::from_secs(secs);
        loop {
            if let Some(st) = child.try_wait().expect("try_wait") {
                self.0 = None;
                return st;
            }
            if std::time::Instant::now() > until {
                let _ = child.kill();
                let _ = child.wait();
                self.0 = None;
                panic!("process did not exit within {secs} s");
            }
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
    }
    /// Sends a signal (kill -9, SIGSTOP, SIGCONT) by its number.
    pub fn signal(&self, sig: &str) {
        let st = Command::new("kill").args([sig, &self.pid().to_string()]).status().expect("kill");
        assert!(st.success(), "kill {sig}");
    }
}

impl Drop for Guard {
    fn drop(&mut self) {
        if let Some(mut c) = self.0.take() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}
