//! The trials store: an embedded SQLite database (rusqlite, bundled SQLite).
//!
//! Schema: `hands` (name, motor count, the YAML it was run with), `objects` (shape, diameter),
//! `trials` (hand, object, source = explore | experiment | import, seed, slipped, dropped) and
//! `samples` (trial, index, up to four motor positions in rad, object pose: x, y, z in m and
//! rotation vector rx, ry, rz in rad; planar poses, of cylinders seen end-on, use x, y and rz,
//! spatial ones, of spheres, all six). Recordings of a real setup import
//! from CSV ([`TrialStore::import_csv`]).

use super::explore::{OutOfPlane, Sample, Trial};
use super::planar::Pose2;
use rusqlite::{params, Connection, OptionalExtension};
use std::path::Path;

#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    #[error("database: {0}")]
    Sql(#[from] rusqlite::Error),
    #[error("{path}: cannot read: {source}")]
    Io { path: String, source: std::io::Error },
    #[error("{path}:{line}: {message}")]
    Csv { path: String, line: usize, message: String },
    #[error("no hand '{0}' in the store")]
    UnknownHand(String),
}

/// Where a trial came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TrialSource {
    Explore,
    Experiment,
    Import,
}

impl TrialSource {
    pub fn as_str(self) -> &'static str {
        match self {
            TrialSource::Explore => "explore",
            TrialSource::Experiment => "experiment",
            TrialSource::Import => "import",
        }
    }
}

const SCHEMA: &str = "
CREATE TABLE IF NOT EXISTS hands (
    id INTEGER PRIMARY KEY,
    name TEXT NOT NULL UNIQUE,
    n_motors INTEGER NOT NULL CHECK (n_motors BETWEEN 1 AND 4),
    config_yaml TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS objects (
    id INTEGER PRIMARY KEY,
    shape TEXT NOT NULL CHECK (shape IN ('cylinder', 'sphere')),
    diameter_m REAL NOT NULL CHECK (diameter_m > 0),
    UNIQUE (shape, diameter_m)
);
CREATE TABLE IF NOT EXISTS trials (
    id INTEGER PRIMARY KEY,
    hand_id INTEGER NOT NULL REFERENCES hands(id),
    object_id INTEGER NOT NULL REFERENCES objects(id),
    source TEXT NOT NULL CHECK (source IN ('explore', 'experiment', 'import')),
    seed INTEGER,
    slipped INTEGER NOT NULL,
    dropped INTEGER NOT NULL,
    path INTEGER
);
CREATE INDEX IF NOT EXISTS trials_by_hand ON trials (hand_id, object_id, source);
CREATE TABLE IF NOT EXISTS samples (
    trial_id INTEGER NOT NULL REFERENCES trials(id) ON DELETE CASCADE,
    idx INTEGER NOT NULL,
    m0_rad REAL, m1_rad REAL, m2_rad REAL, m3_rad REAL,
    x_m REAL NOT NULL, y_m REAL NOT NULL, z_m REAL NOT NULL DEFAULT 0,
    rx_rad REAL NOT NULL DEFAULT 0, ry_rad REAL NOT NULL DEFAULT 0, rz_rad REAL NOT NULL,
    stability REAL,
    PRIMARY KEY (trial_id, idx)
);
";

/// The trials database.
pub struct TrialStore {
    conn: Connection,
}

impl TrialStore {
    pub fn open(path: &Path) -> Result<Self, StoreError> {
        Self::init(Connection::open(path)?)
    }

    pub fn in_memory() -> Result<Self, StoreError> {
        Self::init(Connection::open_in_memory()?)
    }

    fn init(conn: Connection) -> Result<Self, StoreError> {
        conn.execute_batch("PRAGMA foreign_keys = ON; PRAGMA journal_mode = WAL;")?;
        conn.execute_batch(SCHEMA)?;
        // Stores written before trials had a path column get it added.
        let has_path: bool =
            conn.prepare("SELECT 1 FROM pragma_table_info('trials') WHERE name = 'path'")?.exists([])?;
        if !has_path {
            conn.execute_batch("ALTER TABLE trials ADD COLUMN path INTEGER")?;
        }
        Ok(Self { conn })
    }

    /// Inserts or updates a hand; returns its id.
    pub fn upsert_hand(&self, name: &str, n_motors: usize, config_yaml: &str) -> Result<i64, StoreError> {
        self.conn.execute(
            "INSERT INTO hands (name, n_motors, config_yaml) VALUES (?1, ?2, ?3)
             ON CONFLICT(name) DO UPDATE SET n_motors = excluded.n_motors, config_yaml = excluded.config_yaml",
            params![name, n_motors as i64, config_yaml],
        )?;
        Ok(self.conn.query_row("SELECT id FROM hands WHERE name = ?1", [name], |r| r.get(0))?)
    }

    pub fn hand_id(&self, name: &str) -> Result<i64, StoreError> {
        self.conn
            .query_row("SELECT id FROM hands WHERE name = ?1", [name], |r| r.get(0))
            .optional()?
            .ok_or_else(|| StoreError::UnknownHand(name.to_string()))
    }

    pub fn object_id(&self, shape: &str, diameter_m: f64) -> Result<i64, StoreError> {
        self.conn.execute(
            "INSERT OR IGNORE INTO objects (shape, diameter_m) VALUES (?1, ?2)",
            params![shape, diameter_m],
        )?;
        Ok(self.conn.query_row(
            "SELECT id FROM objects WHERE shape = ?1 AND diameter_m = ?2",
            params![shape, diameter_m],
            |r| r.get(0),
        )?)
    }

    /// Replaces the trials of one hand, object and source by `trials` (a fresh exploration or
    /// collection), in one transaction: when any of them cannot be stored, the stored trials
    /// stay as they were. Returns how many trials were removed.
    pub fn replace_trials(
        &mut self,
        hand_id: i64,
        object_id: i64,
        source: TrialSource,
        seed: Option<u64>,
        trials: &[Trial],
    ) -> Result<usize, StoreError> {
        self.write(true, hand_id, object_id, source, seed, trials)
    }

    /// Stores trials in one transaction.
    pub fn insert_trials(
        &mut self,
        hand_id: i64,
        object_id: i64,
        source: TrialSource,
        seed: Option<u64>,
        trials: &[Trial],
    ) -> Result<(), StoreError> {
        self.write(false, hand_id, object_id, source, seed, trials).map(|_| ())
    }

    /// Stores trials and their samples in one transaction, first removing (with `replace`) the
    /// trials of the same hand, object and source; returns how many were removed.
    fn write(
        &mut self,
        replace: bool,
        hand_id: i64,
        object_id: i64,
        source: TrialSource,
        seed: Option<u64>,
        trials: &[Trial],
    ) -> Result<usize, StoreError> {
        let tx = self.conn.transaction()?;
        let removed = if replace {
            tx.execute(
                "DELETE FROM trials WHERE hand_id = ?1 AND object_id = ?2 AND source = ?3",
                params![hand_id, object_id, source.as_str()],
            )?
        } else {
            0
        };
        {
            let mut ins_t = tx.prepare(
                "INSERT INTO trials (hand_id, object_id, source, seed, slipped, dropped, path)
                 VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)",
            )?;
            let mut ins_s = tx.prepare(
                "INSERT INTO samples (trial_id, idx, m0_rad, m1_rad, m2_rad, m3_rad, x_m, y_m, rz_rad, stability,
                 z_m, rx_rad, ry_rad) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13)",
            )?;
            for t in trials {
                ins_t.execute(params![
                    hand_id,
                    object_id,
                    source.as_str(),
                    seed.map(|s| s as i64),
                    t.slipped,
                    t.dropped,
                    t.path
                ])?;
                let id = tx.last_insert_rowid();
                for (i, s) in t.samples.iter().enumerate() {
                    let m = |k: usize| s.motors_rad.get(k).copied();
                    let stab = s.stability.is_finite().then_some(s.stability);
                    ins_s.execute(params![
                        id,
                        i as i64,
                        m(0),
                        m(1),
                        m(2),
                        m(3),
                        s.object.x_m,
                        s.object.y_m,
                        s.object.theta_rad,
                        stab,
                        s.out_of_plane.map_or(0.0, |o| o.z_m),
                        s.out_of_plane.map_or(0.0, |o| o.rx_rad),
                        s.out_of_plane.map_or(0.0, |o| o.ry_rad)
                    ])?;
                }
            }
        }
        tx.commit()?;
        Ok(removed)
    }

    /// Loads trials of a hand and object, optionally of one source, in insertion order. Samples
    /// of a sphere carry the out-of-plane pose part, those of a cylinder do not.
    pub fn load_trials(
        &self,
        hand_id: i64,
        object_id: i64,
        source: Option<TrialSource>,
        n_motors: usize,
    ) -> Result<Vec<Trial>, StoreError> {
        let mut st = self.conn.prepare(
            "SELECT id, slipped, dropped, path FROM trials WHERE hand_id = ?1 AND object_id = ?2
             AND (?3 IS NULL OR source = ?3) ORDER BY id",
        )?;
        let heads: Vec<(i64, bool, bool, Option<u32>)> = st
            .query_map(params![hand_id, object_id, source.map(|s| s.as_str())], |r| {
                Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?))
            })?
            .collect::<Result<_, _>>()?;
        let shape: Option<String> = self
            .conn
            .query_row("SELECT shape FROM objects WHERE id = ?1", [object_id], |r| r.get(0))
            .optional()?;
        let spatial = shape.as_deref() == Some("sphere");
        let mut ss = self.conn.prepare(
            "SELECT m0_rad, m1_rad, m2_rad, m3_rad, x_m, y_m, rz_rad, stability, z_m, rx_rad, ry_rad FROM samples
             WHERE trial_id = ?1 ORDER BY idx",
        )?;
        let mut out = Vec::with_capacity(heads.len());
        for (id, slipped, dropped, path) in heads {
            let samples = ss
                .query_map([id], |r| {
                    let mut m = Vec::with_capacity(n_motors);
                    for k in 0..n_motors {
                        m.push(r.get::<_, Option<f64>>(k)?.unwrap_or(f64::NAN));
                    }
                    Ok(Sample {
                        motors_rad: m,
                        object: Pose2 { x_m: r.get(4)?, y_m: r.get(5)?, theta_rad: r.get(6)? },
                        out_of_plane: if spatial {
                            Some(OutOfPlane { z_m: r.get(8)?, rx_rad: r.get(9)?, ry_rad: r.get(10)? })
                        } else {
                            None
                        },
                        stability: r.get::<_, Option<f64>>(7)?.unwrap_or(f64::NAN),
                    })
                })?
                .collect::<Result<_, _>>()?;
            out.push(Trial { samples, slipped, dropped, path });
        }
        Ok(out)
    }

    /// Imports recordings from CSV with the header
    /// `trial,slipped,m0_rad[,m1_rad...],x_m,y_m,theta_rad`: one row per sample, rows of a
    /// trial consecutive. Returns the number of trials imported.
    pub fn import_csv(
        &mut self,
        path: &Path,
        hand_id: i64,
        object_id: i64,
        n_motors: usize,
    ) -> Result<usize, StoreError> {
        let p = path.display().to_string();
        let text =
            std::fs::read_to_string(path).map_err(|source| StoreError::Io { path: p.clone(), source })?;
        let trials = parse_csv(&text, &p, n_motors)?;
        let n = trials.len();
        self.insert_trials(hand_id, object_id, TrialSource::Import, None, &trials)?;
        Ok(n)
    }
}

/// Parses the CSV format of [`TrialStore::import_csv`].
pub fn parse_csv(text: &str, path: &str, n_motors: usize) -> Result<Vec<Trial>, StoreError> {
    let err = |line: usize, message: String| StoreError::Csv { path: path.to_string(), line, message };
    let mut lines = text.lines().enumerate();
    let (_, header) = lines.next().ok_or_else(|| err(1, "empty file".into()))?;
    let mut expected: Vec<String> = vec!["trial".into(), "slipped".into()];
    expected.extend((0..n_motors).map(|k| format!("m{k}_rad")));
    expected.extend(["x_m", "y_m", "theta_rad"].map(String::from));
    let got: Vec<&str> = header.split(',').map(str::trim).collect();
    if got != expected {
        return Err(err(1, format!("header must be '{}', got '{}'", expected.join(","), header.trim())));
    }
    let mut trials: Vec<Trial> = Vec::new();
    let mut current: Option<String> = None;
    for (i, line) in lines {
        let line_no = i + 1;
        if line.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        if f.len() != expected.len() {
            return Err(err(line_no, format!("expected {} fields, got {}", expected.len(), f.len())));
        }
        let num = |k: usize| -> Result<f64, StoreError> {
            f[k].parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| err(line_no, format!("column '{}': '{}' is not a number", expected[k], f[k])))
        };
        let slipped = match f[1] {
            "0" | "false" => false,
            "1" | "true" => true,
            other => return Err(err(line_no, format!("column 'slipped': '{other}' is not 0/1"))),
        };
        let motors = (0..n_motors).map(|k| num(2 + k)).collect::<Result<Vec<_>, _>>()?;
        let o = 2 + n_motors;
        let sample = Sample {
            motors_rad: motors,
            object: Pose2 { x_m: num(o)?, y_m: num(o + 1)?, theta_rad: num(o + 2)? },
            out_of_plane: None,
            stability: f64::NAN,
        };
        if current.as_deref() != Some(f[0]) {
            current = Some(f[0].to_string());
            trials.push(Trial { samples: Vec::new(), slipped, dropped: false, path: None });
        }
        if let Some(t) = trials.last_mut() {
            t.slipped |= slipped;
            t.samples.push(sample);
        }
    }
    Ok(trials)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trial(n: usize) -> Trial {
        Trial {
            samples: (0..n)
                .map(|i| Sample {
                    motors_rad: vec![i as f64, -(i as f64)],
                    object: Pose2 { x_m: 0.001 * i as f64, y_m: 0.08, theta_rad: 0.01 },
                    out_of_plane: (n == 3).then_some(OutOfPlane { z_m: 0.05, rx_rad: 0.1, ry_rad: -0.2 }),
                    stability: 0.2,
                })
                .collect(),
            slipped: n.is_multiple_of(2),
            dropped: false,
            path: (n == 4).then_some(3),
        }
    }

    /// A fresh run replaces the stored trials, and a run that cannot be stored loses nothing.
    #[test]
    fn replace_is_all_or_nothing() {
        let mut s = TrialStore::in_memory().unwrap();
        let h = s.upsert_hand("t42_pp", 2, "hand: t42_pp").unwrap();
        let o = s.object_id("cylinder", 0.05).unwrap();
        let first = vec![trial(2), trial(4)];
        assert_eq!(s.replace_trials(h, o, TrialSource::Explore, Some(1), &first).unwrap(), 0);
        // SQLite stores a NaN as NULL, which the pose columns refuse: the second trial fails
        // after the delete and the first insert have run.
        let mut bad = trial(5);
        bad.samples[3].object.x_m = f64::NAN;
        let e = s.replace_trials(h, o, TrialSource::Explore, Some(2), &[trial(6), bad]).unwrap_err();
        assert!(e.to_string().contains("NOT NULL"), "{e}");
        assert_eq!(s.load_trials(h, o, Some(TrialSource::Explore), 2).unwrap(), first);
        let second = vec![trial(6)];
        assert_eq!(s.replace_trials(h, o, TrialSource::Explore, Some(2), &second).unwrap(), 2);
        assert_eq!(s.load_trials(h, o, Some(TrialSource::Explore), 2).unwrap(), second);
        // Other sources are untouched.
        s.insert_trials(h, o, TrialSource::Import, None, &first).unwrap();
        s.replace_trials(h, o, TrialSource::Explore, Some(3), &first).unwrap();
        assert_eq!(s.load_trials(h, o, Some(TrialSource::Import), 2).unwrap(), first);
    }

    #[test]
    fn round_trip() {
        let mut s = TrialStore::in_memory().unwrap();
        let h = s.upsert_hand("t42_pp", 2, "hand: t42_pp").unwrap();
        let o = s.object_id("cylinder", 0.05).unwrap();
        let trials = vec![trial(2), trial(4)];
        s.insert_trials(h, o, TrialSource::Explore, Some(7), &trials).unwrap();
        let back = s.load_trials(h, o, Some(TrialSource::Explore), 2).unwrap();
        assert_eq!(back, trials);
        // Spheres (spatial hands) keep the out-of-plane part of the pose.
        let sphere = s.object_id("sphere", 0.04).unwrap();
        s.insert_trials(h, sphere, TrialSource::Explore, Some(7), &[trial(3)]).unwrap();
        let back = s.load_trials(h, sphere, Some(TrialSource::Explore), 2).unwrap();
        assert_eq!(back, vec![trial(3)]);
        assert!(s.load_trials(h, o, Some(TrialSource::Experiment), 2).unwrap().is_empty());
        assert_eq!(s.replace_trials(h, o, TrialSource::Explore, None, &[]).unwrap(), 2);
        assert!(s.load_trials(h, o, Some(TrialSource::Explore), 2).unwrap().is_empty());
    }

    #[test]
    fn csv_import_and_located_errors() {
        let ok = "trial,slipped,m0_rad,m1_rad,x_m,y_m,theta_rad\n1,0,0.1,0.2,0,0.08,0\n1,1,0.2,0.1,0.001,0.08,0.01\n2,0,0.1,0.1,0,0.08,0\n";
        let t = parse_csv(ok, "rec.csv", 2).unwrap();
        assert_eq!(t.len(), 2);
        assert!(t[0].slipped && !t[1].slipped);
        let bad = ok.replace("0.001,", "abc,");
        let e = parse_csv(&bad, "rec.csv", 2).unwrap_err().to_string();
        assert!(e.starts_with("rec.csv:3:") && e.contains("x_m"), "{e}");
        let e = parse_csv("trial,x\n", "rec.csv", 2).unwrap_err().to_string();
        assert!(e.starts_with("rec.csv:1:"), "{e}");
    }
}
