"""quadplan's OMPL benchmark logs and database against OMPL's own reader: the `ompl` package of
python/requirements.txt, whose ompl.tools.readBenchmarkLog and computeViews are what
ompl_benchmark_statistics.py runs to make Planner Arena's database. A bench's logs, plain and
swept, load there, and `quadplan db` writes the same database table by table, every value with
its SQLite type, so either may append to the other's."""

import contextlib
import glob
import io
import os
import sqlite3
import unittest

import ompl.tools

import support


def bench(*args):
    out = os.path.join(support.scratch(), "bench")
    support.quadplan("bench", support.data("tiny-bench.yaml"), "--quiet", "--out", out, *args)
    return out


def logs_of(bench_dir):
    out = os.path.join(support.scratch(), "logs")
    support.quadplan("export", "--ompl-log", bench_dir, "--out", out)
    return sorted(glob.glob(os.path.join(out, "*.log")))


def ompl_read(database, logs):
    """What `ompl_benchmark_statistics.py -a -d DATABASE LOGS...` does, its output swallowed."""
    with contextlib.redirect_stdout(io.StringIO()):
        ompl.tools.readBenchmarkLog(database, logs, False)
        ompl.tools.computeViews(database, False)


def quadplan_db(database, *dirs):
    return support.quadplan("db", "--out", database, *dirs)[1]


def tables(database):
    """Every table: its columns (name, declared type, not null, default, key) and its rows,
    each value with SQLite's typeof()."""
    con = sqlite3.connect(database)
    try:
        names = [r[0] for r in con.execute(
            "SELECT name FROM sqlite_master WHERE type = 'table' AND name NOT LIKE 'sqlite_%' "
            "ORDER BY name")]
        result = {}
        for name in names:
            columns = con.execute(f'PRAGMA table_info("{name}")').fetchall()
            values = ", ".join(f'"{c[1]}", typeof("{c[1]}")' for c in columns)
            rows = con.execute(f'SELECT {values} FROM "{name}" ORDER BY rowid').fetchall()
            result[name] = ([c[1:] for c in columns], rows)
        return result
    finally:
        con.close()


def query(database, sql):
    con = sqlite3.connect(database)
    try:
        return con.execute(sql).fetchall()
    finally:
        con.close()


class OmplReaderTest(unittest.TestCase):
    def assert_same_database(self, theirs, ours):
        a, b = tables(theirs), tables(ours)
        self.assertEqual(sorted(a), sorted(b))
        for name in a:
            with self.subTest(table=name):
                self.assertEqual(a[name][0], b[name][0], "columns")
                self.assertEqual(a[name][1], b[name][1], "rows")

    def test_plain_and_swept_logs_load_and_quadplan_db_writes_the_same_database(self):
        for args in ([], ["--episodes", "2", "--sweep", "task.max_steps=10,20"]):
            with self.subTest(args=args):
                folder = bench(*args)
                theirs = os.path.join(support.scratch(), "ompl.db")
                ompl_read(theirs, logs_of(folder))
                ours = os.path.join(support.scratch(), "quadplan.db")
                quadplan_db(ours, folder)
                self.assert_same_database(theirs, ours)
                runs = query(theirs, "SELECT COUNT(*) FROM runs")[0][0]
                self.assertEqual(runs, 3 * (3 if not args else 2 * 2))

    def test_a_sweep_is_one_problem_with_a_parameter_and_the_outcome_an_enum(self):
        theirs = os.path.join(support.scratch(), "ompl.db")
        ompl_read(theirs, logs_of(bench("--episodes", "2", "--sweep", "task.max_steps=10,20")))
        self.assertEqual(query(theirs, "SELECT name, task_max_steps FROM experiments ORDER BY id"),
                         [("tiny-bench", 10.0), ("tiny-bench", 20.0)])
        columns = {c[1]: c[2] for c in query(theirs, "PRAGMA table_info(runs)")}
        self.assertEqual((columns["outcome"], columns["time"], columns["solved"]),
                         ("ENUM", "REAL", "BOOLEAN"))
        self.assertEqual(query(theirs, "SELECT description FROM enums WHERE name = 'outcome' "
                                       "ORDER BY value"),
                         [("reached",), ("collision",), ("out_of_bounds",), ("time_limit",),
                          ("planner_error",)])
        # time is a run's planning time: the sum of its decisions' times, steps x their mean.
        for time, mean, steps in query(theirs,
                                       "SELECT time, mean_decision_time, steps FROM runs"):
            self.assertAlmostEqual(time, mean * steps, delta=1e-12 + 1e-9 * time)
        # computeViews' summaries, which Planner Arena shows first, from those columns.
        self.assertEqual(len(query(theirs, "SELECT * FROM bestPlannerConfigs")), 3)

    def test_appending_to_each_others_database_adds_no_duplicate(self):
        folder = bench()
        logs = logs_of(folder)
        theirs = os.path.join(support.scratch(), "ompl.db")
        ompl_read(theirs, logs)
        self.assertIn("1 already there, skipped", quadplan_db(theirs, folder))
        # A sweep's points are told apart by their parameter, and each found again.
        sweep = bench("--episodes", "2", "--sweep", "task.max_steps=10,20")
        swept = os.path.join(support.scratch(), "swept.db")
        ompl_read(swept, logs_of(sweep))
        self.assertIn("added 1 experiment", quadplan_db(swept, folder))
        self.assertIn("2 already there, skipped", quadplan_db(swept, sweep))
        self.assertEqual(query(swept, "SELECT COUNT(*) FROM experiments")[0][0], 3)
        ours = os.path.join(support.scratch(), "quadplan.db")
        quadplan_db(ours, folder)
        ompl_read(ours, logs)
        for database in (theirs, ours):
            self.assertEqual(query(database, "SELECT COUNT(*) FROM plannerConfigs")[0][0], 3)
            self.assertEqual(query(database, "SELECT COUNT(DISTINCT version) FROM experiments"),
                             [(1,)])
        # OMPL's reader adds every log it reads as a new experiment, even one already there: the
        # duplicate is the script's, and quadplan's database cannot prevent it.
        self.assertEqual(query(ours, "SELECT COUNT(*) FROM experiments")[0][0], 2)
        self.assertEqual(query(theirs, "SELECT COUNT(*) FROM experiments")[0][0], 1)


if __name__ == "__main__":
    unittest.main()
