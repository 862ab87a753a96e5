//! Recorders for `simulate`: every accepted step, every event and (optionally) uniform
//! samples of the dense output become rows of `trajectory.parquet`; the events become rows
//! of `events.parquet`.

use lbsweep::model::{Aeroelastic, Guard, Loads};
use lbsweep::ode::{Control, Crossing, Dense, Observer};

use super::table::{Column, Table};
use crate::progress::Progress;

/// What produced a trajectory row.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RowKind {
    Start,
    Step,
    Event,
    Sample,
}

impl RowKind {
    fn name(self) -> &'static str {
        match self {
            RowKind::Start => "start",
            RowKind::Step => "step",
            RowKind::Event => "event",
            RowKind::Sample => "sample",
        }
    }
}

/// The load columns, in table order, with their accessors.
const LOAD_COLUMNS: [(&str, fn(&Loads) -> f64); 17] = [
    ("c_n", |l| l.c_n),
    ("c_m", |l| l.c_m),
    ("c_c", |l| l.c_c),
    ("c_l", |l| l.c_l),
    ("c_d", |l| l.c_d),
    ("c_n_i", |l| l.c_n_i),
    ("c_n_c", |l| l.c_n_c),
    ("c_n_f", |l| l.c_n_f),
    ("c_n_v", |l| l.c_n_v),
    ("c_m_i", |l| l.c_m_i),
    ("c_m_q", |l| l.c_m_q),
    ("c_m_f", |l| l.c_m_f),
    ("c_m_v", |l| l.c_m_v),
    ("alpha_hat", |l| l.alpha_hat),
    ("q", |l| l.q),
    ("cv_dot", |l| l.cv_dot),
    ("alpha1", |l| l.alpha1),
];

/// Collects trajectory rows and event rows.
pub struct Recorder {
    pub sample_every: Option<f64>,
    next_sample: f64,
    s: Vec<f64>,
    x: Vec<[f64; 16]>,
    loads: Vec<Loads>,
    tau_v: Vec<Option<f64>>,
    mode: Vec<String>,
    kind: Vec<RowKind>,
    ev_s: Vec<f64>,
    ev_guard: Vec<String>,
    ev_rising: Vec<bool>,
    ev_x: Vec<[f64; 16]>,
    ev_tau: Vec<Option<f64>>,
    ev_mode: Vec<String>,
    progress: Option<Progress>,
}

fn finite_or_null(t: f64) -> Option<f64> {
    t.is_finite().then_some(t)
}

impl Recorder {
    pub fn new(sample_every: Option<f64>, progress: Option<Progress>) -> Self {
        Recorder {
            sample_every,
            next_sample: 0.0,
            s: Vec::new(),
            x: Vec::new(),
            loads: Vec::new(),
            tau_v: Vec::new(),
            mode: Vec::new(),
            kind: Vec::new(),
            ev_s: Vec::new(),
            ev_guard: Vec::new(),
            ev_rising: Vec::new(),
            ev_x: Vec::new(),
            ev_tau: Vec::new(),
            ev_mode: Vec::new(),
            progress,
        }
    }

    /// Records a row at (s, y) in the system's current mode.
    pub fn row(&mut self, sys: &Aeroelastic, s: f64, y: &[f64; 16], kind: RowKind) {
        self.s.push(s);
        self.x.push(*y);
        self.loads.push(sys.loads(s, y));
        self.tau_v.push(finite_or_null(sys.tau_v(s)));
        self.mode.push(sys.mode_at(s, y).label());
        self.kind.push(kind);
    }

    /// Records the start row and arms the sampler.
    pub fn start(&mut self, sys: &Aeroelastic, s: f64, y: &[f64; 16]) {
        self.row(sys, s, y, RowKind::Start);
        if let Some(ds) = self.sample_every {
            self.next_sample = s + ds;
        }
    }

    pub fn rows(&self) -> usize {
        self.s.len()
    }

    pub fn events(&self) -> usize {
        self.ev_s.len()
    }

    /// (s, α) and (x9, x10) series for the figures.
    pub fn series(&self, i: usize, j: usize) -> Vec<(f64, f64)> {
        self.x.iter().map(|x| (x[i], x[j])).collect()
    }

    pub fn alpha_history(&self) -> Vec<(f64, f64)> {
        self.s.iter().zip(&self.x).map(|(s, x)| (*s, x[12].to_degrees())).collect()
    }

    pub fn finish_progress(&self) {
        if let Some(p) = &self.progress {
            p.finish();
        }
    }

    fn state_columns(t: &mut Table, x: &[[f64; 16]]) {
        for i in 0..16 {
            t.push(format!("x{}", i + 1), Column::F64(x.iter().map(|r| r[i]).collect()));
        }
    }

    /// The trajectory table: s, x1..x16, loads, tau_v, mode, row_kind.
    pub fn trajectory_table(&self) -> Table {
        let mut t = Table::new().column("s", Column::F64(self.s.clone()));
        Self::state_columns(&mut t, &self.x);
        for (name, get) in LOAD_COLUMNS {
            t.push(name, Column::F64(self.loads.iter().map(get).collect()));
        }
        t.push("tau_v", Column::OptF64(self.tau_v.clone()));
        t.push("mode", Column::Str(self.mode.clone()));
        t.push("row_kind", Column::Str(self.kind.iter().map(|k| k.name().to_string()).collect()));
        t
    }

    /// The events table: s, guard, direction, x1..x16, tau_v (after the event), mode after.
    pub fn events_table(&self) -> Table {
        let mut t =
            Table::new().column("s", Column::F64(self.ev_s.clone())).column("guard", Column::Str(self.ev_guard.clone())).column(
                "direction",
                Column::Str(self.ev_rising.iter().map(|r| if *r { "up" } else { "down" }.to_string()).collect()),
            );
        Self::state_columns(&mut t, &self.ev_x);
        t.push("tau_v", Column::OptF64(self.ev_tau.clone()));
        t.push("mode_after", Column::Str(self.ev_mode.clone()));
        t
    }

    fn samples(&mut self, sys: &Aeroelastic, dense: &Dense<16>, s_end: f64) {
        let Some(ds) = self.sample_every else { return };
        let mut y = [0.0; 16];
        while self.next_sample <= s_end {
            let s = self.next_sample;
            dense.eval(s, &mut y);
            self.row(sys, s, &y, RowKind::Sample);
            self.next_sample += ds;
        }
    }
}

impl Observer<Aeroelastic, 16> for Recorder {
    fn step(&mut self, sys: &Aeroelastic, dense: &Dense<16>, s: f64, y: &[f64; 16], cut: bool) -> Control {
        self.samples(sys, dense, s);
        if !cut {
            self.row(sys, s, y, RowKind::Step);
        }
        if let Some(p) = &self.progress {
            p.set(s);
        }
        Control::Continue
    }

    fn event(&mut self, sys: &Aeroelastic, s: f64, y: &[f64; 16], crossings: &[Crossing]) -> Control {
        self.row(sys, s, y, RowKind::Event);
        let mode = sys.mode_at(s, y).label();
        for c in crossings {
            self.ev_s.push(c.s);
            self.ev_guard.push(Guard::from_index(c.guard).name().to_string());
            self.ev_rising.push(c.rising);
            self.ev_x.push(*y);
            self.ev_tau.push(finite_or_null(sys.tau_v(s)));
            self.ev_mode.push(mode.clone());
        }
        Control::Continue
    }
}
